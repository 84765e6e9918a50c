#pragma once
// Filtered one-way delay from per-message measurements d = arrival − source time (both on the
// session clock, see clock_map.hpp): the median of the last `window` measurements, and as its
// spread 1.4826 × their median absolute deviation (≈ σ for Gaussian noise). Late arrivals are
// one-sided outliers (a message can be held up, never sped up), and they come in bursts when a
// host is loaded: the median ignores up to half a window of them, where a mean would follow.
// The cost is a lag of half a window on a changing delay. Fixed-size storage: allocation-free.
// The one-port compensator uses estimate() as D̂ in DelayEstimate::kFiltered mode.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace phaselead {

inline constexpr int kDelayEstimatorMaxWindow = 256;  ///< largest DelayEstimatorParams::window

struct DelayEstimatorParams {
  int window = 64;             ///< measurements in the median (1 kHz: 64 ms)
  double min_spread_s = 2e-4;  ///< [s] spread floor (the 1 ms tick quantises arrivals)

  void validate() const {
    if (window < 1 || window > kDelayEstimatorMaxWindow) throw std::invalid_argument("delay estimator: window must be in [1, 256]");
    if (!(min_spread_s >= 0) || !std::isfinite(min_spread_s))
      throw std::invalid_argument("delay estimator: min_spread_s must be >= 0");
  }
};

class DelayEstimator {
 public:
  static constexpr int kMaxWindow = kDelayEstimatorMaxWindow;

  explicit DelayEstimator(const DelayEstimatorParams& p = {}) : p_((p.validate(), p)) {}

  void reset() noexcept { n_ = 0; head_ = 0; est_ = 0; mad_ = 0; total_ = 0; }

  /// One measurement `delay_s` of a sample taken at source time `t_source` [s]. Non-finite or
  /// negative measurements are ignored (counted).
  void add(double delay_s, double t_source) noexcept {
    if (!std::isfinite(delay_s) || delay_s < 0 || !std::isfinite(t_source)) { ++ignored_; return; }
    ring_[static_cast<std::size_t>(head_)] = delay_s;
    head_ = (head_ + 1) % p_.window;
    n_ = std::min(n_ + 1, p_.window);
    ++total_;
    std::copy_n(ring_.begin(), n_, scratch_.begin());
    est_ = median(n_);
    for (int i = 0; i < n_; ++i) scratch_[static_cast<std::size_t>(i)] = std::abs(ring_[static_cast<std::size_t>(i)] - est_);
    mad_ = median(n_);
  }

  [[nodiscard]] bool has_estimate() const noexcept { return n_ > 0; }
  /// [s] filtered delay (NaN before the first measurement).
  [[nodiscard]] double estimate() const noexcept { return n_ ? est_ : std::numeric_limits<double>::quiet_NaN(); }
  /// [s] spread of the measurements around the estimate (≈ σ), at least min_spread_s.
  [[nodiscard]] double spread_s() const noexcept { return std::max(p_.min_spread_s, 1.4826 * mad_); }
  [[nodiscard]] std::int64_t samples() const noexcept { return total_; }
  [[nodiscard]] std::uint64_t ignored() const noexcept { return ignored_; }
  [[nodiscard]] const DelayEstimatorParams& params() const noexcept { return p_; }

 private:
  double median(int n) noexcept {
    auto* b = scratch_.data();
    std::nth_element(b, b + n / 2, b + n);
    const double hi = b[n / 2];
    if (n % 2) return hi;
    return 0.5 * (hi + *std::max_element(b, b + n / 2));
  }

  DelayEstimatorParams p_;
  std::array<double, kMaxWindow> ring_{}, scratch_{};
  int n_ = 0, head_ = 0;
  double est_ = 0, mad_ = 0;
  std::int64_t total_ = 0;
  std::uint64_t ignored_ = 0;
};

}  // namespace phaselead
