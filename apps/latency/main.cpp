// phaselead-latency: measurement tool behind bench/loop_vs_cyclictest.sh and
// bench/transport_vs_raw_lcm.sh (not a test: it reports numbers, it asserts nothing).
//   phaselead-latency loop --duration 30 [--priority 80] [--cpu C] [--rt best-effort]
//       PeriodicLoop at 1 kHz (the leader/follower loop, empty body): wake-up latency in
//       cyclictest's terms, as JSON on stdout.
//   phaselead-latency pingpong --mode raw|comm [--count 5000] [--lcm-url URL]
//       round trip ping -> pong -> ping over two LCM instances (two sockets) in one process.
//       raw:  LCM handle() threads publish/echo directly (the reference).
//       comm: the phaselead path: sender thread -> SPSC -> comm thread -> LCM -> comm thread
//             (decode + validate) -> SPSC -> echo thread -> SPSC -> comm thread -> LCM -> ...
//             The SPSC consumers poll (yielding), standing in for the 1 kHz thread's read.
#include <sched.h>

#include <atomic>
#include <iostream>
#include <thread>

#include <fmt/format.h>

#include "phaselead/loop_statistics.hpp"
#include "phaselead/periodic_loop.hpp"
#include "phaselead/realtime_policy.hpp"
#include "tools/app_common.hpp"
#include "tools/lcm_comm.hpp"

using namespace phaselead;
using namespace phaselead::tools;

namespace {

nlohmann::json hist_json(const DurationHistogram<20000, 1000>& h) {
  auto us = [](double ns) { return ns / 1000.0; };
  return {{"count", h.count()},
          {"min", us(h.min_ns())},
          {"avg", us(h.mean_ns())},
          {"p50", us(h.quantile_ns(0.5))},
          {"p99", us(h.quantile_ns(0.99))},
          {"p99_9", us(h.quantile_ns(0.999))},
          {"max", us(h.max_ns())}};
}

int run_loop(double duration, const RealtimeParams& rp) {
  auto stats = std::make_unique<LoopStatistics>(1'000'000);
  RealtimeReport rep;
  std::atomic<bool> stop{false};
  std::thread t([&] {
    rep = apply_realtime_policy(rp);
    if (!rep.ok) return;
    PeriodicLoop loop({1'000'000, 0, static_cast<std::uint64_t>(duration * 1000)});
    loop.run([](const TickInfo&) noexcept {}, stop, *stats);
  });
  t.join();
  nlohmann::json j = {{"loop", to_json(stats->summary())}, {"realtime", to_json(rep)}};
  std::cout << j.dump(2) << "\n";
  return rep.ok ? 0 : kExitRealtime;
}

// ---- raw LCM ping-pong ---------------------------------------------------------------------
struct RawEcho {
  lcm::LCM* lcm;
  void on(const lcm::ReceiveBuffer* rb, const std::string&) { lcm->publish("PONG", rb->data, rb->data_size); }
};
struct RawPing {
  std::int64_t got = -1;
  void on(const lcm::ReceiveBuffer* rb, const std::string&) {
    phaselead_lcm::lcmt_leader_state m;
    if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) > 0) got = m.seq;
  }
};

phaselead_lcm::lcmt_leader_state ping_msg(std::int64_t k) {
  phaselead_lcm::lcmt_leader_state m;
  m.utime = now_utime();
  m.seq = k;
  m.config_hash = 1;
  m.tick = k;
  m.instance_id = 1;
  m.num_dof = 1;
  m.position = {0.1};
  m.velocity = {0.0};
  return m;
}

void set_fifo(int prio) {
  if (prio > 0) (void)set_fifo_priority(prio);
}

