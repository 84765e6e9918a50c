#include "station/station_process.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include <fmt/format.h>

#include "phaselead/rt/periodic_loop.hpp"
#include "transport/session.hpp"
#include "transport/station_log_messages.hpp"
#include "transport/time_sync.hpp"
#include "station/link_health.hpp"
#include "station/station_logs.hpp"
#include "station/station_runtime.hpp"

namespace phaselead::tools {

namespace {

constexpr int kDof = 1;  // the paper's 1-DOF reaching axis (the stations also build for 3)


}  // namespace

ValidationParams validation_for(const BilateralSimConfig& c, std::int64_t hash) {
  ValidationParams vp;
  vp.config_hash = hash;
  vp.num_dof = kDof;
  // Out-of-range limits: well beyond anything the simulated devices can produce.
  vp.max_abs_position_m = 2.0;
  vp.max_abs_velocity_mps = 20.0;
  vp.max_abs_force_n = 10.0 * std::max(c.leader.force_max, c.follower.force_max) + 1000.0;
  vp.num_weights = c.leader_station.mode == CompensatorMode::two_port
                       ? static_cast<int>(c.leader_station.compensator.rbmflc.grid.kernel_size())
                       : 0;
  return vp;
}

int run_station_process(StationRole role, const StationOptions& opt) {
  const bool leader = role == StationRole::leader;
  const char* name = leader ? "leader" : "follower";
  auto& stop = install_stop_signals();
  opt.common.apply_test_hooks();
  auto say = [&](const std::string& s) {
    if (!opt.common.quiet) fmt::print(stderr, "phaselead-{}: {}\n", name, s);
  };

  BilateralSimConfig cfg;
  toml::table raw;
  std::string scen;
  RealtimeParams rtp;
  try {
    sim::Scenario sc = load_distributed_scenario(opt.common);
    cfg = sc.bilateral;
    raw = sc.effective;
    scen = sc.name;
    rtp = opt.common.realtime();
  } catch (const std::exception& e) {
    fmt::print(stderr, "phaselead-{}: {}\n", name, e.what());
    return kExitUsage;
  }
  const std::int64_t hash = config_hash(raw, cfg.duration_s);
  const std::int64_t period_ns = std::llround(cfg.dt * 1e9);

  std::unique_ptr<LcmComm> comm;
  try {
    // The comm thread is in the data path: SCHED_FIFO just below the 1 kHz thread (best effort).
    LcmComm::Params cp{opt.common.lcm_url, opt.common.prefix};
    cp.auth = opt.common.authenticator(fmt::format("phaselead-{}", name));
    cp.rt_priority = rtp.policy == RealtimePolicy::off ? 0 : std::max(1, rtp.priority - 10);
    comm = std::make_unique<LcmComm>(cp);
  } catch (const std::exception& e) {
    fmt::print(stderr, "phaselead-{}: {}\n", name, e.what());
    return kExitUsage;
  }
  Session session(*comm, leader ? Session::Msg::ROLE_LEADER : Session::Msg::ROLE_FOLLOWER, hash, period_ns / 1000, scen);
  // The leader's clock is the session's time base; the follower maps its clock onto it.
  TimeSyncParams tsp;
  tsp.clocks_synchronised = opt.common.clocks_synchronised();
  TimeSync sync(*comm, leader, session.instance_id(), hash, tsp);
  // The leader's clock is the reference (and synchronised clocks need no map): no map, then.
  if (!leader && !tsp.clocks_synchronised) comm->set_clock(&sync.clock());
  const ValidationParams vp = validation_for(cfg, hash);

  std::unique_ptr<LeaderRuntime<kDof>> lrt;
  std::unique_ptr<FollowerRuntime<kDof>> frt;
  try {
    if (leader) {
      lrt = std::make_unique<LeaderRuntime<kDof>>(cfg, session.instance_id());
      lrt->connect(*comm, hash, vp, &session.bound_instance(Session::Msg::ROLE_FOLLOWER));
    } else {
      frt = std::make_unique<FollowerRuntime<kDof>>(cfg, session.instance_id());
      frt->connect(*comm, hash, vp, &session.bound_instance(Session::Msg::ROLE_LEADER));
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "phaselead-{}: {}\n", name, e.what());
    return kExitUsage;
  }
  std::vector<const ChannelCounters*> peer_data;
  // The peer's data: the channels the netshim releases (SESSION and TIMESYNC are counted too,
  // but they say nothing about whether the data gets through).
  for (const auto& [ch, c] : comm->channel_counters())
    if (ch.size() > 8 && ch.compare(ch.size() - 8, 8, "_DELAYED") == 0) peer_data.push_back(c);
  LinkHealthParams lhp;
  lhp.dt = cfg.dt;
  lhp.nominal_delay_s = leader ? cfg.leader_station.expected_delay_s : cfg.follower_station.expected_delay_s;
  lhp.stale_after_s = std::max(0.15, leader ? cfg.leader_station.stale_timeout_s : cfg.follower_station.stale_timeout_s);
  lhp.lost_timeout_s = opt.link_timeout_s;
  lhp.role = leader ? Session::Msg::ROLE_LEADER : Session::Msg::ROLE_FOLLOWER;
  lhp.config_hash = hash;
  lhp.instance_id = session.instance_id();
  LinkHealth health(*comm, sync, std::move(peer_data), lhp);
  // Follower: when the leader ends the session (done, interrupted or aborted), stop too rather
  // than holding position until our own duration runs out.
  std::atomic<bool> running{false}, stopped_by_leader{false}, leader_aborted{false};
  std::atomic<std::int64_t> leader_instance{0};
  if (!leader) {
    comm->add_periodic(50'000, [&] {
      if (!running.load()) return;
      const PeerInfo p = session.peer(Session::Msg::ROLE_LEADER);
      if (p.heard && p.instance_id == leader_instance.load() &&
          (p.state == Session::Msg::STATE_DONE || p.state == Session::Msg::STATE_ABORTED)) {
        stopped_by_leader = true;
        leader_aborted = p.state == Session::Msg::STATE_ABORTED;
        stop = true;
      }
    });
  }
  comm->start();
  say(fmt::format("scenario '{}' ({:.1f} s, hash {:016x}), LCM {}, waiting for the {}...", scen, cfg.duration_s, hash,
                  opt.common.lcm_url, leader ? "follower" : "leader"));
  const std::int64_t wait_start_us = now_utime();
  if (const std::string why = wait_for_clock(sync, session, opt.common.wait_timeout_s); !why.empty()) {
    fmt::print(stderr, "phaselead-{}: {}\n", name, why);
    session.set_state(Session::Msg::STATE_ABORTED);
    comm->stop();
    return kExitSession;
  }
  const double waited_s = (now_utime() - wait_start_us) * 1e-6;
  if (!leader && !sync.status().synchronised_by_config) {
    const auto st = sync.status();
    say(fmt::format("clock offset to the leader {:+.6f} s (+-{:.0f} us, round trip {:.0f} us)", st.offset_ns * 1e-9,
                    st.uncertainty_ns / 1e3, st.min_rtt_ns / 1e3));
  }
  const auto start = session.wait_for_start(std::max(0.1, opt.common.wait_timeout_s - waited_s), opt.start_delay_s);
  if (!start.ok) {
    fmt::print(stderr, "phaselead-{}: {}\n", name, start.message);
    session.set_state(Session::Msg::STATE_ABORTED);
    comm->stop();
    return kExitSession;
  }
  session.set_state(Session::Msg::STATE_RUNNING);
  leader_instance = session.peer(Session::Msg::ROLE_LEADER).instance_id;
  running = true;
  say(start.message);

