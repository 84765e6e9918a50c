#pragma once
// Clock offset and skew of a peer's clock from two-way, four-timestamp time transfer
// (NTP / PTP delay request-response / PX4's TIMESYNC):
//
//   client ──t1──▶ server      t1 client send, t2 server receive   (t1 client clock, t2 server clock)
//   client ◀──t4── server      t3 server send, t4 client receive   (t3 server clock, t4 client clock)
//
//   offset θ = ((t2 − t1) + (t3 − t4)) / 2          server clock − client clock
//   round trip δ = (t4 − t1) − (t3 − t2)            time on the wire, both ways
//
// θ is exact when both directions take equally long; whatever the asymmetry, the true offset
// lies within ±δ/2 of θ (all of δ one way or the other), so δ/2 of the best sample is a hard
// bound on the error, reported as uncertainty_ns().
//
// Filter (per accepted sample; fixed-size window, allocation-free):
//  * sanity: t4 ≥ t1, t3 ≥ t2, δ ≥ 0, and δ ≤ max_rtt_ns (a sample that spent long on the wire
//    says little about the offset);
//  * RTT gate: δ ≤ gate_factor · (smallest δ in the window) + gate_margin_ns — queueing delay
//    spikes are asymmetric (they hit one direction), so they bias θ; the gate drops them;
//  * outlier test: once converged, |θ − predicted θ| ≤ outlier_k · spread + δ/2 + outlier_floor;
//    `reset_after_outliers` rejections in a row mean the clock really jumped (peer restarted on
//    another host, clock stepped): the window restarts from the new sample (likewise
//    `reset_after_gated` RTT-gated samples in a row: the path's round trip grew for good; more
//    than outliers, as on a loaded host half the samples may be gated, and a restart forgets
//    the skew history);
//  * estimate: weighted least-squares line θ(t) = a + b (t − t_ref) (weights 1/(δ/2 + floor)²).
//    The level a comes from the window (64 samples: 3.2 s at 20 Hz). The slope b = skew comes
//    from a longer baseline: the best (smallest-δ) sample of every anchor_period_ns, up to
//    kAnchors of them (16 s at the defaults) — a slope fitted over the short window alone follows
//    the scheduling noise of a loaded host (±50 ppm seen), the anchors' span divides that noise
//    by five and more. With fewer than min_skew_span_ns of anchor history the window's own slope
//    is used, with less than that of window history the skew is 0 and a the weighted mean;
//    b is clamped to ±max_skew_ppm;
//  * converged after min_samples accepted samples.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace phaselead {

/// One request/response exchange. t1, t4 on the client's clock; t2, t3 on the server's [ns].
struct TimeTransferSample {
  std::int64_t t1{0}, t2{0}, t3{0}, t4{0};
  /// Server − client [ns] (exact when the two directions are symmetric).
  [[nodiscard]] std::int64_t offset_ns() const noexcept {
    // Halve each difference separately: no overflow for clocks hours apart.
    return ((t2 - t1) + (t3 - t4)) / 2;
  }
  [[nodiscard]] std::int64_t rtt_ns() const noexcept { return (t4 - t1) - (t3 - t2); }
  /// Client time the offset refers to: the middle of the exchange.
  [[nodiscard]] std::int64_t client_mid_ns() const noexcept { return t1 + (t4 - t1) / 2; }
  [[nodiscard]] bool ordered() const noexcept { return t4 >= t1 && t3 >= t2 && rtt_ns() >= 0; }
};

