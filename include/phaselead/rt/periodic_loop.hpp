#pragma once
// Absolute-deadline periodic loop (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)).
//
// Why: relative sleeps accumulate drift and every overrun shifts all later ticks. With absolute
// deadlines tick k is due at start + k·period. If the body overruns, the periods that already
// passed are skipped (not replayed in a burst) and counted, so the loop stays phase-locked to
// the shared time base. The body receives the tick index it is executing, including skips, so
// a simulation clock t = index·period stays aligned with wall time.
// The loop runs on MonotonicClock by default, or on any clock with now_ns() / sleep_until_ns()
// (e.g. the session's reference clock mapped from this host's clock, network/clock_map.hpp).
// monotonic_ns() / sleep_until_ns() honour the clock-rate test hook (rt/clock_rate_hook.hpp).
#include <time.h>

#include <atomic>
#include <cerrno>
#include <cstdint>

#include "phaselead/rt/clock_rate_hook.hpp"
#include "phaselead/rt/loop_statistics.hpp"

namespace phaselead {

/// This process's CLOCK_MONOTONIC [ns] (scaled only when the clock-rate test hook is set).
inline std::int64_t monotonic_ns() noexcept { return scaled_from_raw_ns(raw_monotonic_ns()); }

/// Sleeps until the absolute monotonic_ns() time `deadline_ns` (restarts on EINTR).
inline void sleep_until_ns(std::int64_t scaled_deadline_ns) noexcept {
  const std::int64_t deadline_ns = raw_from_scaled_ns(scaled_deadline_ns);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

/// What the body is told each cycle.
struct TickInfo {
  std::uint64_t index{0};         ///< tick number since start (skipped ticks advance it too)
  std::int64_t deadline_ns{0};    ///< scheduled wake time (CLOCK_MONOTONIC)
  std::int64_t wake_ns{0};        ///< actual wake time
  std::uint64_t skipped_before{0};///< periods skipped right before this tick
};

struct PeriodicLoopParams {
  std::int64_t period_ns{1'000'000};  ///< 1 kHz
  std::int64_t start_ns{0};           ///< absolute time of tick 0; 0 = now + one period
  std::uint64_t max_ticks{0};         ///< stop after this many ticks (index); 0 = until stopped
};

/// The default loop clock: this host's CLOCK_MONOTONIC.
struct MonotonicClock {
  std::int64_t now_ns() const noexcept { return monotonic_ns(); }
  void sleep_until_ns(std::int64_t t) const noexcept { phaselead::sleep_until_ns(t); }
};

/// Runs `body(const TickInfo&)` periodically until `stop` is set (or max_ticks is reached).
/// The body must be noexcept and real-time safe; the loop itself never allocates.
class PeriodicLoop {
 public:
  explicit PeriodicLoop(PeriodicLoopParams params = {}) noexcept : params_(params) {}

  template <typename Body>
  void run(Body&& body, const std::atomic<bool>& stop, LoopStatistics& stats) noexcept {
    run(static_cast<Body&&>(body), stop, stats, MonotonicClock{});
  }

  /// Same, with deadlines, wake and end times on `clock` (start_ns is on that clock too).
  template <typename Body, typename Clock>
  void run(Body&& body, const std::atomic<bool>& stop, LoopStatistics& stats, const Clock& clock) noexcept {
    static_assert(noexcept(body(TickInfo{})), "the loop body must be noexcept");
    static_assert(noexcept(clock.now_ns()) && noexcept(clock.sleep_until_ns(0)), "the loop clock must be noexcept");
    const std::int64_t period = params_.period_ns;
    std::int64_t deadline = params_.start_ns > 0 ? params_.start_ns : clock.now_ns() + period;
    TickInfo info;
    std::uint64_t skipped = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      if (params_.max_ticks != 0 && info.index >= params_.max_ticks) break;
      clock.sleep_until_ns(deadline);
      const std::int64_t wake = clock.now_ns();
      stats.record_wakeup(wake - deadline);
      info.deadline_ns = deadline;
      info.wake_ns = wake;
      info.skipped_before = skipped;
      body(static_cast<const TickInfo&>(info));
      const std::int64_t end = clock.now_ns();
      stats.record_compute(end - wake);
      // Next deadline; if we are already past it, skip whole periods (counted) instead of
      // running a burst of late ticks.
      std::int64_t next = deadline + period;
      skipped = 0;
      if (end > next) {
        skipped = static_cast<std::uint64_t>((end - next) / period) + 1;
        next += static_cast<std::int64_t>(skipped) * period;
      }
      // Periods past max_ticks were never going to run: they are not missed. The last tick
      // (index max_ticks - 1) still runs and reports the periods skipped before it, so a body
      // that replays skipped ticks sees every index below max_ticks exactly once.
      if (params_.max_ticks != 0) {
        const std::uint64_t left = params_.max_ticks > info.index + 1 ? params_.max_ticks - info.index - 1 : 0;
        if (left == 0) {
          skipped = 0;
        } else if (skipped > left - 1) {
          skipped = left - 1;  // the last tick runs late, on its own deadline
          next = deadline + static_cast<std::int64_t>(1 + skipped) * period;
        }
      }
      stats.record_deadline(end > deadline + period, skipped);
      deadline = next;
      info.index += 1 + skipped;
    }
  }

  const PeriodicLoopParams& params() const noexcept { return params_; }

 private:
  PeriodicLoopParams params_;
};

}  // namespace phaselead
