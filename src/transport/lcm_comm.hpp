#pragma once
// Communication thread that owns LCM and talks to the 1 kHz thread only through SPSC queues.
//
// Why: LCM decodes into std::vector, takes locks and makes system calls; none of that may run in
// the real-time thread. The comm thread blocks in poll() on the LCM socket and on an eventfd.
// The real-time thread's only interaction is SpscQueue::try_push/try_pop plus notify(), a
// non-blocking 8-byte write() to that eventfd (no allocation, never blocks; EAGAIN is ignored),
// which wakes the comm thread to publish at once instead of polling.
//
// Inbound:  LCM callback → tag check on the raw bytes (with a session key) → decode_validate
//           (rejections counted per reason) → SPSC → RT thread.
// Outbound: RT thread → SPSC → notify() → comm thread converts to the LCM type, encodes, signs
//           the last 20 bytes (key id + tag; zeros with --insecure) and publishes.
// Groups:   one LCM instance per direction (transport/channel_groups.hpp) for sending; a receive
//           socket exists only for the directions this process subscribes to. For udpm it is
//           phaselead's own (transport/udpm_receiver.hpp: batched reads, sorted by channel
//           before any copy); other providers (memq://, file://) receive through LCM.
#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "phaselead/network/clock_map.hpp"
#include "phaselead/rt/spsc_queue.hpp"
#include "transport/channel_groups.hpp"
#include "transport/message_auth.hpp"
#include "transport/message_validation.hpp"
#include "transport/udpm_receiver.hpp"

namespace phaselead::tools {

/// This host's clock in µs (CLOCK_MONOTONIC via phaselead::monotonic_ns(), so the clock-rate
/// test hook applies). The session's time base is the leader's clock: see set_clock().
std::int64_t now_utime() noexcept;

/// Default LCM URL: multicast on this host only (ttl=0).
inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

class LcmComm {
 public:
  struct Params {
    std::string url{kDefaultLcmUrl};   ///< base URL (the control group; data at port offsets)
    std::string prefix{"PHASELEAD_"};  ///< channel name prefix
    int rt_priority{0};                 ///< SCHED_FIFO priority of the comm thread (0: normal)
    /// Session key: sign everything published, reject inbound messages whose tag does not
    /// verify. Null = --insecure (messages carry key id 0 and are not checked).
    std::shared_ptr<const MessageAuthenticator> auth{};
    LcmGroups groups{LcmGroups::per_direction};  ///< udpm: one port per data direction
  };

  /// Throws std::runtime_error if LCM cannot be initialised (bad URL, no multicast route).
  explicit LcmComm(Params params);
  ~LcmComm();
  LcmComm(const LcmComm&) = delete;
  LcmComm& operator=(const LcmComm&) = delete;

  const std::string& prefix() const noexcept { return params_.prefix; }
  std::string channel(const std::string& name) const { return params_.prefix + name; }

  /// Inbound data channel: tag check, decode + validate on the comm thread, accepted messages go
  /// to `q`. With a session key, only messages of the sender instance `*bound` are accepted (the
  /// peer the session shook hands with; null = any). Returns the channel's counters (valid for
  /// the lifetime of this object).
  template <class Wire, std::size_t Cap>
  ChannelCounters& subscribe(const std::string& channel, const ValidationParams& vp,
                             SpscQueue<Wire, Cap>& q, const std::atomic<std::int64_t>* bound = nullptr) {
    auto in = std::make_unique<Inbound>();
    in->counters = std::make_unique<ChannelCounters>();
    in->seq = std::make_unique<SequenceTracker>();
    if (params_.auth) in->seq->secure(bound);
    in->validated = true;
    ChannelCounters* c = in->counters.get();
    SequenceTracker* st = in->seq.get();
    auto scratch = std::make_shared<Wire>();
    const std::string* name = &in->channel;
    in->handle = [this, vp, &q, c, st, scratch, name](const void* data, int size) {
      const std::int64_t now = session_utime();
      c->received.fetch_add(1, std::memory_order_relaxed);
      Reject r = authenticate(data, size);
      if (r == Reject::accepted) r = decode_validate(data, size, now, vp, *st, *scratch);
      if (r == Reject::accepted) {
        c->last_receive_utime.store(now, std::memory_order_relaxed);
        if (const std::uint64_t gap = st->last_gap()) c->missing.fetch_add(gap, std::memory_order_relaxed);
        if (!q.try_push(*scratch)) r = Reject::queue_full;
        else if (rx_fd_ >= 0) signal_receive();
      }
      count(*c, *name, r);
    };
    return add_inbound(channel, std::move(in));
  }

