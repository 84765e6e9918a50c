#include "transport/session.hpp"

#include <chrono>
#include <random>
#include <thread>

#include <fmt/format.h>

namespace phaselead::tools {

std::int64_t fnv1a64(const std::string& s) noexcept {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return static_cast<std::int64_t>(h & 0x7fffffffffffffffull);
}

std::int64_t random_instance_id() {
  std::random_device rd;
  std::uint64_t v = (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ static_cast<std::uint64_t>(now_utime());
  v &= 0x7fffffffffffffffull;
  return v == 0 ? 1 : static_cast<std::int64_t>(v);
}

static const char* role_name(int r) {
  switch (r) {
    case Session::Msg::ROLE_LEADER: return "leader";
    case Session::Msg::ROLE_FOLLOWER: return "follower";
    case Session::Msg::ROLE_NETSHIM: return "netshim";
  }
  return "unknown";
}

Session::Session(LcmComm& comm, std::int8_t role, std::int64_t config_hash, std::int64_t period_us,
                 std::string scenario)
    : comm_(comm), role_(role), hash_(config_hash), period_us_(period_us), scenario_(std::move(scenario)),
      instance_id_(random_instance_id()) {
  counters_ = &comm_.subscribe_checked(comm_.channel("SESSION"), [this](const void* d, int n) { return on_message(d, n); });
  comm_.add_periodic(100'000, [this] { publish(); });
}

std::string Session::mismatch_text(const Msg& m) const {
  return fmt::format("{} (scenario '{}') has configuration hash {:016x}, ours is {:016x}: refusing to run together",
                     role_name(m.role), m.scenario, m.config_hash, hash_);
}

Reject Session::decode(const void* data, int size, Msg& m) noexcept {
  // The generated decoder computes `length - 1` of the scenario string unchecked (0 throws,
  // INT_MIN overflows), so the length field is checked on the raw bytes first: fingerprint and
  // seven int64 + two int8 fields (58 bytes), int32 length (with the NUL), text, key id + tag.
  constexpr int kStringAt = 58, kTrailer = 20;
  if (!data || size < kStringAt + 4 + kTrailer) return Reject::decode_failed;
  const auto* b = static_cast<const unsigned char*>(data) + kStringAt;
  const std::int64_t len = static_cast<std::int32_t>((std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) |
                                                     (std::uint32_t{b[2]} << 8) | std::uint32_t{b[3]});
  if (len < 1 || kStringAt + 4 + len + kTrailer != size) return Reject::wrong_size;
  try {
    const int used = m.decode(data, 0, size);
    if (used < 0) return Reject::decode_failed;
    return used == size ? Reject::accepted : Reject::wrong_size;
  } catch (const std::exception&) {
    return Reject::decode_failed;
  }
}

Reject Session::on_message(const void* data, int size) {
  Msg m;
  if (const Reject r = decode(data, size, m); r != Reject::accepted) return r;
  if (m.instance_id == instance_id_) return Reject::accepted;  // our own heartbeat (multicast loops back)
  if (m.role < 1 || m.role > 3) return Reject::out_of_range;
  // Times are on the session's (leader's) clock. Until both sides know it (utime 0: the sender
  // does not yet; clock_ready(): we do not) the message can only tell a configuration mismatch.
  if (m.utime == 0 || !comm_.clock_ready()) {
    std::lock_guard lk(mu_);
    if (m.config_hash != hash_ && m.role != role_) mismatch_ = mismatch_text(m);
    return Reject::before_clock_sync;
  }
  const std::int64_t now = now_utime();
  const std::int64_t now_session = comm_.session_utime();
  if (m.utime > now_session + kSessionWindowUs || m.utime < now_session - kSessionWindowUs)
    return Reject::outside_window;
  std::lock_guard lk(mu_);
  PeerInfo& p = peers_[m.role];
  ReplayWindow& w = windows_[m.role];
  const bool same = p.heard && p.instance_id == m.instance_id;
  if (comm_.authenticated() && same &&
      (m.seq < 0 || w.check(static_cast<std::uint64_t>(m.seq)) != ReplayWindow::Verdict::fresh))
    return Reject::replayed;
  // Another instance of a role we already hear must be newer (a restart), not an earlier one.
  if (p.heard && !same && m.utime <= p.last_sent_utime) return Reject::stale_instance;
  if (!same) w = ReplayWindow{};
  if (m.seq >= 0) w.update(static_cast<std::uint64_t>(m.seq));
  bound_[m.role].store(m.instance_id, std::memory_order_relaxed);
  if (p.heard && p.instance_id != m.instance_id) ++p.restarts;
  p.heard = true;
  p.instance_id = m.instance_id;
  p.config_hash = m.config_hash;
  p.epoch_utime = m.epoch_utime;
  p.state = m.state;
  p.scenario = m.scenario;
  p.last_heard_utime = now;
  p.last_sent_utime = m.utime;
  if (m.config_hash != hash_ && m.role != role_) mismatch_ = mismatch_text(m);
  return Reject::accepted;
}

void Session::publish() {
  Msg m;
  {
    std::lock_guard lk(mu_);
    m.seq = seq_++;
    m.epoch_utime = epoch_;
    m.state = state_;
  }
  m.utime = comm_.clock_ready() ? comm_.session_utime() : 0;  // 0: our clock map is not known yet
  m.config_hash = hash_;
  m.instance_id = instance_id_;
  m.period_us = period_us_;
  m.role = role_;
  m.scenario = scenario_;
  comm_.publish(comm_.channel("SESSION"), m);
}

void Session::set_state(std::int8_t s) {
  {
    std::lock_guard lk(mu_);
    state_ = s;
  }
}
void Session::set_epoch(std::int64_t e) {
  std::lock_guard lk(mu_);
  epoch_ = e;
}
std::int64_t Session::epoch_utime() const {
  std::lock_guard lk(mu_);
  return epoch_;
}
PeerInfo Session::peer(std::int8_t role) const {
  std::lock_guard lk(mu_);
  return peers_[role];
}
std::string Session::mismatch() const {
  std::lock_guard lk(mu_);
  return mismatch_;
}

Session::StartResult Session::wait_for_start(double timeout_s, double start_delay_s) {
  const std::int64_t deadline = now_utime() + static_cast<std::int64_t>(timeout_s * 1e6);
  const std::int8_t other = role_ == Msg::ROLE_LEADER ? Msg::ROLE_FOLLOWER : Msg::ROLE_LEADER;
  while (now_utime() < deadline) {
    if (auto mm = mismatch(); !mm.empty()) {
      // Keep announcing ourselves for a moment so the peer hears our hash too and refuses with
      // the same reason, instead of timing out because we left before it heard us.
      for (int k = 0; k < 10; ++k) {
        publish();
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      return {false, 0, mm};
    }
    const PeerInfo p = peer(other);
    const bool fresh = p.heard && now_utime() - p.last_heard_utime < 1'000'000;
    if (fresh && p.config_hash == hash_) {
      if (p.state == Msg::STATE_RUNNING && p.epoch_utime != 0) {
        // Join (or re-join after a restart) the running session.
        set_epoch(p.epoch_utime);
        return {true, p.epoch_utime, fmt::format("joined the running session of the {} (epoch {} us)", role_name(other), p.epoch_utime)};
      }
      if (role_ == Msg::ROLE_LEADER && p.state == Msg::STATE_WAITING) {
        // Round to a whole period so ticks are aligned to the period grid.
        std::int64_t epoch = now_utime() + static_cast<std::int64_t>(start_delay_s * 1e6);
        epoch -= epoch % period_us_;
        set_epoch(epoch);
        set_state(Msg::STATE_RUNNING);
        publish();
        return {true, epoch, fmt::format("follower found, new session epoch {} us", epoch)};
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return {false, 0, fmt::format("no {} with the same configuration heard within {:.1f} s", role_name(other), timeout_s)};
}

}  // namespace phaselead::tools