  // First tick: 0 for a fresh session; a (re)joining process starts at the next tick boundary
  // that is at least 20 ms away (time to get the RT thread going).
  // Epoch and deadlines are on the session's (leader's) clock, slept on ours through the map.
  const ReferenceClock session_clock{&sync.clock()};
  const std::int64_t epoch_ns = start.epoch_utime * 1000;
  std::int64_t n0 = 0;
  const std::int64_t now_ns = session_clock.now_ns();
  if (now_ns + 20'000'000 > epoch_ns) n0 = (now_ns + 20'000'000 - epoch_ns + period_ns - 1) / period_ns;
  const std::int64_t steps = leader ? lrt->steps() : frt->steps();
  if (n0 >= steps) {
    fmt::print(stderr, "phaselead-{}: the session is already over\n", name);
    comm->stop();
    return kExitSession;
  }
  if (leader) lrt->prepare(start.epoch_utime, n0);
  else frt->prepare(start.epoch_utime, n0);
  if (n0 > 0) say(fmt::format("joining at tick {} ({:.3f} s)", n0, n0 * cfg.dt));

  // ---- the 1 kHz thread --------------------------------------------------------------------
  auto stats = std::make_unique<LoopStatistics>(period_ns);
  RealtimeReport rt_report;
  std::atomic<bool> rt_failed{false}, aborted{false};
  std::atomic<int> abort_reason{0};  // 1 non-finite, 2 stale, 3 link lost
  health.start(start.epoch_utime + n0 * (period_ns / 1000));
  std::uint64_t caught_up = 0;
  const std::int64_t abort_stale_ticks =
      opt.abort_after_stale_s > 0 ? std::llround(opt.abort_after_stale_s / cfg.dt) : 0;
  std::thread rt([&] {
    rt_report = apply_realtime_policy(rtp);
    if (!rt_report.ok) {
      rt_failed = true;
      return;
    }
    PeriodicLoopParams lp;
    lp.period_ns = period_ns;
    lp.start_ns = epoch_ns + n0 * period_ns + static_cast<std::int64_t>(opt.phase_offset_us * 1000);
    lp.max_ticks = static_cast<std::uint64_t>(steps - n0);
    PeriodicLoop loop(lp);
    std::int64_t stale_run = 0;
    loop.run(
        [&](const TickInfo& ti) noexcept {
          const std::int64_t n = n0 + static_cast<std::int64_t>(ti.index);
          // A simulated plant must not lose time: ticks skipped by an overrun are run now
          // (late, counted); a real device would skip them instead.
          for (std::int64_t k = static_cast<std::int64_t>(ti.skipped_before); k > 0; --k) {
            if (leader) lrt->tick(n - k, -1); else frt->tick(n - k, -1);
            ++caught_up;
          }
          if (n >= steps) return;
          if (leader) {
            lrt->tick(n, ti.wake_ns - ti.deadline_ns);
            health.set_delay_estimate(lrt->delay_estimate().estimate());
            stale_run = lrt->station().last().stale ? stale_run + 1 : 0;
            if (abort_stale_ticks > 0 && stale_run >= abort_stale_ticks) {
              abort_reason = 2;
              aborted = true;
              stop = true;
            }
            if (lrt->non_finite()) { abort_reason = 1; aborted = true; stop = true; }
          } else {
            frt->tick(n, ti.wake_ns - ti.deadline_ns);
            health.set_delay_estimate(frt->delay_estimate().estimate());
            if (frt->non_finite()) { abort_reason = 1; aborted = true; stop = true; }
          }
          if (health.lost() && !stopped_by_leader.load(std::memory_order_relaxed)) {
            abort_reason = 3;
            aborted = true;
            stop = true;
          }
        },
        stop, *stats, session_clock);
  });
  rt.join();
  health.finish();
  const bool interrupted = stop.load() && !aborted.load() && !stopped_by_leader.load();
  session.set_state(aborted ? Session::Msg::STATE_ABORTED : Session::Msg::STATE_DONE);
  std::this_thread::sleep_for(std::chrono::duration<double>(opt.linger_s));
  comm->stop();

