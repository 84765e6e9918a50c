#include "process/distributed_options.hpp"

#include <sstream>

#include <fmt/format.h>

#include "io/cli_checks.hpp"
#include "io/csv.hpp"
#include "transport/session_key.hpp"
#include "phaselead/rt/clock_rate_hook.hpp"
#include "transport/session.hpp"

namespace phaselead::tools {

void DistributedOptions::add_to(CLI::App& app) {
  app.add_option("scenario", scenario, "scenario TOML file (the same as phaselead-sim's)")->required();
  app.add_option("--lcm-url", lcm_url, "LCM provider URL (default: udpm, ttl=0 = this host only); with udpm and "
                                       "--lcm-groups per-direction the base: control on its port, data on port+1..+4");
  add_choice(app, "--lcm-groups", lcm_groups, kLcmGroupsNames,
             "per-direction: each data direction on its own udpm port (a process hears only what it consumes); "
             "shared: every channel on --lcm-url (one lcm-logger/lcm-spy sees everything)");
  app.add_option("--channel-prefix", prefix, "LCM channel name prefix");
  app.add_option("--duration", duration_s, "run length [s] (default: the scenario's)")->check(finite_in(1e-3, 86400));
  add_choice(app, "--rt", rt, kRealtimePolicyNames, "real-time policy: " + detail::names_list(kRealtimePolicyNames));
  app.add_option("--priority", priority, "SCHED_FIFO priority of the real-time thread")->check(CLI::Range(1, 99));
  app.add_option("--cpu", cpu, "pin the real-time thread to this CPU (-1: no pinning)")->check(finite_in(-1, 4095, true));
  app.add_option("--log-dir", log_dir, "directory for CSV logs and JSON statistics");
  app.add_option("--wait-timeout", wait_timeout_s, "seconds to wait for the peer before giving up")
      ->check(finite_in(0.1, 3600));
  app.add_option("--set", sets, "override a scenario key: section.key=value (as phaselead-sim --set)");
  app.add_option("--seed", seed, "master seed (overrides scenario.seed, as phaselead-sim --seed)")
      ->check(finite_in(0, 9007199254740992.0, true));
  app.add_flag("-q,--quiet", quiet, "less console output");
  add_choice(app, "--clocks", clocks, kClockSourceNames,
             "estimate: measure the offset to the leader's clock (time transfer on the session); "
             "synchronised: the hosts' clocks already agree (chrony/PTP), use them as they are");
  app.add_option("--test-clock-ppm", test_clock_ppm,
                 "testing: this process's clock runs this many ppm fast (negative: slow), |ppm| <= 1000")
      ->check(finite_in(-1000, 1000))
      ->group("Testing");
}

void DistributedOptions::apply_test_hooks() const {
  if (test_clock_ppm != 0.0) set_clock_rate_for_testing(1.0 + test_clock_ppm * 1e-6);
}

void DistributedOptions::add_auth_to(CLI::App& app) {
  app.add_option("--key", key_file,
                 "pre-shared session key file (phaselead-keygen FILE; mode 0600): every message is "
                 "signed and checked")
      ->envname("PHASELEAD_KEY_FILE");
  app.add_flag("--insecure", insecure, "run without a key: messages are NOT authenticated (anyone on the network "
                                       "can forge them); announced at every start");
}

std::shared_ptr<const MessageAuthenticator> DistributedOptions::authenticator(const std::string& program) const {
  if (insecure && !key_file.empty())
    throw ToolError("--insecure and a key (--key or PHASELEAD_KEY_FILE) exclude each other");
  if (insecure) {
    fmt::print(stderr, "{}: INSECURE: --insecure given, messages are neither signed nor checked; anyone on "
                       "the network can forge the force the operator feels\n", program);
    return nullptr;
  }
  if (key_file.empty())
    throw ToolError("no session key: give --key FILE (make one with phaselead-keygen FILE) or PHASELEAD_KEY_FILE, "
                    "or run unauthenticated with --insecure");
  return std::make_shared<const MessageAuthenticator>(load_key_file(key_file));
}

std::uint64_t security_alarms(const LcmComm& comm, std::string* summary) {
  std::uint64_t total = 0;
  std::string s;
  for (const auto& [ch, c] : comm.channel_counters()) {
    for (int i = 1; i < static_cast<int>(Reject::kCount); ++i) {
      const auto r = static_cast<Reject>(i);
      if (!is_security_alarm(r) || c->get(r) == 0) continue;
      total += c->get(r);
      s += fmt::format("{}{} {} x {}", s.empty() ? "" : ", ", ch, to_string(r), c->get(r));
    }
  }
  if (summary) *summary = s;
  return total;
}

std::vector<std::string> DistributedOptions::overrides() const {
  std::vector<std::string> o = sets;
  if (seed >= 0) o.push_back("seed=" + std::to_string(seed));
  if (duration_s > 0) o.push_back(fmt::format("scenario.duration_s={:.17g}", duration_s));
  return o;
}

RealtimeParams DistributedOptions::realtime() const {
  RealtimeParams p;
  p.policy = rt;
  p.priority = priority;
  p.cpu = cpu;
  return p;
}

std::int64_t config_hash(const toml::table& scenario, double duration_s) {
  toml::table t = scenario;
  t.erase("distributed");
  t.erase("output");
  std::ostringstream ss;
  ss << toml::toml_formatter{t} << "\nduration=" << duration_s;
  return fnv1a64(ss.str());
}

nlohmann::json to_json(const LoopSummary& s) {
  auto us = [](double ns) { return ns / 1000.0; };
  return {
      {"cycles", s.cycles},
      {"period_us", us(static_cast<double>(s.period_ns))},
      {"latency_us",
       {{"min", us(s.latency_min_ns)}, {"avg", us(s.latency_avg_ns)}, {"p50", us(s.latency_p50_ns)},
        {"p99", us(s.latency_p99_ns)}, {"p99_9", us(s.latency_p999_ns)}, {"max", us(s.latency_max_ns)}}},
      {"compute_us",
       {{"min", us(s.compute_min_ns)}, {"avg", us(s.compute_avg_ns)}, {"p99", us(s.compute_p99_ns)},
        {"p99_9", us(s.compute_p999_ns)}, {"max", us(s.compute_max_ns)}}},
      {"deadline_misses", s.deadline_misses},
      {"missed_periods", s.missed_periods},
      {"longest_miss_run", s.longest_miss_run},
      {"latency_histogram_overflows", s.latency_overflows},
  };
}

nlohmann::json to_json(const RealtimeReport& r) {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : r.steps) steps.push_back({{"step", s.name}, {"ok", s.ok}, {"message", s.message}});
  return {{"policy", to_string(r.policy)}, {"ok", r.ok}, {"fully_realtime", r.fully_realtime}, {"steps", steps}};
}

nlohmann::json to_json(const ChannelCounters& c) {
  nlohmann::json j;
  j["received"] = c.received.load();
  for (int i = 0; i < static_cast<int>(Reject::kCount); ++i)
    j[to_string(static_cast<Reject>(i))] = c.by_reason[i].load();
  j["rejected"] = c.rejected();
  j["missing"] = c.missing.load();
  return j;
}

nlohmann::json receive_groups_json(const LcmComm& comm) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& g : comm.receive_groups()) {
    nlohmann::json e = {{"url", g.url}, {"recv_buf_bytes", g.recv_buf_bytes}};
    if (g.counters) {  // what the socket read, and what it dropped before any decode
      e["datagrams"] = g.counters->datagrams.load();
      e["not_lcm"] = g.counters->not_lcm.load();
      e["other_channel"] = g.counters->other_channel.load();
    }
    j.push_back(std::move(e));
  }
  return j;
}

}  // namespace phaselead::tools
