// LoopStatistics, realtime policy, PeriodicLoop: semantics and allocation-freedom (no timing
// assertions: timing is measured by the benchmarks).
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "phaselead/rt/loop_statistics.hpp"
#include "phaselead/rt/periodic_loop.hpp"
#include "phaselead/rt/realtime_policy.hpp"

using namespace phaselead;

TEST(DurationHistogram, QuantilesMinMaxMean) {
  DurationHistogram<100, 1000> h;
  for (int i = 0; i < 1000; ++i) h.record(i < 990 ? 5'500 : 50'500);  // 99 % at 5.5 µs
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_EQ(h.min_ns(), 5'500);
  EXPECT_EQ(h.max_ns(), 50'500);
  EXPECT_EQ(h.quantile_ns(0.5), 6'000);   // upper edge of the 5 µs bin
  EXPECT_EQ(h.quantile_ns(0.99), 6'000);
  EXPECT_EQ(h.quantile_ns(0.999), 50'500);  // capped at the exact max
  EXPECT_NEAR(h.mean_ns(), 0.99 * 5'500 + 0.01 * 50'500, 1e-9);
  h.record(10'000'000);  // beyond range: overflow, max exact
  EXPECT_EQ(h.overflow_count(), 1u);
  EXPECT_EQ(h.max_ns(), 10'000'000);
  EXPECT_EQ(h.quantile_ns(1.0), 10'000'000);
  h.record(-3);  // clamped
  EXPECT_EQ(h.min_ns(), 0);
}

TEST(LoopStatistics, MissRuns) {
  auto s = std::make_unique<LoopStatistics>(1'000'000);
  const bool pattern[] = {false, true, true, false, true, true, true, false};
  for (bool m : pattern) s->record_deadline(m, m ? 1 : 0);
  EXPECT_EQ(s->cycles(), 8u);
  EXPECT_EQ(s->deadline_misses(), 5u);
  EXPECT_EQ(s->missed_periods(), 5u);
  EXPECT_EQ(s->longest_miss_run(), 3u);
  PHASELEAD_EXPECT_NO_ALLOC({
    s->record_wakeup(1234);
    s->record_compute(99);
    s->record_deadline(false, 0);
    (void)s->summary();
  });
}

TEST(RealtimePolicy, Parse) {
  EXPECT_EQ(parse_realtime_policy("require"), RealtimePolicy::require);
  EXPECT_EQ(parse_realtime_policy("best-effort"), RealtimePolicy::best_effort);
  EXPECT_EQ(parse_realtime_policy("off"), RealtimePolicy::off);
  EXPECT_FALSE(parse_realtime_policy("maybe").has_value());
}

TEST(RealtimePolicy, OffDoesNothingAndIsOk) {
  RealtimeParams p;
  p.policy = RealtimePolicy::off;
  const auto rep = apply_realtime_policy(p);
  EXPECT_TRUE(rep.ok);
  EXPECT_FALSE(rep.fully_realtime);
}

TEST(RealtimePolicy, BadPriorityFailsWithReason) {
  const auto st = set_fifo_priority(1000);
  EXPECT_FALSE(st.ok);
  EXPECT_NE(st.message.find("outside"), std::string::npos) << st.message;
}

// In a thread of its own (so the test runner keeps its scheduling): best-effort never fails,
// require fails exactly when some step failed, and every step carries a reason.
TEST(RealtimePolicy, BestEffortContinuesRequireReports) {
  std::thread t([] {
    RealtimeParams p;
    p.policy = RealtimePolicy::best_effort;
    p.lock_memory = false;  // keep the test process's memory behaviour unchanged
    p.priority = 10;
    p.cpu = 0;
    const auto rep = apply_realtime_policy(p);
    EXPECT_TRUE(rep.ok) << rep.summary();
    for (const auto& s : rep.steps) EXPECT_FALSE(s.message.empty()) << s.name;
    p.policy = RealtimePolicy::require;
    p.cpu = 100000;  // invalid: require must fail and say why
    const auto rep2 = apply_realtime_policy(p);
    EXPECT_FALSE(rep2.ok) << rep2.summary();
    EXPECT_NE(rep2.summary().find("invalid cpu"), std::string::npos) << rep2.summary();
  });
  t.join();
}

TEST(PeriodicLoop, TickIndicesAndStop) {
  auto stats = std::make_unique<LoopStatistics>(200'000);
  std::atomic<bool> stop{false};
  PeriodicLoop loop({.period_ns = 200'000, .start_ns = 0, .max_ticks = 50});
  std::uint64_t calls = 0, last_index = 0;
  bool monotone = true;
  loop.run([&](const TickInfo& t) noexcept {
    if (calls > 0 && t.index <= last_index) monotone = false;
    last_index = t.index;
    ++calls;
  }, stop, *stats);
  EXPECT_TRUE(monotone);
  EXPECT_EQ(calls, stats->cycles());
  EXPECT_EQ(stats->latency().count(), calls);
  // Every tick index below max_ticks was either executed or counted as skipped.
  EXPECT_EQ(calls + stats->missed_periods(), 50u);
}

// A clock the test drives: sleeping jumps to the deadline, the body advances time by hand.
struct ManualClock {
  std::int64_t* now;
  std::int64_t now_ns() const noexcept { return *now; }
  void sleep_until_ns(std::int64_t t) const noexcept { if (t > *now) *now = t; }
};

// Overruns right before the end (the regression: the last late tick was dropped, so a body that
// replays skipped ticks never saw the final indices and a station logged 593 of 600 rows).
TEST(PeriodicLoop, EveryIndexBelowMaxTicksReachesTheBodyOnceEvenWhenTheEndOverruns) {
  for (const std::uint64_t late_tick : {0u, 5u, 17u, 18u, 19u}) {
    auto stats = std::make_unique<LoopStatistics>(1000);
    std::atomic<bool> stop{false};
    std::int64_t now = 0;
    PeriodicLoop loop({.period_ns = 1000, .start_ns = 1000, .max_ticks = 20});
    std::vector<int> seen(20, 0);
    std::uint64_t last = 0;
    loop.run([&](const TickInfo& t) noexcept {
      for (std::uint64_t k = t.skipped_before; k > 0; --k) ++seen[t.index - k];
      ++seen[t.index];
      last = t.index;
      if (t.index == late_tick) now += 7'500;  // this tick takes 7.5 periods
    }, stop, *stats, ManualClock{&now});
    EXPECT_EQ(last, 19u) << "late tick " << late_tick;
    for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], 1) << "index " << i << ", late tick " << late_tick;
  }
}

TEST(PeriodicLoop, OverrunSkipsAndCounts) {
  // On the manual clock (below) so a loaded machine cannot add overruns of its own.
  auto stats = std::make_unique<LoopStatistics>(100'000);
  std::atomic<bool> stop{false};
  std::int64_t now = 0;
  PeriodicLoop loop({.period_ns = 100'000, .start_ns = 100'000, .max_ticks = 0});
  int n = 0;
  std::uint64_t seen_skip = 0;
  loop.run([&](const TickInfo& t) noexcept {
    seen_skip += t.skipped_before;
    if (n == 2) now += 550'000;  // this tick takes 5.5 periods: the next 5 are skipped
    if (++n == 10) stop = true;
  }, stop, *stats, ManualClock{&now});
  EXPECT_EQ(stats->deadline_misses(), 1u);
  EXPECT_EQ(stats->missed_periods(), 5u);
  EXPECT_EQ(seen_skip, 5u);
}

// The loop machinery itself (sleep, clock reads, statistics) allocates nothing on its thread.
TEST(PeriodicLoop, LoopDoesNotAllocate) {
  auto stats = std::make_unique<LoopStatistics>(100'000);
  std::atomic<bool> stop{false};
  PeriodicLoop loop({.period_ns = 100'000, .start_ns = 0, .max_ticks = 200});
  volatile double sink = 0;
  PHASELEAD_EXPECT_NO_ALLOC(loop.run([&](const TickInfo& t) noexcept { sink = sink + t.index; }, stop, *stats));
}