  if (rt_failed) {
    fmt::print(stderr, "phaselead-{}: real-time setup failed under --rt require: {}\n", name, rt_report.summary());
    return kExitRealtime;
  }
  if (!rt_report.fully_realtime && rtp.policy != RealtimePolicy::off)
    fmt::print(stderr, "phaselead-{}: warning: running without full real-time guarantees: {}\n", name, rt_report.summary());

  // ---- logs and statistics (after the loop: I/O is fine here) -------------------------------
  nlohmann::json j;
  j["role"] = name;
  j["scenario"] = scen;
  j["config_hash"] = fmt::format("{:016x}", hash);
  j["epoch_utime"] = start.epoch_utime;
  j["first_tick"] = n0;
  j["duration_s"] = cfg.duration_s;
  j["phase_offset_us"] = opt.phase_offset_us;
  j["loop"] = to_json(stats->summary());
  j["loop"]["caught_up_ticks"] = caught_up;
  j["realtime"] = to_json(rt_report);
  j["realtime"]["comm_thread"] = comm->realtime_message();
  j["clock"] = to_json(sync.status());
  j["interrupted"] = interrupted;
  j["stopped_by_leader"] = stopped_by_leader.load();
  j["leader_aborted"] = leader_aborted.load();
  j["aborted"] = aborted.load();
  j["abort_reason"] = abort_reason == 1   ? "non-finite state"
                      : abort_reason == 2 ? "stale input beyond --abort-after-stale"
                      : abort_reason == 3 ? health.lost_reason()
                      : leader_aborted    ? "the leader aborted the session"
                                          : "";
  j["link"] = health.to_json();
  {
    // The peer's one-way delay: per-message (comm-thread receive − source time on the session
    // clock), filtered; its uncertainty = measurement spread + the clock offset's RTT/2 bound.
    const DelayEstimator& de = leader ? lrt->delay_estimate() : frt->delay_estimate();
    const double clock_unc_s = sync.status().uncertainty_ns * 1e-9;
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    j["delay_estimate"] = {{"direction", leader ? "follower_to_leader" : "leader_to_follower"},
                           {"filtered_ms", num(de.estimate() * 1e3)},
                           {"spread_ms", num(de.spread_s() * 1e3)},
                           {"uncertainty_ms", num((de.spread_s() + clock_unc_s) * 1e3)},
                           {"samples", de.samples()}};
    if (leader && lrt->station().one_port())
      j["delay_estimate"]["one_port_filtered_ms"] = num(lrt->station().one_port()->delay_estimator().estimate() * 1e3),
      j["delay_estimate"]["one_port_mode"] = cfg.leader_station.compensator.delay == DelayEstimate::kMeasured ? "measured"
                                              : cfg.leader_station.compensator.delay == DelayEstimate::kFiltered ? "filtered" : "configured";
  }
  const auto dir = std::filesystem::path(opt.common.log_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  std::string write_error;
  std::uint64_t received = 0, stale_ticks = 0;
  std::int64_t ticks = 0;
  try {
    if (leader) {
      const auto& c = lrt->station().counters();
      received = c.received;
      stale_ticks = c.stale_ticks;
      ticks = lrt->logged();
      j["ticks_logged"] = lrt->logged();
      j["station"] = {{"received", c.received}, {"rejected", c.rejected}, {"out_of_order", c.out_of_order},
                      {"stale_ticks", c.stale_ticks}, {"stale_events", c.stale_events}};
      j["stale_episodes"] = stale_episodes(lrt->log(), lrt->logged());
      j["safety"] = {{"expected_delay_s", cfg.leader_station.expected_delay_s},
                     {"stale_timeout_s", cfg.leader_station.stale_timeout_s},
                     {"ramp_s", cfg.leader_station.ramp_s},
                     {"abort_after_stale_s", opt.abort_after_stale_s}};
      j["send_overflows"] = lrt->send_overflows();
      j["device"] = {{"saturated_writes", lrt->device().counters().saturated_writes}};
      write_leader_csv((dir / "leader.csv").string(), lrt->log(), lrt->logged());
      publish_station_log(*comm, true, read_csv((dir / "leader.csv").string()), hash, session.instance_id());
    } else {
      const auto& c = frt->station().counters();
      received = c.received;
      stale_ticks = c.stale_ticks;
      ticks = frt->logged();
      j["ticks_logged"] = frt->logged();
      j["station"] = {{"received", c.received}, {"rejected", c.rejected}, {"out_of_order", c.out_of_order},
                      {"stale_ticks", c.stale_ticks}, {"stale_events", c.stale_events}};
      j["send_overflows"] = frt->send_overflows();
      j["device"] = {{"saturated_writes", frt->device().counters().saturated_writes}};
      write_follower_csv((dir / "follower.csv").string(), frt->log(), frt->logged());
      publish_station_log(*comm, false, read_csv((dir / "follower.csv").string()), hash, session.instance_id());
    }
  } catch (const std::exception& e) {
    write_error = e.what();
  }
  // The verdict (documented exit codes, config/app_common.hpp): a run without a single data
  // message, or stale for more than --max-stale-fraction of its ticks, is not a result.
  const double stale_fraction = ticks > 0 ? static_cast<double>(stale_ticks) / static_cast<double>(ticks) : 1.0;
  const bool no_data = received == 0;
  const bool too_stale = stale_fraction > opt.max_stale_fraction;
  j["verdict"] = {{"data_messages_received", received}, {"stale_fraction", stale_fraction},
                  {"max_stale_fraction", opt.max_stale_fraction}, {"no_data", no_data}, {"too_stale", too_stale},
                  {"log_write_error", write_error}};
  try {
    for (const auto& [ch, c] : comm->channel_counters()) j["channels"][ch] = to_json(*c);
    j["peers"] = {{"leader_restarts", session.peer(Session::Msg::ROLE_LEADER).restarts},
                  {"follower_restarts", session.peer(Session::Msg::ROLE_FOLLOWER).restarts}};
    std::string err;
    if (!write_json((dir / fmt::format("{}_stats.json", name)).string(), j, &err)) throw std::runtime_error(err);
  } catch (const std::exception& e) {
    write_error += (write_error.empty() ? "" : "; ") + std::string(e.what());
  }
  const auto s = stats->summary();
  say(fmt::format("{} ticks, wake-up latency min {:.1f} avg {:.1f} p99 {:.1f} p99.9 {:.1f} max {:.1f} us, "
                  "deadline misses {} (caught up {}), logs in {}",
                  s.cycles, s.latency_min_ns / 1e3, s.latency_avg_ns / 1e3, s.latency_p99_ns / 1e3,
                  s.latency_p999_ns / 1e3, s.latency_max_ns / 1e3, s.deadline_misses, caught_up, dir.string()));
  // Link supervision stopped the run: 7 when not a single data message ever arrived (the link
  // never worked, as without a netshim), 5 when it worked and then stayed silent too long.
  if (abort_reason == 3) {
    fmt::print(stderr, "phaselead-{}: STOPPED: {}\n", name, health.lost_reason());
    return no_data ? kExitNoData : kExitLinkLost;
  }
  if (leader_aborted) {
    // The leader ended the session for a reason of its own (safety, link lost): not a clean run
    // here either. Without a single message from it the link never worked (exit 7).
    // Its data silent beyond our stale limit: the link went down under both (exit 5), the
    // leader just noticed first.
    const double silent = health.silent_s();
    const bool link_down = !no_data && silent > lhp.stale_after_s;
    fmt::print(stderr, "phaselead-follower: STOPPED: the leader aborted the session{}\n",
               no_data     ? " and no data from it ever arrived (link lost)"
               : link_down ? fmt::format("; its data had stopped {:.1f} s before (link lost)", silent)
                           : std::string(" (its log says why)"));
    return no_data ? kExitNoData : link_down ? kExitLinkLost : kExitSafetyAbort;
  }
  if (aborted) {
    fmt::print(stderr, "phaselead-{}: ABORTED for safety: {}\n", name, j["abort_reason"].get<std::string>());
    return kExitSafetyAbort;
  }
  if (!write_error.empty()) {
    fmt::print(stderr, "phaselead-{}: FAILED to write the logs: {}\n", name, write_error);
    return kExitWrite;
  }
  if (std::string alarms; security_alarms(*comm, &alarms) > 0) {
    fmt::print(stderr, "phaselead-{}: SECURITY ALARM: messages that were not the session's own were received and "
                       "rejected: {}\n", name, alarms);
    return kExitSecurity;
  }
  if (no_data) {
    fmt::print(stderr, "phaselead-{}: FAILED: no data message received from the {} in {} ticks (is the netshim "
                       "running?)\n", name, leader ? "follower" : "leader", ticks);
    return kExitNoData;
  }
  if (too_stale) {
    fmt::print(stderr, "phaselead-{}: FAILED: input stale for {:.1f} % of the ticks (limit --max-stale-fraction {})\n",
               name, 100.0 * stale_fraction, opt.max_stale_fraction);
    return kExitStale;
  }
  return kExitOk;
}

}  // namespace phaselead::tools
