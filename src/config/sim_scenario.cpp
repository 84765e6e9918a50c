#include "config/sim_scenario.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "config/csv.hpp"
#include "config/delay_config.hpp"
#include "config/operator_config.hpp"
#include "config/input_file.hpp"
#include "config/key_ranges.hpp"
#include "config/memory_budget.hpp"
#include "config/params_io.hpp"

namespace phaselead::tools::sim {

namespace fs = std::filesystem;

namespace {

// Strict reader for one table: every key must be consumed, else "unknown key".
class Reader {
 public:
  /// `table`: the key_ranges() table of this section's numeric keys.
  Reader(const toml::table* t, std::string where, const char* table)
      : t_(t), where_(std::move(where)), table_(table) {}
  bool has(const char* k) const { return t_ && t_->contains(k); }
  /// Reads a number, finite and within its documented range (config/key_ranges.hpp).
  void num(const char* k, double& out) {
    mark(k);
    const KeyRange& range = key_range(table_, k);
    if (!t_) return;
    if (auto n = t_->get(k)) {
      if (auto v = n->value<double>()) { out = checked_value(range, *v, where_); return; }
      throw ToolError(fmt::format("{}: {} must be a number", where_, k));
    }
  }
  void integer(const char* k, int& out) {
    double d = out;
    num(k, d);
    out = static_cast<int>(d);  // whole and in range: checked by num()
  }
  void u64(const char* k, std::uint64_t& out) {
    double d = static_cast<double>(out);
    num(k, d);
    out = static_cast<std::uint64_t>(d);
  }
  void boolean(const char* k, bool& out) {
    mark(k);
    if (!t_) return;
    if (auto n = t_->get(k)) {
      if (auto v = n->value<bool>()) { out = *v; return; }
      throw ToolError(fmt::format("{}: {} must be true or false", where_, k));
    }
  }
  void str(const char* k, std::string& out) {
    mark(k);
    if (!t_) return;
    if (auto n = t_->get(k)) {
      if (auto v = n->value<std::string>()) { out = *v; return; }
      throw ToolError(fmt::format("{}: {} must be a string", where_, k));
    }
  }
  void skip(const char* k) { mark(k); }
  void finish() const {
    if (!t_) return;
    for (auto&& [k, v] : *t_)
      if (!seen_.count(std::string(k.str())))
        throw ToolError(fmt::format("{}: unknown key '{}'", where_, k.str()));
  }

 private:
  void mark(const char* k) { seen_.insert(k); }
  const toml::table* t_;
  std::string where_;
  const char* table_;
  std::set<std::string> seen_;
};

const toml::table* sub(const toml::table& t, const char* k) { return t[k].as_table(); }

void read_device(Reader r, SimDeviceParams& d) {
  r.num("mass", d.mass);
  r.num("viscous", d.viscous);
  r.num("force_max", d.force_max);
  r.num("encoder_resolution", d.encoder_resolution);
  r.num("velocity_cutoff_hz", d.velocity_cutoff_hz);
  r.boolean("force_sensor", d.force_sensor);
  r.num("force_noise_std", d.force_noise_std);
  r.integer("substeps", d.substeps);
  r.num("home", d.home);
  r.str("name", d.name);
  r.skip("source");  // documentation only
  r.finish();
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  Scenario s;
  s.path = path;
  s.base_dir = fs::path(path).parent_path().string();
  if (s.base_dir.empty()) s.base_dir = ".";
  check_input_file(path, kMaxTomlBytes, "scenario");
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw ToolError(fmt::format("{}: {}", path, e.description()));
  } catch (const std::exception& e) {
    throw ToolError(fmt::format("{}: {}", path, e.what()));
  }
  if (root.empty()) throw ToolError(fmt::format("{}: no settings (only comments or blank lines)", path));
  for (const auto& o : overrides) apply_override(root, o);
  s.effective = root;

  static const std::set<std::string> sections{"scenario", "devices", "operator", "environment", "rbmflc",
                                              "compensator", "stabilizer", "follower", "leader", "delay",
                                              "clock", "unilateral", "analysis", "paper"};
  for (auto&& [k, v] : root)
    if (!sections.count(std::string(k.str())))
      throw ToolError(fmt::format("{}: unknown section [{}]", path, k.str()));

