#pragma once
// The injected variable-delay network (phaselead-netshim).
//
// Subscribes to the raw data channels, and republishes every message on "<channel>_DELAYED" at
//   arrival = epoch + t_s + delay,   t_s = (utime − epoch) · 1e-6,
// where `delay` (and whether the message is lost) comes from phaselead::DelayModel — one model
// per direction, seeded, fed the same sequence of source times as phaselead-sim's in-process
// channel, so the shim reproduces the simulator's delays message for message. The delay is
// measured from the message's source time, so the transport latency up to the shim is absorbed.
// Messages are held in phaselead::DelayLine (ordered by arrival), one per direction with its own
// capacity, so a flood one way cannot overflow the other; FIFO where the profile allows it is the
// model's business. Drops (model loss, overflow, rejected, no session yet) are counted.
//
// Validation before scheduling (a message reaches the delay model only if it passed): its tag
// (LcmComm, with a session key), then decode + the stations' checks (size, configuration hash,
// finite and in-range values, sequence per sender instance and, with a key, the session's bound
// instance), and a time window around now: at most validation.future_tolerance_us ahead and
// past_window_s behind. The payload's time is trusted for nothing outside that window, so one
// packet can neither block a FIFO direction nor re-time the shim. Rejected messages are counted
// by reason (channel counters) and never forwarded. The timing thread never sleeps more than
// 20 ms, so SIGINT/SIGTERM are always honoured promptly.
// Times: utime and the epoch are on the leader's clock (the session's time base); the shim
// validates and releases on that clock too, mapped onto its own (transport/time_sync.hpp), so it
// may run on a third host with a third clock; data heard before that mapping exists is counted
// (before_clock_sync) and dropped.
//
// Release grid: the receivers read their queues once per 1 kHz tick, so releasing a message at
// its exact arrival or at the next tick boundary is indistinguishable to them — except that the
// boundary makes the tick at which it is used deterministic (release_grid_s, default 1 ms).
//
// Threads: the LCM comm thread decides each message's fate on arrival and hands it over through
// an SPSC queue; the timing thread sleeps (ppoll, ns resolution, timer slack 1 ns) until the
// earliest due message, or until new input, and publishes it itself — one hop, so lateness is a
// few µs, well under the 1 ms tick (measured and reported as "lateness").
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "phaselead/network/delay_line.hpp"
#include "phaselead/network/delay_models.hpp"
#include "phaselead/rt/loop_statistics.hpp"
#include "phaselead/rt/spsc_queue.hpp"
#include "transport/lcm_comm.hpp"
#include "transport/session.hpp"
#include "transport/time_sync.hpp"

namespace phaselead::tools {

struct NetShimParams {
  DelayParams leader_to_follower{};
  DelayParams follower_to_leader{};
  std::size_t capacity{2048};  ///< in-flight messages per direction: 2 s of 1 kHz traffic
  /// What a message must satisfy to be scheduled (the stations' own checks; config_hash is set
  /// from the constructor's). num_weights: two-port weights per DOF (0: none expected).
  ValidationParams validation{};
  double past_window_s{1.0};   ///< oldest source time accepted, behind now [s]
  double idle_exit_s{0};       ///< exit after the leader reports DONE plus this grace [s]; 0 = only on signal
  /// Release each message at the first multiple of this period at or after its arrival time
  /// (the receivers' tick grid; they tick a phase offset after each boundary), which is exactly
  /// the simulator's "used at the first tick >= t_s + delay". 0 = release at the exact arrival.
  double release_grid_s{1e-3};
  /// The hosts' clocks already agree (--clocks synchronised): no offset estimation. Otherwise
  /// the shim maps its clock onto the leader's (the session's time base) before it times a
  /// release, and drops (counts) data that arrives before that mapping exists.
  bool clocks_synchronised{false};
  /// Bridge mode (transport/udp_bridge.hpp): data arrives from the peer site through
  /// on_remote_data() instead of the local LCM; the delay model applies to it all the same.
  bool remote_data{false};
  /// A network outage (fault injection, --outage START_S DURATION_S): every data message whose
  /// source time lies in [outage_start_s, outage_start_s + outage_s) is dropped in both
  /// directions and counted as `outage`, after the delay model has decided on it, so the
  /// delays after the outage are the ones a run without it has. outage_s = 0: none.
  double outage_start_s{0};
  double outage_s{0};
};

class NetShim {
 public:
  static constexpr int kMaxBytes = 8192;
  struct Raw {
    std::int32_t channel{0};
    std::int32_t size{0};
    std::int64_t utime{0};
    std::uint8_t data[kMaxBytes];
  };
  struct Pending {
    double arrival_s{0};
    Raw msg;
  };
  struct Direction {
    std::atomic<std::uint64_t> received{0}, rejected{0}, before_session{0}, lost{0}, overflow{0},
        forwarded{0}, before_clock_sync{0}, missing{0},  // missing: sequence gaps of accepted messages
        outage{0};                                       // dropped by the injected outage
  };
  static constexpr std::int64_t kMaxSleepNs = 20'000'000;  ///< bounded sleeps: signals honoured

  NetShim(LcmComm& comm, NetShimParams params, std::int64_t config_hash, std::string scenario);
  ~NetShim();

  /// Runs the timing loop on the calling thread until `stop` (after comm.start()).
  void run(const std::atomic<bool>& stop);
  nlohmann::json statistics() const;
  /// Bridge mode: a raw data message from the peer site (one thread only: the bridge's receiver).
  /// Returns false if `channel` is not a data channel of this session.
  bool on_remote_data(const std::string& channel, const void* data, int size);
  Session& session() { return *session_; }
  const TimeSync& time_sync() const { return *sync_; }
  std::int64_t epoch_utime() const noexcept { return epoch_.load(); }

 private:
  Reject on_data(int channel, const void* data, int size);
  Reject validate(int channel, const void* data, int size, std::int64_t now_us, std::int64_t& utime);
  void reset_models(std::int64_t epoch);

  LcmComm& comm_;
  NetShimParams params_;
  std::unique_ptr<Session> session_;
  std::unique_ptr<TimeSync> sync_;
  std::string channels_in_[3], channels_out_[3];
  int direction_of_[3]{0, 1, 1};  // 0: leader→follower, 1: follower→leader
  std::unique_ptr<DelayModel> models_[2];
  Direction dirs_[2];
  std::atomic<std::int64_t> epoch_{0};
  std::unique_ptr<SpscQueue<Pending, 512>> inbox_[2];
  std::unique_ptr<DelayLine<Raw>> line_[2];
  SequenceTracker seq_[3];
  ValidationParams vp_[3];
  WireLeaderState scratch_state_{};
  WireFollowerForce scratch_force_{};
  std::unique_ptr<WireFollowerWeights> scratch_weights_;
  int event_fd_{-1};
  DurationHistogram<20000, 1000> lateness_{};  // publish time − scheduled arrival
  std::uint64_t reorders_{0};
};

}  // namespace phaselead::tools
