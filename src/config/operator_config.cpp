#include "config/operator_config.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include "config/csv.hpp"
#include "config/key_ranges.hpp"

namespace phaselead::tools {

const std::vector<std::string>& operator_reaction_keys() {
  static const std::vector<std::string> keys{
      "model", "task", "contact_stiffness", "contact_damping", "reaction_ms", "anticipation_ms", "activation_ms",
      "deactivation_ms", "contact_threshold_N", "force_gain", "max_correction_m", "modulation_N", "modulation_hz",
      "press_speed", "wall_stiffness_estimate"};
  return keys;
}

void read_operator_reaction(const toml::table* t, const std::string& where, OperatorReactionParams& q,
                            std::string& task) {
  auto num = [&](const char* k, double& out, double scale = 1.0) {
    if (!t) return;
    if (auto n = t->get(k)) {
      auto v = n->value<double>();
      if (!v) throw ToolError(fmt::format("{}: {} must be a number", where, k));
      out = checked_value(key_range("operator", k), *v, where) * scale;
    }
  };
  auto str = [&](const char* k, std::string& out) {
    if (!t) return;
    if (auto n = t->get(k)) {
      auto v = n->value<std::string>();
      if (!v) throw ToolError(fmt::format("{}: {} must be a string", where, k));
      out = *v;
    }
  };
  std::string model = q.enabled ? "reactive" : "fixed";
  str("model", model);
  str("task", task);
  if (model != "fixed" && model != "reactive") throw ToolError(fmt::format("{}: model must be fixed or reactive", where));
  if (task != "point_to_point" && task != "tap" && task != "press_and_hold")
    throw ToolError(fmt::format("{}: task must be point_to_point, tap or press_and_hold", where));
  q.enabled = model == "reactive";
  num("contact_stiffness", q.contact_stiffness);
  num("contact_damping", q.contact_damping);
  num("reaction_ms", q.reaction_s, 1e-3);
  num("anticipation_ms", q.anticipation_s, 1e-3);
  num("activation_ms", q.activation_s, 1e-3);
  num("deactivation_ms", q.deactivation_s, 1e-3);
  num("contact_threshold_N", q.contact_threshold_N);
  num("force_gain", q.force_gain);
  num("max_correction_m", q.max_correction_m);
  num("modulation_N", q.modulation_N);
  num("modulation_hz", q.modulation_hz);
  num("press_speed", q.press_speed);
  q.wall_stiffness = -1;  // the scenario's wall unless estimated otherwise
  num("wall_stiffness_estimate", q.wall_stiffness);
}

}  // namespace phaselead::tools
