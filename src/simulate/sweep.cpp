// phaselead-sim sweeps: the cartesian product of --sweep axes x seeds, aggregated per point.
#include "simulate/runner.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "io/csv.hpp"
#include "io/parallel_map.hpp"
#include "io/progress.hpp"

namespace phaselead::tools::simulate {

using nlohmann::json;

namespace {
double nan() { return std::numeric_limits<double>::quiet_NaN(); }
}  // namespace

SweepAxis parse_sweep(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) throw ToolError(fmt::format("--sweep '{}': expected key=a:b:step or key=v1,v2", spec));
  SweepAxis a;
  a.key = spec.substr(0, eq);
  const std::string v = spec.substr(eq + 1);
  if (v.find(':') != std::string::npos) {
    double lo = 0, hi = 0, st = 0;
    if (std::sscanf(v.c_str(), "%lf:%lf:%lf", &lo, &hi, &st) != 3 || !(st > 0) || hi < lo)
      throw ToolError(fmt::format("--sweep '{}': range must be a:b:step with step > 0, b >= a", spec));
    const int n = static_cast<int>(std::floor((hi - lo) / st + 1e-9));
    for (int i = 0; i <= n; ++i) a.values.push_back(fmt::format("{:.6g}", lo + i * st));
  } else {
    std::string cur;
    for (char c : v) {
      if (c == ',') { a.values.push_back(cur); cur.clear(); }
      else cur += c;
    }
    if (!cur.empty()) a.values.push_back(cur);
  }
  if (a.values.empty()) throw ToolError(fmt::format("--sweep '{}': no values", spec));
  return a;
}

namespace {
struct Stat {
  std::vector<double> v;
  void add(double x) { if (std::isfinite(x)) v.push_back(x); }
  json to_json() const {
    if (v.empty()) return {{"mean", nullptr}, {"std", nullptr}, {"n", 0}};
    double m = 0;
    for (double x : v) m += x;
    m /= v.size();
    double s2 = 0;
    for (double x : v) s2 += (x - m) * (x - m);
    const double sd = v.size() > 1 ? std::sqrt(s2 / (v.size() - 1)) : 0.0;
    return {{"mean", m}, {"std", sd}, {"n", v.size()}, {"values", v}};
  }
};
}  // namespace