  /// Receive times (and the validation's "from the future" test) on the session's reference
  /// clock through `map` (local → reference); null = this host's clock. Call before start().
  void set_clock(const ClockMap* map) noexcept { clock_ = map; }
  /// True when session_utime() is the session's time: no map set (this host's clock is the
  /// reference, or the clocks are synchronised by configuration), or the map was estimated.
  bool clock_ready() const noexcept { return !clock_ || clock_->valid(); }
  /// Now on the session's time base [µs].
  std::int64_t session_utime() const noexcept {
    const std::int64_t local = now_utime();
    return clock_ ? clock_->to_reference(local * 1000) / 1000 : local;
  }

  /// Inbound channel with a user callback on the comm thread (session, netshim): the tag is
  /// checked first (with a session key), then `cb` decides; every outcome is counted and the
  /// channel is listed in channel_counters().
  ChannelCounters& subscribe_checked(const std::string& channel, std::function<Reject(const void*, int)> cb);

  /// Inbound channel with a user callback and no checks at all (tests that observe traffic).
  void subscribe_raw(const std::string& channel, std::function<void(const void*, int)> cb);

  /// Tag check of received bytes: accepted without a session key (--insecure).
  Reject authenticate(const void* data, int size) const noexcept {
    if (!params_.auth) return Reject::accepted;
    if (size < 0) return Reject::decode_failed;
    return params_.auth->check_encoded(data, static_cast<std::size_t>(size));
  }
  bool authenticated() const noexcept { return params_.auth != nullptr; }

  /// Outbound data channel: the RT thread pushes into `q` and calls notify().
  template <class Lcm, class Wire, std::size_t Cap>
  void add_outbound(const std::string& channel, std::int64_t config_hash, SpscQueue<Wire, Cap>& q) {
    auto scratch = std::make_shared<Wire>();
    auto msg = std::make_shared<Lcm>();
    outbound_.push_back([this, channel, config_hash, &q, scratch, msg]() {
      std::uint64_t n = 0;
      while (q.try_pop(*scratch)) {
        to_lcm(*scratch, config_hash, *msg);
        if (publish(channel, *msg) == 0) ++n; else publish_errors_.fetch_add(1);
      }
      published_.fetch_add(n, std::memory_order_relaxed);
    });
  }

  /// Calls `fn` on the comm thread every `period_us` (heartbeats, status).
  void add_periodic(std::int64_t period_us, std::function<void()> fn);

  /// Encodes, signs (key id + tag in the last 20 bytes; zeros with --insecure) and publishes an
  /// LCM message of the project's types (comm thread, or setup code before start()).
  template <class Lcm>
  int publish(const std::string& channel, const Lcm& m) {
    thread_local std::vector<unsigned char> buf;  // grows to the largest message once
    const int n = m.getEncodedSize();
    if (n < static_cast<int>(MessageAuthenticator::kTrailerBytes + 8)) return -1;
    if (buf.size() < static_cast<std::size_t>(n)) buf.resize(static_cast<std::size_t>(n));
    if (m.encode(buf.data(), 0, n) != n) return -1;
    sign(buf.data(), static_cast<std::size_t>(n));
    return publish_raw(channel, buf.data(), static_cast<unsigned>(n));
  }
  /// Publishes raw bytes (thread-safe in LCM's C core; used by the netshim's timing thread).
  int publish_raw(const std::string& channel, const void* data, unsigned size);

