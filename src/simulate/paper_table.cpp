// phaselead-sim's printed table: one scenario's metrics with the paper's figure beside ours.
#include <cmath>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "simulate/runner.hpp"

namespace phaselead::tools::simulate {

using nlohmann::json;

std::string format_table(const Scenario& s, const json& j) {
  std::string o;
  auto row = [&](const std::string& name, const char* pkey, double ours) {
    auto it = s.paper.find(pkey);
    const std::string p = it == s.paper.end() ? std::string("-") : fmt::format("{:.1f}", it->second);
    o += fmt::format("  {:<44} {:>10} {:>10.2f}\n", name, p, ours);
  };
  auto get = [](const json& x) { return x.is_number() ? x.get<double>() : std::numeric_limits<double>::quiet_NaN(); };
  o += fmt::format("{} ({}), seed {}\n", s.name, s.paper_figure.empty() ? "no paper figure" : s.paper_figure, s.seed);
  o += fmt::format("  {:<44} {:>10} {:>10}\n", "metric", "paper", "ours");
  const json& r = j["results"];
  if (s.mode == ScenarioMode::unilateral) {
    row("NRMSE (compensated / delayed)", "nrmse", get(r["nrmse"]));
  } else {
    row("force error index change % (before->after)", "force_error_pct", get(r["change_pct"]["force_error"]));
    row("activation index change % (before->after)", "activation_pct", get(r["change_pct"]["activation"]));
    if (r.contains("paired")) {
      row("force error index change % (paired, same seed)", "force_error_pct", get(r["paired"]["change_pct"]["force_error"]));
      row("activation index change % (paired, same seed)", "activation_pct", get(r["paired"]["change_pct"]["activation"]));
    }
    if (r.contains("oracle")) {
      row("ORACLE force error change % (reference)", "-", get(r["oracle"]["change_pct"]["force_error"]));
      row("ORACLE activation change % (reference)", "-", get(r["oracle"]["change_pct"]["activation"]));
    }
    if (r.contains("contact")) {
      row("contact losses per episode (after)", "-", get(r["contact"]["losses_per_episode"]));
      row("force-velocity skew (Fig. 18; 0 = round)", "-", get(r["contact"]["force_velocity_skew"]));
      if (r.contains("paired")) {
        row("contact losses per episode (baseline)", "-", get(r["paired"]["baseline_contact"]["losses_per_episode"]));
        row("force-velocity skew (baseline)", "-", get(r["paired"]["baseline_contact"]["force_velocity_skew"]));
      }
    }
    row("NRMSE compensated force (while on)", "nrmse", get(r["nrmse_compensated_force"]["while_on"]));
    if (r.contains("environment_change")) {
      const json& c = r["environment_change"];
      row("env. change: steady prediction error [N]", "-", get(c["steady_level_N"]));
      row("env. change: felt after [s]", "-", get(c["felt_after_s"]));
      row("env. change: recovery [s] (within 2x)", "recovery_s", get(c["recovery_s"]));
    }
    if (r.contains("force_lag")) {
      row("force lag before switch-on [ms] (applied)", "lag_before_ms", get(r["force_lag"]["before"]["applied_ms"]));
      row("force lag after switch-on [ms] (applied)", "lag_after_ms", get(r["force_lag"]["after"]["applied_ms"]));
    }
    o += fmt::format("  {:<44} {:>10} {:>10}\n", "M-TDPC saturations", "-", r["stabilizer"]["saturation_count"].dump());
  }
  if (r.contains("timing"))
    o += fmt::format("  {:<44} {:>10} {:>10.0f}x\n", "speed (simulated s / wall s)", "-", get(r["timing"]["realtime_factor"]));
  if (!s.paper_note.empty()) o += "  paper: " + s.paper_note + "\n";
  return o;
}

}  // namespace phaselead::tools::simulate