json run_sweep(const std::string& path, const std::vector<std::string>& overrides, const std::vector<SweepAxis>& axes,
               int seeds, std::uint64_t base_seed, bool progress) {
  std::vector<std::vector<std::string>> points{{}};
  for (const auto& a : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& p : points)
      for (const auto& v : a.values) {
        auto q = p;
        q.push_back(a.key + "=" + v);
        next.push_back(q);
      }
    points = next;
  }
  json out;
  out["scenario"] = path;
  out["seeds"] = seeds;
  out["base_seed"] = base_seed;
  out["overrides"] = overrides;
  json rows = json::array();
  ScenarioMode mode = ScenarioMode::bilateral;
  double sim_total = 0;
  const auto t_start = std::chrono::steady_clock::now();
  Progress bar(fmt::format("{} x {} seed(s)", points.size(), seeds), static_cast<std::int64_t>(points.size()) * seeds,
               progress);
  std::int64_t runs = 0;
  for (const auto& p : points) {
    std::map<std::string, Stat> st;
    // The point's seeds run on up to one thread per core; their numbers are combined in seed
    // order below, as a run one by one would combine them.
    struct SeedRun {
      ScenarioMode mode = ScenarioMode::bilateral;
      json summary;
    };
    const std::vector<SeedRun> results = parallel_map(
        static_cast<std::size_t>(seeds),
        [&](std::size_t k) {
          std::vector<std::string> ov = overrides;
          ov.insert(ov.end(), p.begin(), p.end());
          ov.push_back(fmt::format("scenario.seed={}", base_seed + k));
          const Scenario s = load_scenario(path, ov);
          return SeedRun{s.mode, run_scenario(s)};
        },
        [&](std::size_t) { bar.update(++runs); });
    for (const SeedRun& run : results) {
      const ScenarioMode run_mode = run.mode;
      mode = run_mode;
      const json& r = run.summary["results"];
      auto g = [](const json& x) { return x.is_number() ? x.get<double>() : nan(); };
      sim_total += g(r["timing"]["simulated_s"]);
      if (run_mode == ScenarioMode::unilateral) {
        st["nrmse"].add(g(r["nrmse"]));
      } else {
        st["force_error_pct"].add(g(r["change_pct"]["force_error"]));
        st["activation_pct"].add(g(r["change_pct"]["activation"]));
        if (r.contains("paired")) {
          st["paired_force_error_pct"].add(g(r["paired"]["change_pct"]["force_error"]));
          st["paired_activation_pct"].add(g(r["paired"]["change_pct"]["activation"]));
          st["baseline_losses_per_episode"].add(g(r["paired"]["baseline_contact"]["losses_per_episode"]));
          st["baseline_skew"].add(g(r["paired"]["baseline_contact"]["force_velocity_skew"]));
          st["baseline_contact_fraction"].add(g(r["paired"]["baseline_contact"]["contact_fraction"]));
          st["baseline_fluctuation_N"].add(g(r["paired"]["baseline_contact"]["force_fluctuation_rms_N"]));
          st["baseline_operator_energy_J"].add(g(r["paired"]["baseline_energy_balance"]["operator_to_teleoperator_J"]));
          st["baseline_pc_dissipated_J"].add(g(r["paired"]["baseline_energy_balance"]["pc_dissipated_J"]));
        }
        if (r.contains("paired")) {  // raw after-window indices: pooled changes over the seeds
          st["idx_fe_on"].add(g(r["after"]["force_error_index"]));
          st["idx_act_on"].add(g(r["after"]["activation_index"]));
          st["idx_fe_off"].add(g(r["paired"]["baseline_after"]["force_error_index"]));
          st["idx_act_off"].add(g(r["paired"]["baseline_after"]["activation_index"]));
        }
        if (r.contains("oracle")) {
          st["idx_fe_oracle"].add(g(r["oracle"]["after"]["force_error_index"]));
          st["idx_act_oracle"].add(g(r["oracle"]["after"]["activation_index"]));
          st["oracle_force_error_pct"].add(g(r["oracle"]["change_pct"]["force_error"]));
          st["oracle_activation_pct"].add(g(r["oracle"]["change_pct"]["activation"]));
          st["oracle_losses_per_episode"].add(g(r["oracle"]["contact"]["losses_per_episode"]));
          st["oracle_skew"].add(g(r["oracle"]["contact"]["force_velocity_skew"]));
        }
        st["losses_per_episode"].add(g(r["contact"]["losses_per_episode"]));
        st["contact_fraction"].add(g(r["contact"]["contact_fraction"]));
        st["operator_energy_J"].add(g(r["energy_balance"]["operator_to_teleoperator_J"]));
        st["pc_dissipated_J"].add(g(r["energy_balance"]["pc_dissipated_J"]));
        st["mean_penetration_mm"].add(1e3 * g(r["contact"]["mean_penetration_m"]));
        st["mean_contact_force_N"].add(g(r["contact"]["mean_contact_force_N"]));
        st["skew"].add(g(r["contact"]["force_velocity_skew"]));
        st["fluctuation_N"].add(g(r["contact"]["force_fluctuation_rms_N"]));
        st["peak_force_N"].add(g(r["contact"]["peak_force_N"]));
        st["nrmse_force_on"].add(g(r["nrmse_compensated_force"]["while_on"]));
        if (r.contains("environment_change")) {  // not recovered: counted in recovered, not in recovery_s
          st["recovery_s"].add(g(r["environment_change"]["recovery_s"]));
          st["recovered"].add(r["environment_change"]["recovered"].get<bool>() ? 1.0 : 0.0);
        }
        st["saturations"].add(g(r["stabilizer"]["saturation_count"]));
        st["lag_applied_before_ms"].add(g(r["force_lag"]["before"]["applied_ms"]));
        st["lag_applied_after_ms"].add(g(r["force_lag"]["after"]["applied_ms"]));
        st["lag_reflected_before_ms"].add(g(r["force_lag"]["before"]["before_stabilizer_ms"]));
        st["lag_reflected_after_ms"].add(g(r["force_lag"]["after"]["before_stabilizer_ms"]));
      }
    }
    json row;
    row["point"] = p;
    for (auto& [k, v] : st) row[k] = v.to_json();
    // pooled change: sum over seeds of the after-window index, vs the baseline's sum (robust when
    // a seed's baseline activation is ~0 and its own percentage explodes)
    auto pooled = [&](const char* on, const char* off) {
      double a = 0, b = 0;
      if (!st.count(on) || !st.count(off) || st[on].v.size() != st[off].v.size()) return json(nullptr);
      for (double x : st[on].v) a += x;
      for (double x : st[off].v) b += x;
      return b > 0 ? json(percent_change(b, a)) : json(nullptr);
    };
    row["pooled_change_pct"] = {{"force_error", pooled("idx_fe_on", "idx_fe_off")},
                                {"activation", pooled("idx_act_on", "idx_act_off")},
                                {"oracle_force_error", pooled("idx_fe_oracle", "idx_fe_off")},
                                {"oracle_activation", pooled("idx_act_oracle", "idx_act_off")}};
    if (progress) {
      std::string line;
      for (const auto& a : p) line += a + " ";
      for (auto& [k, v] : st) {
        const json jj = v.to_json();
        if (jj["mean"].is_number())
          line += fmt::format(" {}={:.2f}±{:.2f}", k, jj["mean"].get<double>(), jj["std"].get<double>());
      }
      bar.print_line(line);
    }
    rows.push_back(row);
  }
  out["mode"] = detail::name_of(kScenarioModeNames, mode);
  out["rows"] = rows;
  // The sweep's elapsed time (set-up, the runs on every thread, their references), against the
  // simulated time of the scenario runs themselves.
  out["timing"] = {{"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count()},
                   {"simulated_s", sim_total}};
  return out;
}

