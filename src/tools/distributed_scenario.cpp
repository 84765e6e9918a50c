// Scenario loading for the distributed processes.
//
// TEMPORARY SCAFFOLD: phaselead-sim's scenario loader (issue 3) is not in the tree yet. Until it
// lands this reads only what the distributed demo needs, on top of BilateralSimConfig's
// defaults: [delay.*] via delay_config, duration_s, and [compensator] mode / xi / switch_on_s.
// When the simulator's loader exists, this function must become a one-line call to it.
#include <filesystem>

#include "tools/delay_config.hpp"
#include "tools/netshim.hpp"
#include "tools/params_io.hpp"
#include "tools/station_process.hpp"

namespace phaselead::tools {

BilateralSimConfig load_distributed_scenario(const std::string& path, double duration_override_s,
                                             const std::string& params_file, toml::table* raw) {
  toml::table t = toml::parse_file(path);
  const auto base = std::filesystem::path(path).parent_path().string();
  BilateralSimConfig c;
  c.duration_s = t["duration_s"].value_or(c.duration_s);
  const auto np = netshim_params_from_scenario(t, base.empty() ? "." : base);
  c.leader_to_follower = np.leader_to_follower;
  c.follower_to_leader = np.follower_to_leader;
  CompensatorParams cp = params_file.empty() ? preset("default", c.dt) : load_params_file(params_file, c.dt);
  if (const auto* ct = t["compensator"].as_table()) {
    c.leader_station.mode = compensator_mode_from_string((*ct)["mode"].value_or(std::string("one_port")));
    cp.xi = (*ct)["xi"].value_or(cp.xi);
    c.leader_station.switch_on_s = (*ct)["switch_on_s"].value_or(0.0);
  }
  c.leader_station.compensator = cp;
  c.follower_station.mode = c.leader_station.mode;
  c.follower_station.rbmflc = cp.rbmflc;
  c.leader_station.expected_delay_s = 1e-3 * (c.follower_to_leader.profile == DelayProfile::triangular
                                                  ? c.follower_to_leader.tri_max_ms
                                                  : c.follower_to_leader.constant_ms);
  c.follower_station.expected_delay_s = 1e-3 * (c.leader_to_follower.profile == DelayProfile::triangular
                                                    ? c.leader_to_follower.tri_max_ms
                                                    : c.leader_to_follower.constant_ms);
  if (duration_override_s > 0) c.duration_s = duration_override_s;
  c.validate();
  if (raw) *raw = std::move(t);
  return c;
}

}  // namespace phaselead::tools