int run_pingpong(const std::string& mode, int count, const std::string& url, int prio) {
  auto rtt = std::make_unique<DurationHistogram<20000, 1000>>();
  std::uint64_t timeouts = 0;
  std::atomic<bool> stop{false};
  if (mode == "raw") {
    lcm::LCM a(url), b(url);
    if (!a.good() || !b.good()) throw std::runtime_error("LCM init failed for " + url);
    RawEcho echo{&b};
    b.subscribe("PING", &RawEcho::on, &echo);
    RawPing ping;
    a.subscribe("PONG", &RawPing::on, &ping);
    std::thread tb([&] {
      set_fifo(prio);
      while (!stop) b.handleTimeout(50);
    });
    set_fifo(prio);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::int64_t next = monotonic_ns();
    for (int k = 0; k < count; ++k) {
      next += 1'000'000;
      sleep_until_ns(next);
      const auto m = ping_msg(k);
      const std::int64_t t0 = monotonic_ns();
      a.publish("PING", &m);
      while (ping.got != k) {
        if (a.handleTimeout(20) <= 0) { ++timeouts; break; }
      }
      if (ping.got == k) rtt->record(monotonic_ns() - t0);
    }
    stop = true;
    tb.join();
  } else {
    // Two comm threads (the two processes' communication threads) and SPSC queues.
    static SpscQueue<WireLeaderState, 64> a_out, a_in, b_in, b_out;
    LcmComm ca({url, "PP_", prio}), cb({url, "PP_", prio});
    ValidationParams vp;
    vp.config_hash = 1;
    vp.num_dof = 1;
    vp.future_tolerance_us = 1'000'000;
    ca.add_outbound<phaselead_lcm::lcmt_leader_state>("PP_PING", 1, a_out);
    cb.subscribe("PP_PING", vp, b_in);
    cb.add_outbound<phaselead_lcm::lcmt_leader_state>("PP_PONG", 1, b_out);
    ca.subscribe("PP_PONG", vp, a_in);
    ca.start();
    cb.start();
    std::thread echo([&] {  // B's "1 kHz thread": pops, echoes
      WireLeaderState m;
      while (!stop.load(std::memory_order_relaxed)) {
        if (b_in.try_pop(m)) {
          b_out.try_push(m);
          cb.notify();
        } else {
          sched_yield();
        }
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::int64_t next = monotonic_ns();
    WireLeaderState m{}, r{};
    m.h.num_dof = 1;
    m.h.instance_id = 1;
    for (int k = 0; k < count; ++k) {
      next += 1'000'000;
      sleep_until_ns(next);
      m.h.seq = k;
      m.h.tick = k;
      m.h.utime = now_utime();
      const std::int64_t t0 = monotonic_ns();
      a_out.try_push(m);
      ca.notify();
      bool ok = false;
      while (monotonic_ns() - t0 < 20'000'000) {
        if (a_in.try_pop(r)) {
          if (r.h.seq == k) { ok = true; break; }
        } else {
          sched_yield();
        }
      }
      if (ok) rtt->record(monotonic_ns() - t0);
      else ++timeouts;
    }
    stop = true;
    echo.join();
    ca.stop();
    cb.stop();
  }
  nlohmann::json j = {{"mode", mode}, {"url", url}, {"round_trip_us", hist_json(*rtt)}, {"timeouts", timeouts}};
  std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"phaselead-latency: loop wake-up latency and LCM transport latency measurements"};
  app.require_subcommand(1);
  double duration = 30;
  int priority = 80, cpu = -1, count = 5000, pp_prio = 70;
  std::string rt = "best-effort", mode = "raw", url = kDefaultLcmUrl;
  auto* loop = app.add_subcommand("loop", "1 kHz PeriodicLoop wake-up latency");
  loop->add_option("--duration", duration, "seconds");
  loop->add_option("--priority", priority, "SCHED_FIFO priority");
  loop->add_option("--cpu", cpu, "pin to CPU");
  loop->add_option("--rt", rt, "require | best-effort | off");
  auto* pp = app.add_subcommand("pingpong", "LCM round trip: raw vs through the comm thread");
  pp->add_option("--mode", mode, "raw | comm")->check(CLI::IsMember({"raw", "comm"}));
  pp->add_option("--count", count, "round trips (one per ms)");
  pp->add_option("--lcm-url", url, "LCM URL");
  pp->add_option("--priority", pp_prio, "SCHED_FIFO priority of the LCM threads (0: normal)");
  CLI11_PARSE(app, argc, argv);
  try {
    if (*loop) {
      RealtimeParams rp;
      rp.policy = parse_realtime_policy(rt).value_or(RealtimePolicy::best_effort);
      rp.priority = priority;
      rp.cpu = cpu;
      return run_loop(duration, rp);
    }
    return run_pingpong(mode, count, url, pp_prio);
  } catch (const std::exception& e) {
    std::cerr << "phaselead-latency: " << e.what() << "\n";
    return 1;
  }
}
