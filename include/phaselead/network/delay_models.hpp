#pragma once
// One-way network delay models, and a simulated channel: a model feeding a delay line
// (network/delay_line.hpp).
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
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "phaselead/detail/enum_names.hpp"
#include "phaselead/network/delay_line.hpp"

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