  auto where = [&](const char* sec) { return fmt::format("{} [{}]", path, sec); };
  BilateralSimConfig& c = s.bilateral;
  double dt = 1e-3;
  {
    Reader r(sub(root, "scenario"), where("scenario"), "scenario");
    r.str("name", s.name);
    r.str("description", s.description);
    r.str("paper_figure", s.paper_figure);
    r.str("mode", s.mode);
    r.num("duration_s", c.duration_s);
    r.num("dt", dt);
    r.u64("seed", s.seed);
    r.num("warmup_s", s.warmup_s);
    r.finish();
    if (s.mode != "bilateral" && s.mode != "unilateral")
      throw ToolError(fmt::format("{}: mode must be bilateral or unilateral", where("scenario")));
    if (!(dt > 0)) throw ToolError(fmt::format("{}: dt must be > 0", where("scenario")));
  }
  if (s.name.empty()) s.name = fs::path(path).stem().string();
  c.dt = dt;
  c.leader.dt = c.follower.dt = c.leader_station.dt = c.follower_station.dt = dt;
  c.leader_station.mtdpc.dt = dt;

  // devices: file first, then inline overrides
  if (auto* dev = sub(root, "devices")) {
    Reader r(dev, where("devices"), "devices");
    std::string file;
    r.str("file", file);
    r.skip("leader");
    r.skip("follower");
    r.finish();
    if (!file.empty()) {
      fs::path fp(file);
      if (fp.is_relative()) fp = fs::path(s.base_dir) / fp;
      toml::table dt_file;
      check_input_file(fp.string(), kMaxTomlBytes, "device file");
      try {
        dt_file = toml::parse_file(fp.string());
      } catch (const std::exception& e) {
        throw ToolError(fmt::format("{}: cannot load device file {}: {}", path, fp.string(), e.what()));
      }
      for (auto&& [k, v] : dt_file)
        if (k.str() != "leader" && k.str() != "follower")
          throw ToolError(fmt::format("{}: unknown section [{}]", fp.string(), k.str()));
      if (auto* l = sub(dt_file, "leader")) read_device(Reader(l, fp.string() + " [leader]", "device"), c.leader);
      if (auto* f = sub(dt_file, "follower")) read_device(Reader(f, fp.string() + " [follower]", "device"), c.follower);
    }
    if (auto* l = sub(*dev, "leader")) read_device(Reader(l, where("devices.leader"), "device"), c.leader);
    if (auto* f = sub(*dev, "follower")) read_device(Reader(f, where("devices.follower"), "device"), c.follower);
  }
  {
    Reader r(sub(root, "operator"), where("operator"), "operator");
    auto& o = c.op;
    r.num("mass", o.mass);
    r.num("damping", o.damping);
    r.num("stiffness", o.stiffness);
    r.num("eop", o.eop);
    r.num("target_min", o.intention.target_min);
    r.num("target_max", o.intention.target_max);
    r.num("switch_hz_min", o.intention.switch_hz_min);
    r.num("switch_hz_max", o.intention.switch_hz_max);
    r.num("move_fraction", o.intention.move_fraction);
    for (const auto& k : operator_reaction_keys()) r.skip(k.c_str());
    r.skip("source");  // documentation only
    r.finish();
    read_operator_reaction(sub(root, "operator"), where("operator"), o.reaction, s.operator_task);
  }
  {
    Reader r(sub(root, "environment"), where("environment"), "environment");
    r.num("position", c.wall.position);
    r.num("stiffness", c.wall.stiffness);
    r.num("damping", c.wall.damping);
    r.finish();
  }
  // the reactive operator's internal model of the wall: where it starts, how stiff (learnt)
  c.op.reaction.wall_position = c.wall.home + c.wall.position;
  if (c.op.reaction.wall_stiffness < 0) c.op.reaction.wall_stiffness = c.wall.stiffness;
  // decomposer (shared by both stations and the unilateral run)
  CompensatorParams comp = preset("default", dt);
  if (auto* rb = sub(root, "rbmflc")) apply_rbmflc_table(*rb, comp, dt, path);
  std::string mode = "one_port", predictor = "rbmflc";
  double switch_on = 0.0;
  {
    Reader r(sub(root, "compensator"), where("compensator"), "compensator");
    r.str("mode", mode);
    r.str("predictor", predictor);
    r.num("xi", comp.xi);
    r.num("switch_on_s", switch_on);
    std::string est = "measured";
    r.str("delay_estimate", est);
    double cfg_ms = 0.0;
    r.num("configured_delay_ms", cfg_ms);
    r.num("output_min", c.leader_station.output_min);
    r.num("output_max", c.leader_station.output_max);
    r.finish();
    if (est == "measured") comp.delay = DelayEstimate::kMeasured;
    else if (est == "configured") comp.delay = DelayEstimate::kConfigured;
    else if (est == "filtered") comp.delay = DelayEstimate::kFiltered;
    else throw ToolError(fmt::format("{}: delay_estimate must be measured, filtered or configured", where("compensator")));
    comp.configured_delay_s = 1e-3 * cfg_ms;
  }
  CompensatorMode cmode;
  try {
    cmode = compensator_mode_from_string(mode);
    c.leader_station.predictor = compensator_predictor_from_string(predictor);
  } catch (const std::exception& e) {
    throw ToolError(fmt::format("{}: {}", where("compensator"), e.what()));
  }
  c.leader_station.mode = c.follower_station.mode = cmode;
  c.leader_station.compensator = comp;
  c.leader_station.adaptive = AdaptiveParams::defaults(dt);  // the force channel's bank (one-port)
  c.leader_station.adaptive.xi = comp.xi;
  c.leader_station.switch_on_s = switch_on;
  c.follower_station.rbmflc = comp.rbmflc;
  c.follower_station.decimation = comp.decimation;
  {
    Reader r(sub(root, "stabilizer"), where("stabilizer"), "stabilizer");
    auto& m = c.leader_station.mtdpc;
    m.xi_h = c.op.eop;
    r.boolean("enabled", c.leader_station.stabilizer);
    r.num("xi_h", m.xi_h);
    r.num("xi_r", m.xi_r);
    r.num("forgetting", m.forgetting);
    double win = 0.0;
    r.num("window_s", win);
    if (win > 0) m.forgetting = MtdpcParams<double>::forgetting_from_window(win, dt);
    r.num("lop0", m.lop0);
    r.num("alpha_max", m.alpha_max);
    r.num("epsilon", m.epsilon);
    r.finish();
  }
  {
    Reader r(sub(root, "follower"), where("follower"), "follower");
    auto& f = c.follower_station;
    r.num("kp", f.kp);
    r.num("kd", f.kd);
    r.num("c5", f.c5);
    double e = 1e3 * f.expected_delay_s, st = 1e3 * f.stale_timeout_s;
    r.num("expected_delay_ms", e);
    r.num("stale_timeout_ms", st);
    f.expected_delay_s = 1e-3 * e;
    f.stale_timeout_s = 1e-3 * st;
    r.finish();
  }
  // delays
  DelayParams l2f, f2l;
  if (auto* d = sub(root, "delay")) {
    for (auto&& [k, v] : *d)
      if (k.str() != "both" && k.str() != "leader_to_follower" && k.str() != "follower_to_leader")
        throw ToolError(fmt::format("{}: [delay.{}] unknown (both | leader_to_follower | follower_to_leader)", path, k.str()));
    try {
      if (auto* b = sub(*d, "both")) l2f = f2l = delay_params_from_toml(*b, {}, s.base_dir, where("delay.both"));
      if (auto* a = sub(*d, "leader_to_follower"))
        l2f = delay_params_from_toml(*a, l2f, s.base_dir, where("delay.leader_to_follower"));
      if (auto* b = sub(*d, "follower_to_leader"))
        f2l = delay_params_from_toml(*b, f2l, s.base_dir, where("delay.follower_to_leader"));
    } catch (const std::invalid_argument& e) {
      throw ToolError(e.what());  // already "FILE [delay.x]: ..."
    }
  }
  c.leader_to_follower = l2f;
  c.follower_to_leader = f2l;
  // nominal delays for stale detection: the profile's maximum
  auto nominal = [](const DelayParams& p) {
    switch (p.profile) {
      case DelayProfile::constant: return 1e-3 * p.constant_ms;
      case DelayProfile::triangular: return 1e-3 * p.tri_max_ms;
      case DelayProfile::trace: return 0.2;
    }
    return 0.1;
  };
  c.follower_station.expected_delay_s = std::max(c.follower_station.expected_delay_s, nominal(l2f));
  c.leader_station.expected_delay_s = nominal(f2l);
  {
    Reader r(sub(root, "leader"), where("leader"), "leader");
    auto& l = c.leader_station;
    double e = 1e3 * l.expected_delay_s, st = 1e3 * l.stale_timeout_s, rp = 1e3 * l.ramp_s;
    r.num("expected_delay_ms", e);
    r.num("stale_timeout_ms", st);
    r.num("ramp_ms", rp);
    l.expected_delay_s = 1e-3 * e;
    l.stale_timeout_s = 1e-3 * st;
    l.ramp_s = 1e-3 * rp;
    r.finish();
  }
  {
    Reader r(sub(root, "unilateral"), where("unilateral"), "unilateral");
    auto& u = s.unilateral;
    r.num("signal_noise_std", u.noise_std);
    r.num("target_min", u.signal.target_min);
    r.num("target_max", u.signal.target_max);
    r.num("switch_hz_min", u.signal.switch_hz_min);
    r.num("switch_hz_max", u.signal.switch_hz_max);
    r.finish();
    u.duration_s = c.duration_s;
    u.dt = dt;
    u.compensator = comp;
    u.delay = f2l;
  }
  {
    // Delay-estimate study: the follower's (unilateral: the source's) clock is off by an
    // imperfect offset estimate (phaselead/network/source_time_error.hpp).
    Reader r(sub(root, "clock"), where("clock"), "clock");
    double bias_ms = 0.0, noise_ms = 0.0, corr_s = 0.5;
    r.num("offset_error_ms", bias_ms);
    r.num("offset_noise_ms", noise_ms);
    r.num("offset_noise_correlation_s", corr_s);
    r.finish();
    c.follower_clock_error.bias_s = 1e-3 * bias_ms;
    c.follower_clock_error.noise_std_s = 1e-3 * noise_ms;
    c.follower_clock_error.correlation_s = corr_s;
  }
  {
    Reader r(sub(root, "analysis"), where("analysis"), "analysis");
    r.boolean("paired_baseline", s.paired_baseline);
    r.boolean("oracle", s.oracle);
    r.finish();
  }
  if (auto* p = sub(root, "paper")) {
    for (auto&& [k, v] : *p) {
      if (auto d = v.value<double>()) s.paper[std::string(k.str())] = *d;
      else if (auto str = v.value<std::string>()) {
        if (k.str() == "note") s.paper_note = *str;
      }
    }
  }