std::string format_sweep_table(const json& sw) {
  std::string o;
  const bool uni = sw["mode"] == detail::name_of(kScenarioModeNames, ScenarioMode::unilateral);
  std::vector<std::string> cols = uni ? std::vector<std::string>{"nrmse"}
                                      : std::vector<std::string>{"paired_force_error_pct", "paired_activation_pct",
                                                                 "oracle_force_error_pct", "oracle_activation_pct",
                                                                 "nrmse_force_on", "losses_per_episode",
                                                                 "baseline_losses_per_episode", "skew", "baseline_skew"};
  // An environment that changes during the run: the prediction error's recovery (change_recovery.hpp).
  if (!uni && !sw["rows"].empty() && sw["rows"][0].contains("recovered")) cols.insert(cols.end(), {"recovery_s", "recovered"});
  o += fmt::format("{:<34}", "point");
  for (auto& c : cols) o += fmt::format(" {:>22}", c);
  o += "\n";
  for (const auto& r : sw["rows"]) {
    std::string p;
    for (const auto& a : r["point"]) p += a.get<std::string>() + " ";
    o += fmt::format("{:<34}", p);
    for (auto& c : cols) {
      if (r.contains(c) && r[c]["mean"].is_number())
        o += fmt::format(" {:>14.2f} ± {:>5.2f}", r[c]["mean"].get<double>(), r[c]["std"].get<double>());
      else
        o += fmt::format(" {:>22}", "-");
    }
    o += "\n";
    if (r.contains("pooled_change_pct")) {
      auto f = [](const json& x) { return x.is_number() ? fmt::format("{:+.1f} %", x.get<double>()) : std::string("-"); };
      const json& pc = r["pooled_change_pct"];
      o += fmt::format("{:<34}  pooled over seeds: force error {}, activation {}; oracle {}, {}\n", "", f(pc["force_error"]),
                       f(pc["activation"]), f(pc["oracle_force_error"]), f(pc["oracle_activation"]));
    }
  }
  o += fmt::format("(mean ± std over {} seeds; paired = after-window change vs the same seed with the compensator "
                   "never switched on; oracle = the same with the current environment force (reference only); "
                   "losses = contact losses per intended-contact episode; skew = force-velocity correlation in "
                   "contact, Fig. 18: 0 = round, < 0 = delayed/oblique)\n", sw["seeds"].get<int>());
  if (std::find(cols.begin(), cols.end(), "recovered") != cols.end())
    o += "(recovery_s = from the first contact after the environment change until the prediction error f_compensated - "
         "f_env is back within 2x its steady RMS, over the recovered seeds; recovered = fraction of seeds that did)\n";
  return o;
}

}  // namespace phaselead::tools::simulate