  /// Wakes the comm thread (RT-safe: a non-blocking eventfd write).
  void notify() noexcept;

  /// Optional, for consumers that block instead of polling once per tick (benchmarks, non-RT
  /// tools): an eventfd the comm thread signals after every accepted inbound message. The 1 kHz
  /// threads do not use it (they poll their queues once per tick). Call before start().
  int enable_receive_fd();
  /// Blocks up to timeout_ns on the receive fd (consumer side of enable_receive_fd()).
  bool wait_receive(std::int64_t timeout_ns) noexcept;

  void start();
  void stop();
  bool running() const noexcept { return running_.load(); }

  /// Feeds a buffer to a subscribed channel's handler as if it had arrived (tests).
  bool inject(const std::string& channel, const void* data, int size);

  /// Counters of every validated inbound channel (name, counters).
  std::vector<std::pair<std::string, const ChannelCounters*>> channel_counters() const;

  std::uint64_t published() const noexcept { return published_.load(); }
  /// Outcome of the comm thread's SCHED_FIFO request (empty if none was requested).
  std::string realtime_message() const;
  std::uint64_t publish_errors() const noexcept { return publish_errors_.load(); }
  /// A group this process receives: its URL, the kernel receive buffer (SO_RCVBUF as granted;
  /// -1 for a provider without a socket of ours) and what its socket read (null: LCM reads it).
  struct ReceiveGroup {
    std::string url;
    int recv_buf_bytes;
    const UdpmCounters* counters;
  };
  std::vector<ReceiveGroup> receive_groups() const;

 private:
  struct Inbound {
    std::string channel;
    bool validated{false};
    std::function<void(const void*, int)> handle;
    std::unique_ptr<ChannelCounters> counters;
    std::unique_ptr<SequenceTracker> seq;
    lcm::Subscription* sub{nullptr};
  };
  struct Periodic {
    std::int64_t period_us;
    std::int64_t next_us;
    std::function<void()> fn;
  };
  ChannelCounters& add_inbound(const std::string& channel, std::unique_ptr<Inbound> in);
  void sign(unsigned char* data, std::size_t size) const noexcept;
  /// Counts `r`; the first security alarm of each reason on a channel is also printed.
  void count(ChannelCounters& c, const std::string& channel, Reject r) const;
  void run();

  Params params_;
  const ClockMap* clock_{nullptr};
  /// The instance of `channel`'s direction (one shared instance when not split).
  lcm::LCM& lcm_of(std::string_view channel) noexcept;
  /// Index in lcms_ of `channel`'s direction.
  std::size_t group_of(std::string_view channel) const noexcept;
  /// Hands a datagram of group `g` to every handler of its channel; false: not a channel of ours.
  bool deliver(std::size_t g, std::string_view channel, const void* data, int size);
  std::vector<std::unique_ptr<lcm::LCM>> lcms_;  // [direction] or one: sending (and non-udpm receiving)
  std::vector<std::string> urls_;                // [index in lcms_]
  std::vector<bool> receiving_;                  // [index in lcms_]: has a subscription
  std::vector<std::unique_ptr<UdpmReceiver>> receivers_;  // [index in lcms_]: udpm, once subscribed
  std::vector<std::vector<Inbound*>> routes_;             // [index in lcms_]: its udpm channels
  int event_fd_{-1};
  int rx_fd_{-1};
  void signal_receive() noexcept;
  std::vector<std::unique_ptr<Inbound>> inbound_;
  std::vector<std::function<void()>> outbound_;
  std::vector<Periodic> periodic_;
  std::thread thread_;
  std::atomic<bool> running_{false}, stop_{false};
  std::atomic<std::uint64_t> published_{0}, publish_errors_{0};
  std::string rt_message_;
  mutable std::mutex rt_mu_;
};

}  // namespace phaselead::tools
