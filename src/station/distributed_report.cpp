#include "station/distributed_report.hpp"
#include "config/atomic_write.hpp"

#include <cmath>
#include <cstdio>
#include <map>

#include <fmt/format.h>

#include "config/csv.hpp"

namespace phaselead::tools {

namespace {
struct Cols {
  const CsvTable& t;
  double at(const char* name, std::size_t row) const {
    const int c = t.column_index(name);
    if (c < 0) throw ToolError(t.path + ": missing column '" + name + "'");
    return t.columns[static_cast<std::size_t>(c)][row];
  }
};
}  // namespace

std::vector<BilateralSample> join_logs(const std::string& dir, std::size_t* unmatched) {
  return join_tables(read_csv(dir + "/leader.csv"), read_csv(dir + "/follower.csv"), unmatched);
}

std::vector<BilateralSample> join_tables(const CsvTable& lt, const CsvTable& ft, std::size_t* unmatched) {
  Cols L{lt}, F{ft};
  std::map<std::int64_t, std::size_t> frow;
  for (std::size_t i = 0; i < ft.rows(); ++i) frow[std::llround(F.at("tick", i))] = i;
  std::vector<BilateralSample> out;
  out.reserve(lt.rows());
  std::size_t miss = 0;
  for (std::size_t i = 0; i < lt.rows(); ++i) {
    const auto it = frow.find(std::llround(L.at("tick", i)));
    if (it == frow.end()) {
      ++miss;
      continue;
    }
    const std::size_t j = it->second;
    BilateralSample s;
    s.t = L.at("t", i);
    s.intention = L.at("intention", i);
    s.xl = L.at("xl", i);
    s.vl = L.at("vl", i);
    s.vl_meas = L.at("vl_meas", i);
    s.f_operator = L.at("f_operator", i);
    s.f_received = L.at("f_received", i);
    s.f_compensated = L.at("f_compensated", i);
    s.f_applied = L.at("f_applied", i);
    s.alpha = L.at("alpha", i);
    s.energy = L.at("energy", i);
    s.energy_after = L.at("energy_after", i);
    s.delay_f2l = L.at("delay_f2l", i);
    s.compensator_on = L.at("compensator_on", i) != 0;
    s.saturated = L.at("saturated", i) != 0;
    s.stale_leader = L.at("stale_leader", i) != 0;
    s.xf = F.at("xf", j);
    s.vf = F.at("vf", j);
    s.f_env = F.at("f_env", j);
    s.delay_l2f = F.at("delay_l2f", j);
    s.stale_follower = F.at("stale_follower", j) != 0;
    out.push_back(s);
  }
  if (unmatched) *unmatched = miss + (ft.rows() > out.size() ? ft.rows() - out.size() : 0);
  return out;
}

std::vector<BilateralSample> run_simulation(const BilateralSimConfig& cfg) {
  BilateralSim<double, 1> sim(cfg);
  std::vector<BilateralSample> out;
  out.reserve(static_cast<std::size_t>(sim.steps()));
  while (!sim.done()) out.push_back(sim.step());
  return out;
}

nlohmann::json paired_json(const nlohmann::json& with, const nlohmann::json& baseline) {
  return {{"force_error_after_baseline", baseline["force_error_after"]},
          {"activation_after_baseline", baseline["activation_after"]},
          {"force_error_change_pct", percent_change(baseline["force_error_after"].get<double>(), with["force_error_after"].get<double>())},
          {"activation_change_pct", percent_change(baseline["activation_after"].get<double>(), with["activation_after"].get<double>())}};
}

nlohmann::json metrics_json(const std::vector<BilateralSample>& s, const BilateralSimConfig& cfg, double warmup_s,
                            double switch_s) {
  BilateralMetrics m(cfg.duration_s, switch_s >= 0 ? switch_s : cfg.leader_station.switch_on_s, warmup_s, cfg.dt);
  for (const auto& x : s) m.add(x);
  const double fe_b = m.before().force_error.value(), fe_a = m.after().force_error.value();
  const double ac_b = m.before().activation.value(), ac_a = m.after().activation.value();
  return {
      {"samples", s.size()},
      {"window_before_s", {m.before().t0, m.before().t1}},
      {"window_after_s", {m.after().t0, m.after().t1}},
      {"force_error_before", fe_b},
      {"force_error_after", fe_a},
      {"force_error_change_pct", percent_change(fe_b, fe_a)},
      {"activation_before", ac_b},
      {"activation_after", ac_a},
      {"activation_change_pct", percent_change(ac_b, ac_a)},
      {"force_error_overall", m.overall().force_error.value()},
      {"activation_overall", m.overall().activation.value()},
      {"nrmse_compensated_force", m.nrmse().nrmse()},
      {"saturations", m.saturations()},
      {"min_observer_energy", m.min_energy_after()},
      {"finite", m.finite()},
  };
}

nlohmann::json agreement_json(const std::vector<BilateralSample>& a, const std::vector<BilateralSample>& b) {
  std::map<std::int64_t, const BilateralSample*> bt;
  for (const auto& x : b) bt[std::llround(x.t * 1000.0)] = &x;
  double max_df = 0, sum_df2 = 0, sum_f2 = 0, max_dx = 0;
  std::size_t n = 0, identical = 0;
  for (const auto& x : a) {
    const auto it = bt.find(std::llround(x.t * 1000.0));
    if (it == bt.end()) continue;
    const BilateralSample& y = *it->second;
    const double df = std::abs(x.f_applied - y.f_applied);
    max_df = std::max(max_df, df);
    max_dx = std::max({max_dx, std::abs(x.xl - y.xl), std::abs(x.xf - y.xf)});
    sum_df2 += df * df;
    sum_f2 += y.f_applied * y.f_applied;
    if (df == 0.0 && x.xl == y.xl && x.xf == y.xf) ++identical;
    ++n;
  }
  return {{"common_ticks", n},
          {"bit_identical_ticks", identical},
          {"max_abs_diff_f_applied_N", max_df},
          {"rms_diff_f_applied_rel", n && sum_f2 > 0 ? std::sqrt(sum_df2 / sum_f2) : 0.0},
          {"max_abs_diff_position_m", max_dx}};
}

void write_samples_csv(const std::string& path, const std::vector<BilateralSample>& s) {
  write_file_atomically(path, [&](std::FILE* f) {
  // phaselead-sim's per-tick CSV columns, so apps/scripts/plot_sim.py plots it unchanged.
  std::fputs("t,intention,xl,vl,vl_meas,xf,vf,f_operator,f_env,f_received,f_compensated,f_applied,alpha,"
             "energy,energy_after,delay_l2f_ms,delay_f2l_ms,comp_on,saturated,stale_leader,stale_follower\n", f);
  const double nan = std::nan("");  // no sample received yet (logged as -1 s)
  for (const auto& x : s)
    fmt::print(f, "{:.3f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g},{},{},{},{}\n",
               x.t, x.intention, x.xl, x.vl, x.vl_meas, x.xf, x.vf, x.f_operator, x.f_env, x.f_received, x.f_compensated,
               x.f_applied, x.alpha, x.energy, x.energy_after, x.delay_l2f < 0 ? nan : 1e3 * x.delay_l2f, x.delay_f2l < 0 ? nan : 1e3 * x.delay_f2l, int(x.compensator_on),
               int(x.saturated), int(x.stale_leader), int(x.stale_follower));
  });
}

}  // namespace phaselead::tools
