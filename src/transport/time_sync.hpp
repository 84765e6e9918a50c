#pragma once
// Clock transfer between the session's processes over <prefix>TIMESYNC (lcmt_timesync.lcm).
//
// The leader owns the session and its clock is the reference: session epoch and every utime on
// the wire are on the leader's clock. The leader answers requests; the follower and the netshim
// request at 100 Hz until their offset filter (phaselead/network/clock_offset_filter.hpp) has
// converged, then at 20 Hz, and publish the estimate as this process's ClockMap (local →
// reference), which the comm thread (receive times, validation), the 1 kHz loop (deadlines on
// the reference clock) and the netshim (release times) read. With `clocks_synchronised` (clocks
// already disciplined by chrony / PTP) nothing is estimated: the map stays the identity.
// Runs on the comm thread (callbacks, periodic job); status() from any thread.
#include <cstdint>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

#include "phaselead/network/clock_map.hpp"
#include "phaselead/network/clock_offset_filter.hpp"
#include "transport/lcm_comm.hpp"
#include "transport/time_transfer_guard.hpp"

namespace phaselead::tools {

struct TimeSyncParams {
  bool clocks_synchronised{false};         ///< skip estimation: the clocks already agree
  std::int64_t request_period_us{50'000};  ///< 20 Hz once converged
  std::int64_t fast_period_us{10'000};     ///< 100 Hz until converged
  ClockOffsetFilterParams filter{};
};

struct TimeSyncStatus {
  bool reference{false};          ///< this process is the reference (leader)
  bool synchronised_by_config{false};
  bool ready{false};              ///< the map may be used (reference, config, or converged)
  std::int64_t offset_ns{0};      ///< reference − local now
  double skew_ppm{0};
  std::int64_t last_rtt_ns{0}, min_rtt_ns{0};
  double uncertainty_ns{0};       ///< RTT/2 asymmetry bound of the best sample in the window
  double spread_ns{0};            ///< residual RMS of the fit
  std::uint64_t requests{0}, responses{0}, answered{0};  ///< sent, received, answered (reference)
  ClockOffsetCounters filter{};
  double test_clock_rate{1.0};          ///< clock-rate test hook (1: off)
  double test_seconds_since_pivot{0};   ///< at the time offset_ns was taken
};

class TimeSync {
 public:
  /// `reference`: answer requests (the leader); otherwise estimate the leader's clock.
  TimeSync(LcmComm& comm, bool reference, std::int64_t instance_id, std::int64_t config_hash,
           const TimeSyncParams& params = {});

  bool ready() const;
  const ClockMap& clock() const noexcept { return map_; }
  TimeSyncStatus status() const;

 private:
  Reject on_message(const void* data, int size);
  void request();

  LcmComm& comm_;
  const bool reference_;
  const std::int64_t instance_, hash_;
  const TimeSyncParams p_;
  ClockMap map_;
  mutable std::mutex mu_;
  ClockOffsetFilter filter_;
  PendingTimeRequests pending_;     // requester: one answer per request
  AnsweredTimeRequests answered_requests_;  // reference: one answer per request seq
  std::int64_t seq_{0}, last_request_ns_{0};
  std::uint64_t requests_{0}, responses_{0}, answered_{0};
};

class Session;

/// Follower / netshim: waits until the offset to the leader's clock is known (the leader: at
/// once). Returns why not within `timeout_s` (or the session's configuration mismatch), empty
/// when ready.
std::string wait_for_clock(const TimeSync& sync, const Session& session, double timeout_s);

nlohmann::json to_json(const TimeSyncStatus& s);

}  // namespace phaselead::tools
