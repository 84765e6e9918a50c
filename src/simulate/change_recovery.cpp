#include "simulate/change_recovery.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace phaselead::tools::simulate {

namespace {
double nan() { return std::numeric_limits<double>::quiet_NaN(); }
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

ChangeRecovery::ChangeRecovery(const ChangeRecoveryParams& p) : p_(p) {}

void ChangeRecovery::add(double t, double f_env, double f_predicted, bool compensator_on) {
  const double e = f_predicted - f_env;
  const double eps = 1e-9;
  if (t + eps < p_.change_at_s - p_.steady_s - p_.window_s) return;
  const auto i = static_cast<std::ptrdiff_t>(sq_.size());
  if (t + eps < p_.change_at_s) {
    if (t + eps >= p_.change_at_s - p_.steady_s) {
      if (steady_ < 0) steady_ = i;
      steady_ok_ = steady_ok_ && compensator_on;
    }
  } else {
    if (change_ < 0) change_ = i;
    if (felt_ < 0 && f_env > p_.contact_n) felt_ = i;
  }
  sq_.push_back(e * e);
}

ChangeRecoveryResult ChangeRecovery::result() const {
  ChangeRecoveryResult r;
  r.steady_n = r.steady_rms_n = r.felt_after_s = r.recovery_s = r.peak_rms_n = nan();
  if (change_ < 0) return r;  // the run ended before the change
  const auto n = static_cast<std::ptrdiff_t>(sq_.size());
  const auto w = std::max<std::ptrdiff_t>(1, std::llround(p_.window_s / p_.dt));
  const auto hold = std::max<std::ptrdiff_t>(1, std::llround(p_.hold_s / p_.dt));
  // Window RMS ending at each tick (shorter at the first ticks kept).
  std::vector<double> rms(static_cast<std::size_t>(n), 0.0);
  double sum = 0.0;
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    sum += sq_[static_cast<std::size_t>(i)];
    if (i >= w) sum -= sq_[static_cast<std::size_t>(i - w)];
    rms[static_cast<std::size_t>(i)] = std::sqrt(std::max(0.0, sum) / static_cast<double>(std::min(i + 1, w)));
  }
  r.peak_rms_n = *std::max_element(rms.begin() + change_, rms.end());
  r.felt_after_s = felt_ >= 0 ? static_cast<double>(felt_ - change_) * p_.dt : nan();
  const auto steady_ticks = steady_ >= 0 ? change_ - steady_ : 0;
  if (!steady_ok_ || static_cast<double>(steady_ticks) * p_.dt < 0.5 * p_.steady_s) return r;
  double sq = 0.0;
  for (std::ptrdiff_t i = steady_; i < change_; ++i) sq += sq_[static_cast<std::size_t>(i)];
  r.steady_rms_n = std::sqrt(sq / static_cast<double>(steady_ticks));
  std::vector<double> level(rms.begin() + steady_, rms.begin() + change_);
  const auto q = static_cast<std::ptrdiff_t>(std::floor(p_.quantile * static_cast<double>(level.size() - 1)));
  std::nth_element(level.begin(), level.begin() + q, level.end());
  r.steady_n = level[static_cast<std::size_t>(q)];
  if (felt_ < 0) return r;
  const double limit = p_.factor * r.steady_n;
  // The earliest tick from `felt` on after which no window exceeds the limit for hold_s.
  std::ptrdiff_t last_over = felt_ - 1;  // newest tick over the limit seen so far
  for (std::ptrdiff_t i = felt_; i < n; ++i) {
    if (rms[static_cast<std::size_t>(i)] > limit) last_over = i;
    else if (i - last_over >= hold) {
      r.recovery_s = static_cast<double>(last_over + 1 - felt_) * p_.dt;
      return r;
    }
  }
  return r;
}

nlohmann::json ChangeRecovery::to_json() const {
  const ChangeRecoveryResult r = result();
  return {{"change_at_s", p_.change_at_s},
          {"steady_level_N", num(r.steady_n)},
          {"steady_error_rms_N", num(r.steady_rms_n)},
          {"felt_after_s", num(r.felt_after_s)},
          {"recovery_s", num(r.recovery_s)},
          {"recovered", std::isfinite(r.recovery_s)},
          {"peak_window_rms_N", num(r.peak_rms_n)},
          {"criterion", "from the first contact after the change until the RMS of f_compensated - f_env over "
                        "window_s is within factor x its steady level (the quantile of that RMS over the steady_s "
                        "before the change), for hold_s"},
          {"window_s", p_.window_s}, {"steady_s", p_.steady_s}, {"hold_s", p_.hold_s}, {"quantile", p_.quantile},
          {"factor", p_.factor}};
}

}  // namespace phaselead::tools::simulate
