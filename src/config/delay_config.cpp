#include "config/delay_config.hpp"

#include <filesystem>
#include <set>
#include <stdexcept>

#include "config/delay_trace_csv.hpp"
#include "config/input_file.hpp"
#include "config/key_ranges.hpp"

namespace phaselead::tools {

namespace {
// Reads t[key] into out if present: numbers finite and within their documented range.
template <class T>
void get(const toml::table& t, const char* key, T& out, const std::string& where) {
  if (auto n = t[key]) {
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::uint64_t>) {
      if (auto v = n.template value<double>()) {
        out = static_cast<T>(checked_value(key_range("delay", key), *v, where));
        return;
      }
    } else if constexpr (std::is_same_v<T, bool>) {
      if (auto v = n.template value<bool>()) { out = *v; return; }
    } else {
      if (auto v = n.template value<std::string>()) { out = *v; return; }
    }
    throw std::invalid_argument(where + ": bad type for '" + key + "'");
  }
}

// Reads the enum named by t[key] (a string from the enum's name table) into out if present.
template <class E, std::size_t N>
void get_enum(const toml::table& t, const char* key, const detail::EnumNames<E, N>& names, E& out,
              const std::string& where) {
  std::string s;
  get(t, key, s, where);
  if (s.empty()) return;
  if (const auto v = detail::value_named(names, s)) out = *v;
  else throw std::invalid_argument(where + ": unknown " + key + " '" + s + "'");
}
}  // namespace

DelayParams delay_params_from_toml(const toml::table& t, const DelayParams& defaults,
                                   const std::string& base_dir, const std::string& where) {
  static const std::set<std::string> known{
      "profile", "constant_ms", "tri_min_ms", "tri_max_ms", "tri_freq_hz", "tri_phase", "trace",
      "trace_loop", "jitter", "jitter_ms", "loss", "loss_prob", "ge_p_good_to_bad",
      "ge_p_bad_to_good", "ge_loss_good", "ge_loss_bad", "fifo", "min_delay_ms", "seed"};
  for (auto&& [k, v] : t) {
    if (!known.count(std::string(k.str())))
      throw std::invalid_argument(where + ": unknown key '" + std::string(k.str()) + "'");
  }
  DelayParams p = defaults;
  get_enum(t, "profile", kDelayProfileNames, p.profile, where);
  get(t, "constant_ms", p.constant_ms, where);
  get(t, "tri_min_ms", p.tri_min_ms, where);
  get(t, "tri_max_ms", p.tri_max_ms, where);
  get(t, "tri_freq_hz", p.tri_freq_hz, where);
  get(t, "tri_phase", p.tri_phase, where);
  std::string trace;
  get(t, "trace", trace, where);
  if (!trace.empty()) {
    std::filesystem::path tp(trace);
    if (tp.is_relative()) tp = std::filesystem::path(base_dir) / tp;
    p.trace_path = tp.string();
    check_input_file(p.trace_path, kMaxTraceBytes, where + " trace");
    p.trace = load_delay_trace_csv(p.trace_path);
  }
  get(t, "trace_loop", p.trace_loop, where);
  get_enum(t, "jitter", kJitterKindNames, p.jitter, where);
  get(t, "jitter_ms", p.jitter_ms, where);
  get_enum(t, "loss", kLossKindNames, p.loss, where);
  get(t, "loss_prob", p.loss_prob, where);
  get(t, "ge_p_good_to_bad", p.ge_p_good_to_bad, where);
  get(t, "ge_p_bad_to_good", p.ge_p_bad_to_good, where);
  get(t, "ge_loss_good", p.ge_loss_good, where);
  get(t, "ge_loss_bad", p.ge_loss_bad, where);
  get(t, "fifo", p.fifo, where);
  get(t, "min_delay_ms", p.min_delay_ms, where);
  get(t, "seed", p.seed, where);
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  return p;
}

toml::table delay_params_to_toml(const DelayParams& p) {
  toml::table t;
  t.insert("profile", to_string(p.profile));
  t.insert("constant_ms", p.constant_ms);
  t.insert("tri_min_ms", p.tri_min_ms);
  t.insert("tri_max_ms", p.tri_max_ms);
  t.insert("tri_freq_hz", p.tri_freq_hz);
  t.insert("tri_phase", p.tri_phase);
  if (!p.trace_path.empty()) t.insert("trace", p.trace_path);
  t.insert("trace_loop", p.trace_loop);
  t.insert("jitter", to_string(p.jitter));
  t.insert("jitter_ms", p.jitter_ms);
  t.insert("loss", to_string(p.loss));
  t.insert("loss_prob", p.loss_prob);
  t.insert("ge_p_good_to_bad", p.ge_p_good_to_bad);
  t.insert("ge_p_bad_to_good", p.ge_p_bad_to_good);
  t.insert("ge_loss_good", p.ge_loss_good);
  t.insert("ge_loss_bad", p.ge_loss_bad);
  t.insert("fifo", p.fifo);
  t.insert("min_delay_ms", p.min_delay_ms);
  t.insert("seed", static_cast<std::int64_t>(p.seed));
  return t;
}

}  // namespace phaselead::tools
