#pragma once
// Test hook: this process's view of CLOCK_MONOTONIC runs at `rate` (e.g. 1 + 100e-6) instead of
// 1, pivoting at the moment the rate was set — a stand-in for a second computer whose crystal
// runs fast or slow (Linux time namespaces shift a clock but cannot scale it). Every clock read
// and absolute sleep of the library goes through monotonic_ns() / sleep_until_ns()
// (periodic_loop.hpp), which apply it. Rate 1 (the default) is the raw clock, bit for bit.
// Set it once at process start, before any thread reads the clock.
#include <time.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace phaselead {

inline std::int64_t raw_monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

namespace detail {
struct ClockRateHook {
  std::atomic<bool> active{false};
  std::int64_t pivot_ns{0};
  double rate{1.0};
};
inline ClockRateHook& clock_rate_hook() noexcept {
  static ClockRateHook h;
  return h;
}
}  // namespace detail

/// Makes this process's clock run at `rate` from now on (tests only). |rate − 1| ≤ 1e-3.
inline void set_clock_rate_for_testing(double rate) {
  if (!std::isfinite(rate) || std::abs(rate - 1.0) > 1e-3)
    throw std::invalid_argument("clock rate hook: rate must be within 1 +- 1e-3");
  auto& h = detail::clock_rate_hook();
  h.pivot_ns = raw_monotonic_ns();
  h.rate = rate;
  h.active.store(rate != 1.0, std::memory_order_release);
}
inline double clock_rate_for_testing() noexcept {
  auto& h = detail::clock_rate_hook();
  return h.active.load(std::memory_order_acquire) ? h.rate : 1.0;
}

/// Seconds of this process's (scaled) clock since the rate was set; 0 without the hook. With
/// it, a peer's true offset to this clock drifts by (rate − 1) · this.
inline double seconds_since_clock_rate_pivot(std::int64_t scaled_now_ns) noexcept {
  const auto& h = detail::clock_rate_hook();
  if (!h.active.load(std::memory_order_acquire)) return 0.0;
  return static_cast<double>(scaled_now_ns - h.pivot_ns) * 1e-9;
}

/// This process's clock [ns] from a raw CLOCK_MONOTONIC reading, and back.
inline std::int64_t scaled_from_raw_ns(std::int64_t raw) noexcept {
  const auto& h = detail::clock_rate_hook();
  if (!h.active.load(std::memory_order_acquire)) return raw;
  return h.pivot_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(raw - h.pivot_ns) * h.rate));
}
inline std::int64_t raw_from_scaled_ns(std::int64_t scaled) noexcept {
  const auto& h = detail::clock_rate_hook();
  if (!h.active.load(std::memory_order_acquire)) return scaled;
  return h.pivot_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(scaled - h.pivot_ns) / h.rate));
}

}  // namespace phaselead
