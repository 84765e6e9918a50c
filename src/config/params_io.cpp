#include "config/params_io.hpp"

#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "config/atomic_write.hpp"
#include "config/csv.hpp"
#include "config/input_file.hpp"
#include "config/key_ranges.hpp"

namespace phaselead::tools {

const char* preset_names() { return "default (= tuned), tuned, hand, paper"; }

CompensatorParams preset(const std::string& name, double sample_dt) {
  CompensatorParams p;
  if (name == "default" || name == "tuned") {
    // phaselead-tune (issue 5; scenarios/params/tuned.toml, `phaselead-tune --out out/tune`):
    // f_max minimised the ANC (eq. 15) over f_max 1..5 Hz x delay 50..150 ms; alpha, lambda, delta
    // minimise the mean NC over those delays, 40 seeded NLopt BOBYQA starts, 6 reaching signals x
    // 20 s at 1 kHz; xi from the xi sweep at 100 ms. Memory form (eq. 11), so the factors are
    // right at any sample rate: tau_alpha = 8.6 s, tau_lambda = 21 ms (factor = e^(-dt/tau)).
    p.rbmflc = RbmflcParams::defaults();  // the same values, compiled into the library
    p.rbmflc.alpha = forgetting_from_memory(0.94380606064779027, 0.5, sample_dt);
    p.rbmflc.lambda = forgetting_from_memory(6.2078413697535925e-11, 0.5, sample_dt);
    p.xi = 1.0;
  } else if (name == "hand") {
    // The earlier hand-picked default (coarse sweep): rho 0.32/0.40 over 0.5 s at 1 kHz, delta 0.1.
    p.rbmflc = RbmflcParams::hand();
    p.rbmflc.alpha = forgetting_from_memory(0.40, 0.5, sample_dt);
    p.rbmflc.lambda = forgetting_from_memory(0.32, 0.5, sample_dt);
    p.xi = 1.2;
  } else if (name == "paper") {
    p.rbmflc = RbmflcParams::paper();
    p.xi = 1.2;
  } else {
    throw ToolError(fmt::format("unknown preset '{}' (known: {})", name, preset_names()));
  }
  p.rbmflc.update_dt = sample_dt;
  return p;
}

namespace {
// A number, finite and within its documented range (config/key_ranges.hpp, table "rbmflc").
double number(const toml::node& n, const std::string& key, const std::string& where) {
  if (auto v = n.value<double>()) return checked_value(key_range("rbmflc", key), *v, where + " [rbmflc]");
  throw ToolError(fmt::format("{}: [rbmflc] {} must be a number", where, key));
}
}  // namespace

void apply_rbmflc_table(const toml::table& t, CompensatorParams& p, double sample_dt, const std::string& where) {
  static const std::set<std::string> known{"preset", "f_min", "f_max", "df", "lambda", "alpha", "rho_lambda",
                                           "rho_alpha", "window_s", "delta", "update", "decimation", "xi",
                                           "steady_tolerance", "cg_tolerance", "cg_max_iterations", "comment"};
  for (auto&& [k, v] : t)
    if (!known.count(std::string(k.str())))
      throw ToolError(fmt::format("{}: [rbmflc] unknown key '{}'", where, k.str()));
  if (auto s = t["preset"].value<std::string>()) {
    const CompensatorParams base = preset(*s, sample_dt);
    p = base;
  }
  auto& r = p.rbmflc;
  if (auto n = t.get("f_min")) r.grid.f_min = number(*n, "f_min", where);
  if (auto n = t.get("f_max")) r.grid.f_max = number(*n, "f_max", where);
  if (auto n = t.get("df")) r.grid.df = number(*n, "df", where);
  if (auto n = t.get("delta")) r.delta = number(*n, "delta", where);
  if (auto n = t.get("xi")) p.xi = number(*n, "xi", where);
  if (auto n = t.get("decimation")) p.decimation = static_cast<int>(number(*n, "decimation", where));
  if (auto n = t.get("cg_max_iterations"))
    r.cg_max_iterations = static_cast<int>(number(*n, "cg_max_iterations", where));
  if (auto n = t.get("steady_tolerance")) r.steady_tolerance = number(*n, "steady_tolerance", where);
  if (auto n = t.get("cg_tolerance")) r.cg_tolerance = number(*n, "cg_tolerance", where);
  if (auto s = t["update"].value<std::string>()) {
    try {
      r.update = gain_update_from_string(*s);
    } catch (const std::exception& e) {
      throw ToolError(fmt::format("{}: [rbmflc] {}", where, e.what()));
    }
  }
  r.update_dt = sample_dt * p.decimation;
  const bool per_update = t.contains("lambda") || t.contains("alpha");
  const bool memory = t.contains("rho_lambda") || t.contains("rho_alpha") || t.contains("window_s");
  if (per_update && memory)
    throw ToolError(fmt::format("{}: [rbmflc] give lambda/alpha per update or rho_lambda/rho_alpha/window_s, not both", where));
  if (per_update) {
    if (auto n = t.get("lambda")) r.lambda = number(*n, "lambda", where);
    if (auto n = t.get("alpha")) r.alpha = number(*n, "alpha", where);
  }
  if (memory) {
    if (!(t.contains("rho_lambda") && t.contains("rho_alpha") && t.contains("window_s")))
      throw ToolError(fmt::format("{}: [rbmflc] the memory form needs rho_lambda, rho_alpha and window_s", where));
    const double w = number(*t.get("window_s"), "window_s", where);
    try {
      r.lambda = forgetting_from_memory(number(*t.get("rho_lambda"), "rho_lambda", where), w, r.update_dt);
      r.alpha = forgetting_from_memory(number(*t.get("rho_alpha"), "rho_alpha", where), w, r.update_dt);
    } catch (const std::invalid_argument& e) {
      throw ToolError(fmt::format("{}: [rbmflc] {}", where, e.what()));
    }
  }
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw ToolError(fmt::format("{}: [rbmflc] {}", where, e.what()));
  }
}

CompensatorParams load_params_file(const std::string& path, double sample_dt) {
  check_input_file(path, kMaxTomlBytes, "parameter file");
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw ToolError(fmt::format("{}:{}: {}", path, e.source().begin.line, e.description()));
  }
  const toml::table* t = root["rbmflc"].as_table();
  if (!t) throw ToolError(fmt::format("{}: no [rbmflc] table", path));
  CompensatorParams p = preset("default", sample_dt);
  apply_rbmflc_table(*t, p, sample_dt, path);
  return p;
}

void write_params_file(const std::string& path, const CompensatorParams& p, const std::string& comment) {
  std::ostringstream out;
  std::string c = comment;
  for (std::size_t i = 0; (i = c.find('\n', i)) != std::string::npos; i += 3) c.replace(i, 1, "\n# ");
  out << "# " << c << "\n[rbmflc]\n";
  const auto& r = p.rbmflc;
  out << fmt::format("f_min = {}\nf_max = {}\ndf = {}\nlambda = {:.17g}\nalpha = {:.17g}\ndelta = {:.17g}\n", r.grid.f_min,
                     r.grid.f_max, r.grid.df, r.lambda, r.alpha, r.delta);
  out << fmt::format("update = \"{}\"\ndecimation = {}\nxi = {}\n", to_string(r.update), p.decimation, p.xi);
  out << fmt::format("# per-update factors at update_dt = {} s\n", r.update_dt);
  write_text_atomically(path, out.str());
}

}  // namespace phaselead::tools
