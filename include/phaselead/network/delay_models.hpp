#pragma once
// One-way network delay models and an in-process delay line.
//
// A `DelayModel` answers, for each message sent at `send_time_s`, how long it travels and whether
// it is lost. One model per direction (leader->follower, follower->leader), each seeded on its
// own, so the two channels are independent and every run is reproducible.
//
//   base profile   : constant | triangular (min, max, frequency; paper Fig. 19) | trace replay
//   + jitter       : none | uniform (+-half width) | gaussian (std)   -- added to the base
//   + packet loss  : none | bernoulli | gilbert_elliott (burst loss)
//   + FIFO option  : a message never overtakes an earlier one (arrival times made monotone by
//                    raising the delay of the later message, as an in-order transport would).
//
// FIFO compatibility (i.e. already in order without forcing, so `fifo = true` changes nothing):
//   constant                    always;
//   triangular                  iff the delay slope 2 (max-min) f < 1 s/s, i.e. always for any
//                               realistic setting (paper: 2 * 0.04 s * 0.5 Hz = 0.04);
//   trace                       iff the trace's delay never falls faster than 1 s per s;
//   uniform / gaussian jitter   NOT FIFO-compatible: successive messages 1 ms apart reorder as
//                               soon as the jitter exceeds the send period. With `fifo = true`
//                               the delay distribution is skewed upward (head-of-line blocking).
// Lost messages do not affect the FIFO ordering of the ones that get through.
//
// Everything after construction is allocation-free; `decide()` is noexcept. A trace is data
// (rows t [s], delay [ms]) handed over in DelayParams::trace; the tools read it from a CSV file
// (config/delay_trace_csv.hpp), the library never opens a file.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <new>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "phaselead/detail/enum_names.hpp"

namespace phaselead {

enum class DelayProfile { constant, triangular, trace };
enum class JitterKind { none, uniform, gaussian };
enum class LossKind { none, bernoulli, gilbert_elliott };

inline constexpr detail::EnumNames<DelayProfile, 3> kDelayProfileNames{{
    {DelayProfile::constant, "constant"}, {DelayProfile::triangular, "triangular"}, {DelayProfile::trace, "trace"}}};
inline constexpr detail::EnumNames<JitterKind, 3> kJitterKindNames{{
    {JitterKind::none, "none"}, {JitterKind::uniform, "uniform"}, {JitterKind::gaussian, "gaussian"}}};
inline constexpr detail::EnumNames<LossKind, 3> kLossKindNames{{
    {LossKind::none, "none"}, {LossKind::bernoulli, "bernoulli"}, {LossKind::gilbert_elliott, "gilbert_elliott"}}};
inline const char* to_string(DelayProfile v) noexcept { return detail::name_of(kDelayProfileNames, v); }
inline const char* to_string(JitterKind v) noexcept { return detail::name_of(kJitterKindNames, v); }
inline const char* to_string(LossKind v) noexcept { return detail::name_of(kLossKindNames, v); }

struct DelayDecision {
  double delay_s = 0.0;  ///< [s] one-way delay of this message (meaningless when dropped)
  bool dropped = false;  ///< the message is lost
};

struct DelayParams {
  DelayProfile profile = DelayProfile::constant;
  double constant_ms = 60.0;   ///< [ms] constant profile (paper Fig. 16/17: 60 ms each way)
  double tri_min_ms = 60.0;    ///< [ms] triangular minimum (paper Fig. 19a)
  double tri_max_ms = 100.0;   ///< [ms] triangular maximum (paper Fig. 19a)
  double tri_freq_hz = 0.5;    ///< [Hz] triangular frequency (paper Fig. 19a)
  double tri_phase = 0.0;      ///< [cycles] phase offset; 0 starts at the minimum, rising
  std::vector<std::pair<double, double>> trace;  ///< trace profile: rows (t [s], delay [ms])
  std::string trace_path;      ///< where `trace` came from (echoed in summaries; not read here)
  bool trace_loop = true;      ///< past the end of the trace: loop (true) or hold the last value

