#pragma once
// Session handshake and heartbeat over the <prefix>SESSION channel (never delayed).
//
// Protocol (all processes publish lcmt_session at 10 Hz):
//  * every process refuses to run with a peer whose config_hash differs (mismatch → error);
//  * if a peer is already RUNNING with an epoch, a (re)starting process adopts that epoch and
//    joins at the current tick — this is how a restarted peer is resynchronised;
//  * otherwise the leader waits for the follower to be WAITING, then chooses
//    epoch = now + start_delay (tick 0), publishes it, and both start their loops at the epoch;
//  * the follower waits for the leader's epoch.
// Every SESSION message is checked before it counts (the channel's counters name the reason):
// with a session key its tag (LcmComm), then its time must be within session_window_us of now
// (an old capture is outside_window) and its (instance, seq) fresh in that role's replay window
// (replayed). The instance of each peer role heard in accepted messages is what the stations'
// data channels are bound to (bound_instance()); a restarted peer, announced by an authentic
// SESSION message with a new instance, re-binds them (counted in restarts).
// Runs on the comm thread and the main thread (mutex-protected): never touched by the 1 kHz loop.
#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "phaselead_lcm/lcmt_session.hpp"
#include "transport/lcm_comm.hpp"
#include "transport/replay_window.hpp"

namespace phaselead::tools {

/// FNV-1a 64-bit (stable across builds and hosts: it is compared between processes).
std::int64_t fnv1a64(const std::string& s) noexcept;

/// Random id for this process instance (never 0).
std::int64_t random_instance_id();

struct PeerInfo {
  bool heard{false};
  std::int64_t instance_id{0};
  std::int64_t config_hash{0};
  std::int64_t epoch_utime{0};
  std::int64_t last_heard_utime{0};
  std::int64_t last_sent_utime{0};  ///< the peer's own time stamp of its last accepted message
  std::int8_t state{0};
  std::string scenario;
  std::uint64_t restarts{0};  ///< instance changes seen after the first
};

/// How far a SESSION message's time may be from the receiver's clock [us] (both directions).
inline constexpr std::int64_t kSessionWindowUs = 2'000'000;

class Session {
 public:
  using Msg = phaselead_lcm::lcmt_session;
  Session(LcmComm& comm, std::int8_t role, std::int64_t config_hash, std::int64_t period_us,
          std::string scenario);

  struct StartResult {
    bool ok{false};
    std::int64_t epoch_utime{0};
    std::string message;
  };
  /// Blocks (main thread) until the run can start; see the protocol above.
  StartResult wait_for_start(double timeout_s, double start_delay_s = 0.5);

  void set_state(std::int8_t s);
  void set_epoch(std::int64_t epoch_utime);
  std::int64_t epoch_utime() const;
  std::int64_t instance_id() const noexcept { return instance_id_; }
  PeerInfo peer(std::int8_t role) const;
  /// Non-empty when a peer with another configuration hash was heard.
  std::string mismatch() const;
  /// Instance id of the peer of `role` from accepted SESSION messages (0: none heard yet).
  const std::atomic<std::int64_t>& bound_instance(std::int8_t role) const { return bound_[role]; }
  const ChannelCounters& counters() const noexcept { return *counters_; }
  /// Decodes a SESSION message exactly (accepted, decode_failed, wrong_size), never throwing:
  /// the generated decoder throws std::length_error for a string length field of 0 (found by
  /// fuzz/fuzz_message_decode), which on the comm thread would end the process.
  static Reject decode(const void* data, int size, Msg& m) noexcept;

 private:
  Reject on_message(const void* data, int size);
  std::string mismatch_text(const Msg& m) const;
  void publish();

  LcmComm& comm_;
  const std::int8_t role_;
  const std::int64_t hash_;
  const std::int64_t period_us_;
  const std::string scenario_;
  const std::int64_t instance_id_;
  mutable std::mutex mu_;
  std::int64_t epoch_{0};
  std::int8_t state_{Msg::STATE_WAITING};
  std::int64_t seq_{0};
  PeerInfo peers_[4];
  ReplayWindow windows_[4];
  std::atomic<std::int64_t> bound_[4]{};
  ChannelCounters* counters_{nullptr};
  std::string mismatch_;
};

}  // namespace phaselead::tools