struct ClockOffsetFilterParams {
  std::int64_t max_rtt_ns{50'000'000};      ///< samples with a longer round trip are dropped
  double gate_factor{2.0};                  ///< RTT gate: δ ≤ factor · min δ + margin
  std::int64_t gate_margin_ns{100'000};     ///< (so a µs-level minimum does not gate everything)
  double outlier_k{4.0};                    ///< residual limit in robust spreads
  std::int64_t outlier_floor_ns{50'000};
  int reset_after_outliers{8};              ///< consecutive outliers → restart the window
  int reset_after_gated{40};                ///< consecutive RTT-gated samples → restart (2 s at 20 Hz)
  int min_samples{10};                      ///< accepted samples before converged()
  std::int64_t min_skew_span_ns{1'000'000'000};  ///< history needed before skew is fitted
  std::int64_t anchor_period_ns{500'000'000};    ///< one skew anchor (best sample) per period
  double max_skew_ppm{500.0};               ///< |skew| clamp (crystals: ±100 ppm)
  std::int64_t weight_floor_ns{10'000};

  void validate() const {
    if (!(max_rtt_ns > 0)) throw std::invalid_argument("clock offset filter: max_rtt_ns must be > 0");
    if (!(gate_factor >= 1.0) || !std::isfinite(gate_factor))
      throw std::invalid_argument("clock offset filter: gate_factor must be >= 1");
    if (gate_margin_ns < 0 || outlier_floor_ns < 0 || weight_floor_ns <= 0)
      throw std::invalid_argument("clock offset filter: margins must be >= 0 (weight floor > 0)");
    if (!(outlier_k > 0) || !std::isfinite(outlier_k))
      throw std::invalid_argument("clock offset filter: outlier_k must be > 0");
    if (reset_after_outliers < 1 || reset_after_gated < 1 || min_samples < 1)
      throw std::invalid_argument("clock offset filter: counts must be >= 1");
    if (!(max_skew_ppm >= 0) || !std::isfinite(max_skew_ppm) || min_skew_span_ns < 0 || anchor_period_ns <= 0)
      throw std::invalid_argument("clock offset filter: bad skew limits");
  }
};

enum class TimeSampleVerdict { accepted, unordered, rtt_too_long, rtt_gated, outlier, reset };

struct ClockOffsetCounters {
  std::uint64_t accepted{0}, unordered{0}, rtt_too_long{0}, rtt_gated{0}, outliers{0}, resets{0};
};

/// Offset estimate of one server clock as seen from the client clock. Not thread-safe (one
/// owner; publish the estimate through ClockMap for other threads).
class ClockOffsetFilter {
 public:
  static constexpr int kWindow = 64;
  static constexpr int kAnchors = 32;

  explicit ClockOffsetFilter(const ClockOffsetFilterParams& p = {}) : p_((p.validate(), p)) {}

  TimeSampleVerdict add(const TimeTransferSample& s) noexcept {
    if (!s.ordered()) { ++c_.unordered; return TimeSampleVerdict::unordered; }
    const std::int64_t rtt = s.rtt_ns();
    if (rtt > p_.max_rtt_ns) { ++c_.rtt_too_long; return TimeSampleVerdict::rtt_too_long; }
    if (n_ > 0 && static_cast<double>(rtt) > p_.gate_factor * static_cast<double>(min_rtt()) + p_.gate_margin_ns) {
      // A path whose round trip grew for good (route change) gates every sample: restart then.
      if (++gated_run_ < p_.reset_after_gated) { ++c_.rtt_gated; return TimeSampleVerdict::rtt_gated; }
      return restart(s);
    }
    gated_run_ = 0;
    if (n_ == 0) base_ = s.offset_ns(), t_ref_ = s.client_mid_ns();
    const double x = static_cast<double>(s.client_mid_ns() - t_ref_);
    const double y = static_cast<double>(s.offset_ns() - base_);
    if (converged()) {
      const double resid = y - predict_rel(x);
      const double limit = p_.outlier_k * spread_ + 0.5 * static_cast<double>(rtt) + p_.outlier_floor_ns;
      if (std::abs(resid) > limit) {
        if (++outlier_run_ < p_.reset_after_outliers) { ++c_.outliers; return TimeSampleVerdict::outlier; }
        return restart(s);
      }
    }
    outlier_run_ = 0;
    push(x, y, rtt);
    anchor(x, y, rtt);
    fit();
    ++c_.accepted;
    return TimeSampleVerdict::accepted;
  }

  [[nodiscard]] bool converged() const noexcept { return n_ >= p_.min_samples; }
  /// Server − client at client time `client_ns` [ns].
  [[nodiscard]] std::int64_t offset_at(std::int64_t client_ns) const noexcept {
    return base_ + static_cast<std::int64_t>(std::llround(predict_rel(static_cast<double>(client_ns - t_ref_))));
  }
  [[nodiscard]] double skew() const noexcept { return b_; }           ///< d(offset)/d(client time)
  [[nodiscard]] double skew_ppm() const noexcept { return b_ * 1e6; }
  /// Asymmetry bound: half the smallest round trip in the window [ns] (∞ before any sample).
  [[nodiscard]] double uncertainty_ns() const noexcept {
    return n_ ? 0.5 * static_cast<double>(min_rtt()) : std::numeric_limits<double>::infinity();
  }
  [[nodiscard]] std::int64_t min_rtt_ns() const noexcept { return n_ ? min_rtt() : 0; }
  [[nodiscard]] std::int64_t last_rtt_ns() const noexcept { return n_ ? rtt_[(head_ + kWindow - 1) % kWindow] : 0; }
  /// Weighted RMS residual of the window around the fitted line [ns].
  [[nodiscard]] double spread_ns() const noexcept { return spread_; }
  [[nodiscard]] int window_size() const noexcept { return n_; }
  [[nodiscard]] const ClockOffsetCounters& counters() const noexcept { return c_; }
  [[nodiscard]] const ClockOffsetFilterParams& params() const noexcept { return p_; }
  /// Line parameters in the client's clock: offset(t) = base + a + b (t − t_ref).
  [[nodiscard]] std::int64_t reference_client_ns() const noexcept { return t_ref_; }
  [[nodiscard]] std::int64_t offset_at_reference_ns() const noexcept { return offset_at(t_ref_); }

 private:
  TimeSampleVerdict restart(const TimeTransferSample& s) noexcept {
    ++c_.resets;
    n_ = 0;
    head_ = 0;
    outlier_run_ = 0;
    gated_run_ = 0;
    base_ = s.offset_ns();
    t_ref_ = s.client_mid_ns();
    na_ = 0;
    ahead_ = 0;
    push(0.0, 0.0, s.rtt_ns());
    anchor(0.0, 0.0, s.rtt_ns());
    fit();
    return TimeSampleVerdict::reset;
  }
  void push(double x, double y, std::int64_t rtt) noexcept {
    x_[head_] = x;
    y_[head_] = y;
    rtt_[head_] = rtt;
    head_ = (head_ + 1) % kWindow;
    n_ = std::min(n_ + 1, kWindow);
  }
  // The best sample of each anchor period (relative to t_ref: x ≥ 0 for samples after the first).
  void anchor(double x, double y, std::int64_t rtt) noexcept {
    const auto bucket = static_cast<std::int64_t>(std::floor(x / static_cast<double>(p_.anchor_period_ns)));
    if (na_ > 0) {
      const int last = (ahead_ + kAnchors - 1) % kAnchors;
      if (abucket_[last] == bucket) {
        if (rtt < artt_[last]) ax_[last] = x, ay_[last] = y, artt_[last] = rtt;
        return;
      }
    }
    ax_[ahead_] = x;
    ay_[ahead_] = y;
    artt_[ahead_] = rtt;
    abucket_[ahead_] = bucket;
    ahead_ = (ahead_ + 1) % kAnchors;
    na_ = std::min(na_ + 1, kAnchors);
  }
  double weight(std::int64_t rtt) const noexcept {
    const double h = 0.5 * static_cast<double>(rtt) + static_cast<double>(p_.weight_floor_ns);
    return 1.0 / (h * h);
  }
  // Weighted least-squares slope of (x, y) over n points, if they span at least min_skew_span_ns.
  bool slope(const double* x, const double* y, const std::int64_t* rtt, int n, double& b) const noexcept {
    if (n < 3) return false;
    double sw = 0, sx = 0, sy = 0, xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
    for (int i = 0; i < n; ++i) {
      const double w = weight(rtt[i]);
      sw += w; sx += w * x[i]; sy += w * y[i];
      xmin = std::min(xmin, x[i]); xmax = std::max(xmax, x[i]);
    }
    if (xmax - xmin < static_cast<double>(p_.min_skew_span_ns)) return false;
    const double xm = sx / sw, ym = sy / sw;
    double sxx = 0, sxy = 0;
    for (int i = 0; i < n; ++i) {
      const double w = weight(rtt[i]);
      sxx += w * (x[i] - xm) * (x[i] - xm);
      sxy += w * (x[i] - xm) * (y[i] - ym);
    }
    if (!(sxx > 0)) return false;
    b = sxy / sxx;
    return true;
  }
  std::int64_t min_rtt() const noexcept {
    std::int64_t m = std::numeric_limits<std::int64_t>::max();
    for (int i = 0; i < n_; ++i) m = std::min(m, rtt_[i]);
    return m;
  }
  double predict_rel(double x) const noexcept { return a_ + b_ * (x - xm_); }
  void fit() noexcept {
    double sw = 0, sx = 0, sy = 0;
    for (int i = 0; i < n_; ++i) {
      const double w = weight(rtt_[i]);
      sw += w; sx += w * x_[i]; sy += w * y_[i];
    }
    xm_ = sx / sw;
    a_ = sy / sw;
    double b = 0.0;
    if (!slope(ax_.data(), ay_.data(), artt_.data(), na_, b) && !slope(x_.data(), y_.data(), rtt_.data(), n_, b)) b = 0.0;
    const double lim = p_.max_skew_ppm * 1e-6;
    b_ = std::clamp(b, -lim, lim);
    double r2 = 0;
    for (int i = 0; i < n_; ++i) {
      const double r = y_[i] - predict_rel(x_[i]);
      r2 += weight(rtt_[i]) * r * r;
    }
    spread_ = std::sqrt(r2 / sw);
  }

  ClockOffsetFilterParams p_;
  std::array<double, kWindow> x_{}, y_{};
  std::array<std::int64_t, kWindow> rtt_{};
  std::array<double, kAnchors> ax_{}, ay_{};
  std::array<std::int64_t, kAnchors> artt_{}, abucket_{};
  int n_ = 0, head_ = 0, outlier_run_ = 0, gated_run_ = 0, na_ = 0, ahead_ = 0;
  std::int64_t base_ = 0, t_ref_ = 0;
  double a_ = 0, b_ = 0, xm_ = 0, spread_ = 0;
  ClockOffsetCounters c_{};
};

}  // namespace phaselead