  JitterKind jitter = JitterKind::none;
  double jitter_ms = 0.0;      ///< [ms] uniform: half width; gaussian: standard deviation

  LossKind loss = LossKind::none;
  double loss_prob = 0.0;      ///< bernoulli: probability a message is lost
  double ge_p_good_to_bad = 0.01;  ///< Gilbert-Elliott: per-message P(good -> bad)
  double ge_p_bad_to_good = 0.30;  ///< Gilbert-Elliott: per-message P(bad -> good)
  double ge_loss_good = 0.0;       ///< Gilbert-Elliott: loss probability in the good state
  double ge_loss_bad = 1.0;        ///< Gilbert-Elliott: loss probability in the bad state

  bool fifo = false;           ///< force in-order arrival (see header comment)
  double min_delay_ms = 0.0;   ///< [ms] floor after jitter (a delay is never negative)
  std::uint64_t seed = 1;      ///< RNG seed (jitter and loss)

  void validate() const {
    auto bad = [](const char* m) { throw std::invalid_argument(std::string("delay model: ") + m); };
    if (!(constant_ms >= 0.0)) bad("constant_ms must be >= 0");
    if (profile == DelayProfile::triangular) {
      if (!(tri_min_ms >= 0.0 && tri_max_ms >= tri_min_ms)) bad("need 0 <= tri_min_ms <= tri_max_ms");
      if (!(tri_freq_hz > 0.0)) bad("tri_freq_hz must be > 0");
    }
    if (profile == DelayProfile::trace && trace.empty()) bad("trace profile needs a trace");
    if (!(jitter_ms >= 0.0)) bad("jitter_ms must be >= 0");
    auto prob = [&](double p, const char* m) { if (!(p >= 0.0 && p <= 1.0)) bad(m); };
    prob(loss_prob, "loss_prob must be in [0, 1]");
    prob(ge_p_good_to_bad, "ge_p_good_to_bad must be in [0, 1]");
    prob(ge_p_bad_to_good, "ge_p_bad_to_good must be in [0, 1]");
    prob(ge_loss_good, "ge_loss_good must be in [0, 1]");
    prob(ge_loss_bad, "ge_loss_bad must be in [0, 1]");
    if (!(min_delay_ms >= 0.0)) bad("min_delay_ms must be >= 0");
  }
};

/// One direction of the network. Deterministic for a given seed and call sequence.
class DelayModel {
 public:
  explicit DelayModel(const DelayParams& p = {}) : p_(p), rng_(p.seed) {
    p_.validate();
    if (p_.profile == DelayProfile::trace) set_trace(p_.trace);
  }
  /// Trace given in memory (t [s], delay [ms]), e.g. from a test; the profile becomes `trace`.
  DelayModel(const DelayParams& p, std::vector<std::pair<double, double>> trace) : p_(p), rng_(p.seed) {
    p_.profile = DelayProfile::trace;
    p_.trace = std::move(trace);
    if (p_.trace_path.empty()) p_.trace_path = "<memory>";
    p_.validate();
    set_trace(p_.trace);
  }

  /// Delay and loss for a message sent at `send_time_s` (non-decreasing across calls for FIFO).
  DelayDecision decide(double send_time_s) noexcept {
    DelayDecision d;
    d.dropped = lose();
    double delay = base_delay_s(send_time_s);
    if (p_.jitter == JitterKind::uniform) {
      delay += 1e-3 * p_.jitter_ms * (2.0 * unit_(rng_) - 1.0);
    } else if (p_.jitter == JitterKind::gaussian) {
      delay += 1e-3 * p_.jitter_ms * normal_(rng_);
    }
    delay = std::max(delay, 1e-3 * p_.min_delay_ms);
    if (p_.fifo && !d.dropped) {
      const double arrival = std::max(send_time_s + delay, last_arrival_);
      delay = arrival - send_time_s;
      // rounding: make send + delay itself monotone, which is what receivers compute
      while (send_time_s + delay < last_arrival_)
        delay = std::nextafter(delay, std::numeric_limits<double>::infinity());
      last_arrival_ = send_time_s + delay;
    }
    d.delay_s = delay;
    if (d.dropped) ++dropped_; else ++delivered_;
    return d;
  }

