// phaselead-report: metrics of a distributed run (leader.csv + follower.csv in --log-dir), the
// paper's figures beside ours, and optionally the in-process simulator on the same scenario and
// seeds for comparison (--compare-sim), with a pass/fail tolerance for tests (--tolerance-pct).
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "tools/app_common.hpp"
#include "tools/distributed_report.hpp"
#include "tools/station_process.hpp"

using namespace phaselead;
using namespace phaselead::tools;

int main(int argc, char** argv) {
  CLI::App app{"phaselead-report: metrics of a distributed run, beside the paper's and the simulator's"};
  std::string scenario, dir = ".", params;
  double duration = -1, warmup = 3.0, tol_pct = -1, tol_pp = -1;
  bool compare = false;
  std::vector<double> paper;
  app.add_option("scenario", scenario, "the scenario the run used")->required();
  app.add_option("--log-dir", dir, "directory with leader.csv and follower.csv");
  app.add_option("--duration", duration, "the --duration the run used");
  app.add_option("--params", params, "the --params the run used");
  app.add_option("--warmup", warmup, "metrics warm-up [s] (the before-window starts after it)");
  app.add_flag("--compare-sim", compare, "also run phaselead-sim's simulator on the same scenario");
  app.add_option("--tolerance-pct", tol_pct,
                 "fail (exit 5) if a force-error / activation index differs from the simulator's by more "
                 "than this many percent of the simulator's value");
  app.add_option("--tolerance-pp", tol_pp,
                 "fail (exit 5) if a % change differs from the simulator's by more than this many points");
  app.add_option("--paper", paper, "paper's force-error and activation % change (default: Fig. 19 at xi=1.2)")
      ->expected(2);
  CLI11_PARSE(app, argc, argv);
  if (paper.empty()) paper = {-40.0, -79.0};
  try {
    toml::table raw;
    const BilateralSimConfig cfg = load_distributed_scenario(scenario, duration, params, &raw);
    std::size_t unmatched = 0;
    const auto dist = join_logs(dir, &unmatched);
    nlohmann::json j;
    j["distributed"] = metrics_json(dist, cfg, warmup);
    j["unmatched_ticks"] = unmatched;
    std::vector<BilateralSample> sim;
    if (compare) {
      sim = run_simulation(cfg);
      j["simulator"] = metrics_json(sim, cfg, warmup);
      j["agreement"] = agreement_json(dist, sim);
    }
    write_samples_csv((std::filesystem::path(dir) / "distributed_samples.csv").string(), dist);
    const auto& d = j["distributed"];
    fmt::print("\n{:<34} {:>10} {:>12} {:>13}\n", "metric (Fig. 19 condition)", "paper", compare ? "simulator" : "", "distributed");
    auto row = [&](const char* label, const char* key, double paper_v, const char* unit) {
      const std::string pv = std::isnan(paper_v) ? "-" : fmt::format("{:.1f}{}", paper_v, unit);
      const std::string sv = compare ? fmt::format("{:.3f}{}", j["simulator"][key].get<double>(), unit) : "";
      fmt::print("{:<34} {:>10} {:>12} {:>13}\n", label, pv, sv, fmt::format("{:.3f}{}", d[key].get<double>(), unit));
    };
    const double nan = std::nan("");
    row("force error index, before", "force_error_before", nan, "");
    row("force error index, after", "force_error_after", nan, "");
    row("force error change", "force_error_change_pct", paper[0], " %");
    row("activation index, before", "activation_before", nan, "");
    row("activation index, after", "activation_after", nan, "");
    row("activation change", "activation_change_pct", paper[1], " %");
    row("NRMSE compensated force", "nrmse_compensated_force", nan, "");
    int rc = 0;
    if (compare) {
      const auto& a = j["agreement"];
      fmt::print("agreement: {} common ticks, {} bit-identical, max |df_applied| {:.3g} N, rel. RMS {:.3g}\n",
                 a["common_ticks"].get<std::size_t>(), a["bit_identical_ticks"].get<std::size_t>(),
                 a["max_abs_diff_f_applied_N"].get<double>(), a["rms_diff_f_applied_rel"].get<double>());
      auto rel = [&](const char* k) {
        const double s = j["simulator"][k].get<double>(), x = d[k].get<double>();
        return s != 0 ? 100.0 * std::abs(x - s) / std::abs(s) : (x == 0 ? 0.0 : 1e9);
      };
      auto pp = [&](const char* k) { return std::abs(d[k].get<double>() - j["simulator"][k].get<double>()); };
      nlohmann::json dev = {{"force_error_before_pct", rel("force_error_before")},
                            {"force_error_after_pct", rel("force_error_after")},
                            {"activation_before_pct", rel("activation_before")},
                            {"activation_after_pct", rel("activation_after")},
                            {"force_error_change_pp", pp("force_error_change_pct")},
                            {"activation_change_pp", pp("activation_change_pct")}};
      j["deviation"] = dev;
      bool fail = false;
      if (tol_pct >= 0)
        for (const char* k : {"force_error_before_pct", "force_error_after_pct", "activation_before_pct", "activation_after_pct"})
          fail = fail || !(dev[k].get<double>() <= tol_pct);
      if (tol_pp >= 0)
        for (const char* k : {"force_error_change_pp", "activation_change_pp"}) fail = fail || !(dev[k].get<double>() <= tol_pp);
      j["within_tolerance"] = !fail;
      if (tol_pct >= 0 || tol_pp >= 0)
        fmt::print("tolerance ({} % of index, {} pp of change): {}\n", tol_pct, tol_pp, fail ? "EXCEEDED" : "ok");
      if (fail) rc = 5;
    }
    write_json((std::filesystem::path(dir) / "report.json").string(), j);
    return rc;
  } catch (const std::exception& e) {
    std::cerr << "phaselead-report: " << e.what() << "\n";
    return kExitUsage;
  }
}
