#pragma once
// What an imperfect clock transfer does: a process whose offset estimate is off by e runs its
// session clock e behind, so every time it stamps (and every time its decomposer uses) is e
// early, and the peer's measured delay t − t_s reads e too long. The error
// is a constant bias plus a Gauss–Markov (first-order autoregressive) part of standard deviation
// noise_std_s and correlation time correlation_s — the slowly wandering output of an offset
// filter, not independent per-message jitter (which would also reorder samples). The simulators
// apply it to the follower's clock (unilateral: the source's) to study how delay-estimate errors
// affect the one-port and two-port compensators (README: "Delay-estimate errors").
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>

namespace phaselead {

struct SourceTimeErrorParams {
  double bias_s = 0.0;           ///< [s] constant error (> 0: delays read too long)
  double noise_std_s = 0.0;      ///< [s] standard deviation of the wandering part
  double correlation_s = 0.5;    ///< [s] its correlation time
  std::uint64_t seed = 1;

  [[nodiscard]] bool active() const noexcept { return bias_s != 0.0 || noise_std_s > 0.0; }
  void validate() const {
    if (!std::isfinite(bias_s) || std::abs(bias_s) > 10.0)
      throw std::invalid_argument("source time error: |bias| must be <= 10 s");
    if (!(noise_std_s >= 0.0) || !std::isfinite(noise_std_s) || noise_std_s > 10.0)
      throw std::invalid_argument("source time error: noise std must be in [0, 10] s");
    if (!(correlation_s > 0.0) || !std::isfinite(correlation_s))
      throw std::invalid_argument("source time error: correlation time must be > 0");
  }
};

class SourceTimeError {
 public:
  explicit SourceTimeError(const SourceTimeErrorParams& p = {}) : p_((p.validate(), p)), rng_(p.seed) {}

  /// The error e [s] at source time t_s (call with non-decreasing t_s; allocation-free).
  double at(double t_s) noexcept {
    if (p_.noise_std_s > 0.0) {
      if (!started_) {
        x_ = p_.noise_std_s * gauss_(rng_);  // stationary from the start
        started_ = true;
      } else if (t_s > last_t_) {
        const double a = std::exp(-(t_s - last_t_) / p_.correlation_s);
        x_ = a * x_ + p_.noise_std_s * std::sqrt(1.0 - a * a) * gauss_(rng_);
      }
      last_t_ = std::max(last_t_, t_s);
    }
    return p_.bias_s + x_;
  }
  [[nodiscard]] const SourceTimeErrorParams& params() const noexcept { return p_; }

 private:
  SourceTimeErrorParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  double x_ = 0.0, last_t_ = 0.0;
  bool started_ = false;
};

}  // namespace phaselead