  /// Delay of the base profile (no jitter, no loss, no FIFO) at time t.
  [[nodiscard]] double base_delay_s(double t) const noexcept {
    switch (p_.profile) {
      case DelayProfile::constant: return 1e-3 * p_.constant_ms;
      case DelayProfile::triangular: {
        const double u = p_.tri_freq_hz * t + p_.tri_phase;
        const double frac = u - std::floor(u);
        const double tri = 1.0 - 2.0 * std::abs(frac - 0.5);  // 0 at u=0, 1 at u=0.5
        return 1e-3 * (p_.tri_min_ms + (p_.tri_max_ms - p_.tri_min_ms) * tri);
      }
      case DelayProfile::trace: return 1e-3 * trace_ms(t);
    }
    return 0.0;
  }

  /// True when the configured profile delivers in order without forcing (see header comment).
  [[nodiscard]] bool fifo_compatible() const noexcept {
    if (p_.jitter != JitterKind::none && p_.jitter_ms > 0.0) return false;
    switch (p_.profile) {
      case DelayProfile::constant: return true;
      case DelayProfile::triangular:
        return 2.0 * 1e-3 * (p_.tri_max_ms - p_.tri_min_ms) * p_.tri_freq_hz < 1.0;
      case DelayProfile::trace: {
        for (std::size_t i = 1; i < tt_.size(); ++i) {
          const double dt = tt_[i] - tt_[i - 1];
          if (dt > 0.0 && -(td_[i] - td_[i - 1]) * 1e-3 / dt >= 1.0) return false;
        }
        return true;
      }
    }
    return false;
  }

  [[nodiscard]] const DelayParams& params() const noexcept { return p_; }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] std::uint64_t delivered() const noexcept { return delivered_; }

 private:
  void set_trace(std::vector<std::pair<double, double>> rows) {
    if (rows.size() < 1) throw std::invalid_argument("delay trace: empty");
    std::stable_sort(rows.begin(), rows.end(), [](auto& a, auto& b) { return a.first < b.first; });
    tt_.reserve(rows.size());
    td_.reserve(rows.size());
    for (auto& [t, d] : rows) {
      if (!(d >= 0.0)) throw std::invalid_argument("delay trace: negative delay");
      tt_.push_back(t);
      td_.push_back(d);
    }
    // Loop period: span plus one mean sample period, so the last and first samples don't coincide.
    const double span = tt_.back() - tt_.front();
    period_ = tt_.size() > 1 ? span + span / static_cast<double>(tt_.size() - 1) : 0.0;
  }

  double trace_ms(double t) const noexcept {
    if (tt_.size() == 1) return td_[0];
    double u = t;
    if (p_.trace_loop && period_ > 0.0) {
      u = tt_.front() + std::fmod(t - tt_.front(), period_);
      if (u < tt_.front()) u += period_;
      if (u > tt_.back()) {  // between the last sample and the wrap: interpolate to the first
        const double w = (u - tt_.back()) / (period_ - (tt_.back() - tt_.front()));
        return td_.back() + w * (td_.front() - td_.back());
      }
    }
    if (u <= tt_.front()) return td_.front();
    if (u >= tt_.back()) return td_.back();
    const auto it = std::upper_bound(tt_.begin(), tt_.end(), u);
    const std::size_t i = static_cast<std::size_t>(it - tt_.begin());
    const double w = (u - tt_[i - 1]) / (tt_[i] - tt_[i - 1]);
    return td_[i - 1] + w * (td_[i] - td_[i - 1]);
  }

