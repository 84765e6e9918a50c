#pragma once
// What the distributed executables (leader, follower, netshim, report) share: their common
// command-line options, the configuration hash, and JSON for loop statistics and channel counters.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "io/exit_code.hpp"
#include "phaselead/detail/enum_names.hpp"
#include "phaselead/rt/loop_statistics.hpp"
#include "phaselead/rt/realtime_policy.hpp"
#include "transport/lcm_comm.hpp"

namespace CLI {
class App;  // <CLI/CLI.hpp>: only the files that build or parse a command line include it
}  // namespace CLI

namespace phaselead::tools {

/// --clocks: how a process relates its clock to the leader's.
enum class ClockSource {
  estimate,      ///< time transfer with the leader (transport/time_sync.hpp)
  synchronised,  ///< the hosts' clocks already agree (chrony / PTP): nothing estimated
};
inline constexpr detail::EnumNames<ClockSource, 2> kClockSourceNames{{
    {ClockSource::estimate, "estimate"}, {ClockSource::synchronised, "synchronised"}}};

/// Options every distributed process takes on top of the scenario file.
struct DistributedOptions {
  std::string scenario;                 ///< scenario TOML (same file as phaselead-sim)
  std::string lcm_url{kDefaultLcmUrl};  ///< --lcm-url: the base (control) group
  LcmGroups lcm_groups{LcmGroups::per_direction};  ///< --lcm-groups, a kLcmGroupsNames name
  std::string prefix{"PHASELEAD_"};     ///< --channel-prefix
  double duration_s{-1};                ///< --duration; <0: the scenario's
  RealtimePolicy rt{RealtimePolicy::best_effort};  ///< --rt, a kRealtimePolicyNames name
  int priority{80};                     ///< --priority (SCHED_FIFO)
  int cpu{-1};                          ///< --cpu (pin the real-time thread)
  std::string log_dir{"."};             ///< --log-dir (CSV logs and JSON statistics)
  double wait_timeout_s{20.0};          ///< --wait-timeout: how long to wait for the peer
  std::vector<std::string> sets;        ///< --set section.key=value (phaselead-sim's overrides)
  std::int64_t seed{-1};                ///< --seed master seed (<0: the scenario's)
  bool quiet{false};
  std::string key_file;                 ///< --key (default $PHASELEAD_KEY_FILE): pre-shared session key
  bool insecure{false};                 ///< --insecure: no authentication (announced at every start)
  ClockSource clocks{ClockSource::estimate};      ///< --clocks, a kClockSourceNames name
  double test_clock_ppm{0};             ///< --test-clock-ppm: run this process's clock fast/slow (tests)
  void add_to(CLI::App& app);
  /// --key / --insecure (leader, follower, netshim: the processes on the links).
  void add_auth_to(CLI::App& app);
  /// The authenticator of --key, or null with --insecure (announced on stderr as `program`).
  /// Throws ToolError for neither or both, and for a key file that load_key_file refuses.
  std::shared_ptr<const MessageAuthenticator> authenticator(const std::string& program) const;
  /// Applies the clock-rate test hook (--test-clock-ppm); call once at process start.
  void apply_test_hooks() const;
  bool clocks_synchronised() const {
    return clocks == ClockSource::synchronised;
  }
  /// The scenario overrides these options imply, in phaselead-sim's `--set` syntax.
  std::vector<std::string> overrides() const;
  RealtimeParams realtime() const;
  /// LcmComm's parameters of these options (URL, groups, prefix; no key, normal priority).
  LcmComm::Params comm_params() const {
    LcmComm::Params p{lcm_url, prefix};
    p.groups = lcm_groups;
    return p;
  }
};

/// Hash of what the processes must agree on: the scenario's canonical TOML (runtime-only
/// tables [distributed] and [output] removed) plus the effective duration.
std::int64_t config_hash(const toml::table& scenario, double duration_s);

nlohmann::json to_json(const LoopSummary& s);
nlohmann::json to_json(const RealtimeReport& r);
nlohmann::json to_json(const ChannelCounters& c);
/// The groups `comm` receives: [{url, recv_buf_bytes (SO_RCVBUF granted; -1 when LCM reads the
/// group, e.g. memq://), and for udpm: datagrams, not_lcm, other_channel (read and dropped
/// before any decode)}].
nlohmann::json receive_groups_json(const LcmComm& comm);

/// Sum of security alarms over every checked channel of `comm`, and "reason x N, ..." naming them.
std::uint64_t security_alarms(const LcmComm& comm, std::string* summary);

}  // namespace phaselead::tools
