// phaselead-netshim: the variable-delay network between phaselead-leader and phaselead-follower.
// See src/transport/netshim.hpp for the model. Usage:
//   phaselead-netshim scenarios/<name>.toml [--lcm-url URL] [--log-dir DIR] [--exit-after-leader S]
// Bridge mode (one endpoint per site, unicast UDP between them, e.g. across networks that do
// not route multicast): --site leader|follower --bridge-listen A:P --bridge-peer B:Q. Each
// endpoint forwards its site's raw data, session, time-transfer and link-status channels to the
// peer and applies the delay model to the data arriving from the peer (src/transport/udp_bridge.hpp).
#include <filesystem>
#include <iostream>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "io/cli_checks.hpp"
#include "io/json_file.hpp"
#include "io/stop_signals.hpp"
#include "process/distributed_options.hpp"
#include "process/distributed_scenario.hpp"
#include "process/station.hpp"
#include "transport/netshim.hpp"
#include "transport/udp_bridge.hpp"

using namespace phaselead;
using namespace phaselead::tools;

int main(int argc, char** argv) {
  CLI::App app{"phaselead-netshim: republishes LCM messages after the scenario's delay model"};
  DistributedOptions opt;
  opt.priority = 70;
  opt.add_to(app);
  opt.add_auth_to(app);
  double exit_after = 1.0;
  double release_grid_us = 1000;
  app.add_option("--release-grid-us", release_grid_us,
                 "release messages on this tick grid [us] (0: at the exact arrival time)")
      ->check(finite_in(0, 100000));
  app.add_option("--exit-after-leader", exit_after,
                 "exit this many seconds after the leader reports done (0: run until SIGINT/SIGTERM)")
      ->check(finite_in(0, 3600));
  std::vector<double> outage;
  app.add_option("--outage", outage,
                 "fault injection: drop every data message sent in [START_S, START_S + DURATION_S) of the session, "
                 "both directions (a network outage; counted as 'outage')")
      ->expected(2)
      ->type_name("START_S DURATION_S")
      ->check(finite_in(0, 86400));
  BridgeSite site = BridgeSite::leader;
  std::string bridge_listen, bridge_peer;
  CLI::Option* site_given =
      add_choice(app, "--site", site, kBridgeSiteNames, "bridge mode: which site this endpoint serves")->default_str("");
  app.add_option("--bridge-listen", bridge_listen, "bridge mode: local IPv4 address:port to receive on");
  app.add_option("--bridge-peer", bridge_peer, "bridge mode: the other endpoint's IPv4 address:port");
  CLI11_PARSE(app, argc, argv);
  const bool bridge = site_given->count() > 0 || !bridge_listen.empty() || !bridge_peer.empty();
  if (bridge && (site_given->count() == 0 || bridge_listen.empty() || bridge_peer.empty())) {
    std::cerr << "phaselead-netshim: bridge mode needs --site, --bridge-listen and --bridge-peer\n";
    return kExitUsage;
  }
  auto& stop = install_stop_signals();
  opt.apply_test_hooks();

  toml::table scenario;
  NetShimParams params;
  double duration = opt.duration_s;
  try {
    // The same loader as the stations: the delays and the configuration hash must agree.
    const DistributedScenario sc = load_distributed_scenario(opt);
    const BilateralSimConfig& cfg = sc.system;
    scenario = sc.file.effective;
    params.leader_to_follower = cfg.leader_to_follower;
    params.follower_to_leader = cfg.follower_to_leader;
    params.release_grid_s = release_grid_us * 1e-6;
    duration = cfg.duration_s;
    params.validation = validation_for(cfg, config_hash(scenario, duration));
  } catch (const std::exception& e) {
    std::cerr << "phaselead-netshim: " << e.what() << "\n";
    return kExitUsage;
  }
  if (!outage.empty()) {
    if (outage[1] <= 0) {
      std::cerr << "phaselead-netshim: --outage: DURATION_S must be > 0\n";
      return kExitUsage;
    }
    params.outage_start_s = outage[0];
    params.outage_s = outage[1];
  }
  params.idle_exit_s = exit_after;
  params.clocks_synchronised = opt.clocks_synchronised();
  params.remote_data = bridge;
  const std::int64_t hash = config_hash(scenario, duration);
  const std::string name = std::filesystem::path(opt.scenario).stem().string();  // information only

  try {
    LcmComm::Params cp = opt.comm_params();
    cp.auth = opt.authenticator("phaselead-netshim");
    cp.rt_priority = opt.rt == RealtimePolicy::off ? 0 : std::max(1, opt.priority - 5);
    LcmComm comm(cp);
    NetShim shim(comm, params, hash, name);
    std::unique_ptr<UdpBridge> link;
    if (bridge) {
      UdpBridgeParams bp{bridge_listen, bridge_peer, {}};
      for (const char* ch : {"SESSION", "TIMESYNC", "LINK_STATUS"}) bp.forward.push_back(comm.channel(ch));
      if (site == BridgeSite::leader) bp.forward.push_back(comm.channel("LEADER_STATE"));
      else for (const char* ch : {"FOLLOWER_FORCE", "FOLLOWER_WEIGHTS"}) bp.forward.push_back(comm.channel(ch));
      link = std::make_unique<UdpBridge>(comm, bp, [&shim, &link](const std::string& ch, const void* d, int n) {
        if (!shim.on_remote_data(ch, d, n)) link->republish(ch, d, n);
      });
    }
    comm.start();
    if (link) link->start();
    RealtimeReport rt;
    std::thread timing([&] {
      RealtimeParams rp = opt.realtime();
      rp.lock_memory = false;  // the shim's buffers are large and not touched by a control loop
      rt = apply_realtime_policy(rp);
      if (!rt.ok) {
        stop = true;
        return;
      }
      shim.run(stop);
    });
    timing.join();
    if (link) link->stop();
    comm.stop();
    if (!rt.ok) {
      std::cerr << "phaselead-netshim: " << rt.summary() << "\n";
      return kExitRealtime;
    }
    nlohmann::json j = shim.statistics();
    j["realtime"] = to_json(rt);
    j["config_hash"] = fmt::format("{:016x}", hash);
    j["scenario"] = name;
    for (const auto& [ch, c] : comm.channel_counters()) j["channels"][ch] = to_json(*c);
    j["lcm_groups"] = receive_groups_json(comm);
    std::string alarms;
    const std::uint64_t n_alarms = security_alarms(comm, &alarms);
    j["security_alarms"] = n_alarms;
    if (link) j["bridge"] = link->statistics(), j["bridge"]["site"] = detail::name_of(kBridgeSiteNames, site);
    const std::string path = (std::filesystem::path(opt.log_dir) / "netshim_stats.json").string();
    std::string err;
    if (!write_json(path, j, &err)) {
      std::cerr << "phaselead-netshim: " << err << "\n";
      return kExitWrite;
    }
    if (!opt.quiet) {
      const auto& l = j["lateness_us"];
      fmt::print("netshim: L->F forwarded {} lost {} | F->L forwarded {} lost {} | lateness p50 {:.1f} p99 {:.1f} max {:.1f} us -> {}\n",
                 j["leader_to_follower"]["forwarded"].get<std::uint64_t>(), j["leader_to_follower"]["lost_by_model"].get<std::uint64_t>(),
                 j["follower_to_leader"]["forwarded"].get<std::uint64_t>(), j["follower_to_leader"]["lost_by_model"].get<std::uint64_t>(),
                 l["p50"].get<double>(), l["p99"].get<double>(), l["max"].get<double>(), path);
      if (params.outage_s > 0)
        fmt::print("netshim: injected outage {:.3f}-{:.3f} s: dropped L->F {} F->L {}\n", params.outage_start_s,
                   params.outage_start_s + params.outage_s, j["leader_to_follower"]["outage"].get<std::uint64_t>(),
                   j["follower_to_leader"]["outage"].get<std::uint64_t>());
    }
    if (n_alarms > 0) {
      std::cerr << "phaselead-netshim: SECURITY ALARM: messages that were not the session's own were received "
                   "and dropped: " << alarms << "\n";
      return kExitSecurity;
    }
  } catch (const std::exception& e) {
    std::cerr << "phaselead-netshim: " << e.what() << "\n";
    return kExitUsage;
  }
  return kExitOk;
}