  bool lose() noexcept {
    switch (p_.loss) {
      case LossKind::none: return false;
      case LossKind::bernoulli: return unit_(rng_) < p_.loss_prob;
      case LossKind::gilbert_elliott: {
        const double u = unit_(rng_);
        if (ge_bad_) { if (u < p_.ge_p_bad_to_good) ge_bad_ = false; }
        else if (u < p_.ge_p_good_to_bad) ge_bad_ = true;
        return unit_(rng_) < (ge_bad_ ? p_.ge_loss_bad : p_.ge_loss_good);
      }
    }
    return false;
  }

  DelayParams p_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::vector<double> tt_, td_;
  double period_ = 0.0;
  double last_arrival_ = -std::numeric_limits<double>::infinity();
  bool ge_bad_ = false;
  std::uint64_t dropped_ = 0, delivered_ = 0;
};

/// Fixed-capacity buffer of in-flight messages, kept sorted by arrival time (stable: equal
/// arrival times keep send order). Insertion is O(1) for in-order traffic, O(k) when a message
/// overtakes k others. Allocation-free after construction; overflow drops the new message and is
/// counted.
///
/// The storage for `capacity` slots is allocated at construction, but slots are constructed (and
/// their memory touched) only as the number in flight needs them: the ring starts with 64 slots
/// and doubles, up to `capacity`, when it fills. A 2048-slot line carrying 100 ms of 1 kHz traffic
/// so touches 128 slots instead of cycling through all 2048 (a fresh page costs a page fault).
/// A real-time user constructs them all up front instead (construct_all_slots()).
template <class Msg>
class DelayLine {
 public:
  struct Slot {
    double arrival_s = 0.0;
    Msg msg{};
  };

  explicit DelayLine(std::size_t capacity) : capacity_(capacity) {
    if (capacity == 0) throw std::invalid_argument("delay line: capacity must be > 0");
    slots_ = std::allocator<Slot>().allocate(capacity);
    grow_to(std::min<std::size_t>(capacity, kInitialSlots));
  }
  ~DelayLine() { release(); }
  DelayLine(DelayLine&& o) noexcept
      : capacity_(o.capacity_), slots_(std::exchange(o.slots_, nullptr)), ring_(std::exchange(o.ring_, 0)),
        head_(o.head_), size_(o.size_), overflows_(o.overflows_) {}
  DelayLine& operator=(DelayLine&& o) noexcept {
    if (this != &o) {
      release();
      capacity_ = o.capacity_;
      slots_ = std::exchange(o.slots_, nullptr);
      ring_ = std::exchange(o.ring_, 0);
      head_ = o.head_;
      size_ = o.size_;
      overflows_ = o.overflows_;
    }
    return *this;
  }
  DelayLine(const DelayLine&) = delete;
  DelayLine& operator=(const DelayLine&) = delete;

  /// Enqueues `msg` to arrive at `arrival_s`. Returns false (and counts) when full.
  bool push(const Msg& msg, double arrival_s) noexcept {
    if (size_ == capacity_) { ++overflows_; return false; }
    if (size_ == ring_) widen();
    std::size_t k = size_;  // logical index of the new slot; shift later arrivals back
    while (k > 0 && at(k - 1).arrival_s > arrival_s) {
      at(k) = at(k - 1);
      --k;
    }
    at(k).arrival_s = arrival_s;
    at(k).msg = msg;
    ++size_;
    return true;
  }

  /// Pops the earliest message if it has arrived by `now_s`.
  bool pop_ready(double now_s, Msg& out, double* arrival_s = nullptr) noexcept {
    if (size_ == 0 || at(0).arrival_s > now_s) return false;
    out = at(0).msg;
    if (arrival_s) *arrival_s = at(0).arrival_s;
    advance_head();
    return true;
  }

