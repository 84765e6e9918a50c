#include "transport/time_sync.hpp"

#include <chrono>
#include <thread>

#include <fmt/format.h>

#include "phaselead/rt/periodic_loop.hpp"
#include "transport/session.hpp"
#include "phaselead_lcm/lcmt_timesync.hpp"

namespace phaselead::tools {

using Msg = phaselead_lcm::lcmt_timesync;

TimeSync::TimeSync(LcmComm& comm, bool reference, std::int64_t instance_id, std::int64_t config_hash,
                   const TimeSyncParams& params)
    : comm_(comm), reference_(reference), instance_(instance_id), hash_(config_hash), p_(params),
      filter_(params.filter) {
  if (p_.request_period_us <= 0 || p_.fast_period_us <= 0)
    throw std::invalid_argument("time sync: request periods must be > 0");
  // Tag-checked like every channel (with a session key): a forged answer could shift our clock.
  comm_.subscribe_checked(comm_.channel("TIMESYNC"), [this](const void* d, int n) { return on_message(d, n); });
  if (!reference_ && !p_.clocks_synchronised) comm_.add_periodic(p_.fast_period_us, [this] { request(); });
}

bool TimeSync::ready() const {
  if (reference_ || p_.clocks_synchronised) return true;
  return map_.valid();
}

void TimeSync::request() {
  const std::int64_t now = monotonic_ns();
  {
    std::lock_guard lk(mu_);
    const std::int64_t period_ns = (filter_.converged() ? p_.request_period_us : p_.fast_period_us) * 1000;
    if (last_request_ns_ != 0 && now - last_request_ns_ < period_ns - 1'000'000) return;
    last_request_ns_ = now;
    ++requests_;
  }
  Msg m;
  m.kind = Msg::KIND_REQUEST;
  m.seq = seq_++;
  m.config_hash = hash_;
  m.requester_instance_id = instance_;
  m.responder_instance_id = 0;
  m.t2 = m.t3 = 0;
  m.t1 = monotonic_ns();
  {
    std::lock_guard lk(mu_);
    pending_.sent(m.t1);
  }
  comm_.publish(comm_.channel("TIMESYNC"), m);
}

Reject TimeSync::on_message(const void* data, int size) {
  const std::int64_t arrival = monotonic_ns();  // t2 (reference) or t4 (requester)
  Msg m;
  if (m.decode(data, 0, size) != size) return Reject::decode_failed;
  if (m.config_hash != hash_) return Reject::wrong_hash;
  if (reference_ && m.kind == Msg::KIND_REQUEST && m.requester_instance_id != instance_) {
    {
      std::lock_guard lk(mu_);
      if (answered_requests_.check_and_record(m.requester_instance_id, m.seq) != AnsweredTimeRequests::Verdict::fresh)
        return Reject::replayed;
    }
    Msg r = m;
    r.kind = Msg::KIND_RESPONSE;
    r.responder_instance_id = instance_;
    r.seq = seq_++;
    r.t2 = arrival;
    r.t3 = monotonic_ns();
    comm_.publish(comm_.channel("TIMESYNC"), r);
    std::lock_guard lk(mu_);
    ++answered_;
    return Reject::accepted;
  }
  if (reference_ || p_.clocks_synchronised || m.kind != Msg::KIND_RESPONSE || m.requester_instance_id != instance_)
    return Reject::accepted;  // others' requests and answers: not for us
  const TimeTransferSample s{m.t1, m.t2, m.t3, arrival};
  std::lock_guard lk(mu_);
  switch (pending_.answer(m.t1)) {
    case PendingTimeRequests::Match::duplicate: return Reject::replayed;  // a second answer to one request
    case PendingTimeRequests::Match::unknown: return Reject::accepted;    // not (or no longer) ours: ignored
    case PendingTimeRequests::Match::first_answer: break;
  }
  ++responses_;
  // A t1 we cannot have sent (in the future, or older than the longest round trip accepted) is
  // not ours: the filter's ordering and RTT checks reject it.
  filter_.add(s);
  if (filter_.converged())
    map_.set({filter_.reference_client_ns(), filter_.offset_at_reference_ns(), filter_.skew()});
  return Reject::accepted;
}

TimeSyncStatus TimeSync::status() const {
  TimeSyncStatus st;
  st.reference = reference_;
  st.synchronised_by_config = p_.clocks_synchronised;
  st.ready = ready();
  const std::int64_t now = monotonic_ns();
  st.offset_ns = map_.to_reference(now) - now;
  st.test_clock_rate = clock_rate_for_testing();
  st.test_seconds_since_pivot = seconds_since_clock_rate_pivot(now);
  std::lock_guard lk(mu_);
  st.skew_ppm = filter_.skew_ppm();
  st.last_rtt_ns = filter_.last_rtt_ns();
  st.min_rtt_ns = filter_.min_rtt_ns();
  st.uncertainty_ns = (reference_ || p_.clocks_synchronised) ? 0.0 : filter_.uncertainty_ns();
  st.spread_ns = filter_.spread_ns();
  st.requests = requests_;
  st.responses = responses_;
  st.answered = answered_;
  st.filter = filter_.counters();
  return st;
}

// Follower: waits until the offset to the leader's clock is known (the leader: at once).
// Returns why not within `timeout_s` (or a configuration mismatch), empty when ready.
std::string wait_for_clock(const TimeSync& sync, const Session& session, double timeout_s) {
  const std::int64_t deadline = now_utime() + static_cast<std::int64_t>(timeout_s * 1e6);
  while (!sync.ready()) {
    if (auto mm = session.mismatch(); !mm.empty()) return mm;
    if (now_utime() >= deadline) {
      const auto st = sync.status();
      return st.responses == 0
                 ? fmt::format("no leader answered the clock transfer within {:.1f} s ({} requests sent): the leader "
                               "never joined (or runs another scenario)", timeout_s, st.requests)
                 : fmt::format("the clock offset to the leader did not converge within {:.1f} s ({} of {} responses "
                               "accepted, round trip {:.1f} ms)", timeout_s, st.filter.accepted, st.responses,
                               st.last_rtt_ns / 1e6);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return {};
}

nlohmann::json to_json(const TimeSyncStatus& s) {
  const char* source = s.reference ? "reference (leader clock)" : s.synchronised_by_config ? "synchronised by configuration" : "estimated";
  return {{"time_base", "leader clock (CLOCK_MONOTONIC of the leader)"},
          {"source", source},
          {"ready", s.ready},
          {"offset_s", s.offset_ns * 1e-9},
          {"skew_ppm", s.skew_ppm},
          {"uncertainty_us", s.uncertainty_ns / 1e3},
          {"fit_spread_us", s.spread_ns / 1e3},
          {"last_rtt_us", s.last_rtt_ns / 1e3},
          {"min_rtt_us", s.min_rtt_ns / 1e3},
          {"requests", s.requests},
          {"responses", s.responses},
          {"answered", s.answered},
          {"samples", {{"accepted", s.filter.accepted}, {"unordered", s.filter.unordered},
                       {"rtt_too_long", s.filter.rtt_too_long}, {"rtt_gated", s.filter.rtt_gated},
                       {"outliers", s.filter.outliers}, {"resets", s.filter.resets}}},
          {"test_clock", {{"rate", s.test_clock_rate}, {"seconds_since_pivot", s.test_seconds_since_pivot}}}};
}

}  // namespace phaselead::tools