  // seeds from the master seed
  const std::uint64_t m = s.seed;
  c.op.intention.seed = m;
  c.leader.seed = m * 7919 + 11;
  c.follower.seed = m * 7919 + 12;
  c.leader_to_follower.seed = m * 7919 + 21;
  c.follower_to_leader.seed = m * 7919 + 22;
  s.unilateral.signal.seed = m;
  s.unilateral.delay.seed = m * 7919 + 22;
  c.follower_clock_error.seed = m * 7919 + 31;
  s.unilateral.time_error = c.follower_clock_error;

  // Memory before anything is allocated: phaselead-sim keeps three doubles per tick for the
  // lag analysis (the stations check their own, larger, log rows before the handshake).
  check_memory_need(run_ticks(c.duration_s, dt), 3 * sizeof(double), fmt::format("{} [scenario]", path));
  try {
    if (s.mode == "bilateral") c.validate();
    else {
      if (c.leader_station.predictor != CompensatorPredictor::rbmflc)
        throw std::invalid_argument("[compensator] predictor: the unilateral run compensates with the R-BMFLC only");
      s.unilateral.compensator.validate();
      s.unilateral.delay.validate();
      s.unilateral.signal.validate();
      s.unilateral.time_error.validate();
    }
  } catch (const std::invalid_argument& e) {
    throw ToolError(fmt::format("{}: {}", path, e.what()));
  }
  return s;
}

}  // namespace phaselead::tools::sim