  /// Calls `f(msg, arrival_s)` for every message arrived by `now_s`, in arrival order.
  template <class F>
  std::size_t deliver(double now_s, F&& f) noexcept {
    std::size_t n = 0;
    while (size_ > 0 && at(0).arrival_s <= now_s) {
      f(static_cast<const Msg&>(at(0).msg), at(0).arrival_s);
      advance_head();
      ++n;
    }
    return n;
  }

  /// Constructs every slot now (messages in flight keep their order), so no later push touches
  /// fresh memory. For a real-time loop that must not take page faults (phaselead-netshim: at
  /// 8 KiB a slot, the doubling from 64 to 128 slots cost about 2 ms of faults in mid-run); the
  /// simulator's lines grow lazily.
  void construct_all_slots() noexcept {
    if (ring_ == capacity_) return;
    std::rotate(slots_, slots_ + head_, slots_ + ring_);
    head_ = 0;
    grow_to(capacity_);
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  /// Slots constructed so far (the ring's current length, ≤ capacity()).
  [[nodiscard]] std::size_t slots_in_use() const noexcept { return ring_; }
  [[nodiscard]] std::uint64_t overflows() const noexcept { return overflows_; }
  void clear() noexcept { size_ = 0; head_ = 0; }

 private:
  static constexpr std::size_t kInitialSlots = 64;

  // head_ < ring_ and k < ring_, so one conditional subtraction replaces the modulo.
  Slot& at(std::size_t k) noexcept {
    const std::size_t i = head_ + k;
    return slots_[i >= ring_ ? i - ring_ : i];
  }
  void advance_head() noexcept {
    head_ = (head_ + 1 == ring_) ? 0 : head_ + 1;
    --size_;
  }
  void grow_to(std::size_t n) noexcept {
    for (std::size_t i = ring_; i < n; ++i) ::new (static_cast<void*>(slots_ + i)) Slot();
    ring_ = n;
  }
  // The ring is full: rotate it so the earliest message sits in slot 0, then extend it (the
  // logical order is unchanged; no allocation, the storage exists).
  void widen() noexcept {
    std::rotate(slots_, slots_ + head_, slots_ + ring_);
    head_ = 0;
    grow_to(std::min(capacity_, 2 * ring_));
  }
  void release() noexcept {
    if (!slots_) return;
    std::destroy_n(slots_, ring_);
    std::allocator<Slot>().deallocate(slots_, capacity_);
    slots_ = nullptr;
    ring_ = 0;
  }

  std::size_t capacity_ = 0;
  Slot* slots_ = nullptr;
  std::size_t ring_ = 0, head_ = 0, size_ = 0;
  std::uint64_t overflows_ = 0;
};

/// A delay model feeding a delay line: one simulated network direction.
template <class Msg>
class SimulatedChannel {
 public:
  SimulatedChannel(const DelayParams& p, std::size_t capacity) : model_(p), line_(capacity) {}
  SimulatedChannel(DelayModel model, std::size_t capacity) : model_(std::move(model)), line_(capacity) {}

  /// Sends `msg` at `now_s`; returns the decision (dropped also when the line overflowed).
  DelayDecision send(const Msg& msg, double now_s) noexcept {
    DelayDecision d = model_.decide(now_s);
    if (!d.dropped && !line_.push(msg, now_s + d.delay_s)) d.dropped = true;
    last_ = d;
    return d;
  }
  template <class F>
  std::size_t deliver(double now_s, F&& f) noexcept { return line_.deliver(now_s, std::forward<F>(f)); }
  bool pop_ready(double now_s, Msg& out) noexcept { return line_.pop_ready(now_s, out); }

  [[nodiscard]] const DelayModel& model() const noexcept { return model_; }
  [[nodiscard]] const DelayLine<Msg>& line() const noexcept { return line_; }
  [[nodiscard]] DelayDecision last_decision() const noexcept { return last_; }

 private:
  DelayModel model_;
  DelayLine<Msg> line_;
  DelayDecision last_{};
};

}  // namespace phaselead
