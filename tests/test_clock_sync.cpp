// Time transfer (four timestamps), the offset/skew filter, the clock map, the clock-rate test
// hook and the delay estimator: pure logic, no network, no root.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <random>
#include <thread>

#include "alloc_counter.hpp"
#include "phaselead/network/clock_map.hpp"
#include "phaselead/network/clock_offset_filter.hpp"
#include "phaselead/network/delay_estimator.hpp"
#include "phaselead/rt/clock_rate_hook.hpp"
#include "phaselead/rt/periodic_loop.hpp"
#include <memory>

using namespace phaselead;

namespace {
// Server clock = offset + (1 + skew) * client clock (client = true time here).
struct Clocks {
  std::int64_t offset_ns;
  double skew;
  std::int64_t server(std::int64_t client_ns) const {
    return offset_ns + client_ns + static_cast<std::int64_t>(std::llround(skew * static_cast<double>(client_ns)));
  }
  std::int64_t true_offset(std::int64_t client_ns) const { return server(client_ns) - client_ns; }
};
TimeTransferSample exchange(const Clocks& c, std::int64_t t1, std::int64_t up_ns, std::int64_t turn_ns,
                            std::int64_t down_ns) {
  TimeTransferSample s;
  s.t1 = t1;
  s.t2 = c.server(t1 + up_ns);
  s.t3 = c.server(t1 + up_ns + turn_ns);
  s.t4 = t1 + up_ns + turn_ns + down_ns;
  return s;
}
}  // namespace

TEST(TimeTransferSample, SymmetricPathIsExactAsymmetryWithinHalfRtt) {
  const Clocks c{3'600'000'000'000, 0.0};  // server 1 h ahead
  const auto sym = exchange(c, 5'000'000'000, 80'000, 20'000, 80'000);
  EXPECT_EQ(sym.offset_ns(), 3'600'000'000'000);
  EXPECT_EQ(sym.rtt_ns(), 160'000);
  EXPECT_TRUE(sym.ordered());
  const auto asym = exchange(c, 5'000'000'000, 30'000, 20'000, 130'000);  // 100 us asymmetry
  EXPECT_EQ(asym.offset_ns() - 3'600'000'000'000, -50'000);  // (up - down) / 2
  EXPECT_LE(std::abs(asym.offset_ns() - 3'600'000'000'000), asym.rtt_ns() / 2);
  const Clocks behind{-3'600'000'000'000, 0.0};
  EXPECT_EQ(exchange(behind, 7'200'000'000'000, 50'000, 0, 50'000).offset_ns(), -3'600'000'000'000);
  TimeTransferSample bad = sym;
  bad.t4 = bad.t1 - 1;
  EXPECT_FALSE(bad.ordered());
}

TEST(ClockOffsetFilter, ConvergesOnOffsetAndSkewDespiteJitterAndSpikes) {
  const Clocks c{-3'600'000'000'000, 100e-6};  // 1 h behind, 100 ppm fast
  ClockOffsetFilter f;
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> jitter(1.0 / 20'000.0);  // 20 us mean queueing
  std::bernoulli_distribution spike(0.1);
  std::int64_t t = 10'000'000'000;
  int spikes = 0;
  for (int k = 0; k < 400; ++k, t += 50'000'000) {  // 20 Hz for 20 s
    std::int64_t up = 60'000 + static_cast<std::int64_t>(jitter(rng));
    std::int64_t down = 60'000 + static_cast<std::int64_t>(jitter(rng));
    if (spike(rng)) { up += 5'000'000; ++spikes; }  // a 5 ms queueing spike on one direction
    f.add(exchange(c, t, up, 10'000, down));
    if (k == 40) {  // after 2 s: offset within 200 us (the goal), skew not yet known
      ASSERT_TRUE(f.converged());
      EXPECT_LT(std::abs(f.offset_at(t) - c.true_offset(t)), 200'000);
    }
  }
  EXPECT_TRUE(f.converged());
  EXPECT_GE(f.counters().rtt_gated, static_cast<std::uint64_t>(spikes) * 9 / 10) << "spikes must be gated";
  EXPECT_LT(std::abs(f.offset_at(t) - c.true_offset(t)), 20'000);
  EXPECT_NEAR(f.skew_ppm(), 100.0, 5.0);
  // Extrapolated 1 s ahead, the skew keeps the estimate on the truth (100 us drift uncorrected).
  EXPECT_LT(std::abs(f.offset_at(t + 1'000'000'000) - c.true_offset(t + 1'000'000'000)), 25'000);
  EXPECT_GE(f.uncertainty_ns(), 60'000.0);  // half the smallest round trip
  EXPECT_LE(f.uncertainty_ns(), 80'000.0);
}

// A loaded host: every timestamp is late by a scheduling delay of 150 us on average (heavy
// tail), independently on each side. The offset of one sample is then off by ~100 us, and a slope
// fitted over the 3.2 s window alone moves by tens of ppm; the skew from the best sample of
// every 0.5 s over the anchors' span stays within a few ppm of the truth.
TEST(ClockOffsetFilter, SkewFromLongBaselineAnchorsOnALoadedHost) {
  const Clocks c{3'600'000'000'000, -100e-6};  // 1 h ahead, 100 ppm slow
  std::mt19937_64 rng(11);
  std::exponential_distribution<double> sched(1.0 / 150'000.0);
  ClockOffsetFilter f;
  std::int64_t t = 1'000'000'000;
  double worst_after_8s = 0;
  for (int k = 0; k < 300; ++k, t += 50'000'000) {  // 20 Hz for 15 s
    const auto up = 40'000 + static_cast<std::int64_t>(sched(rng));
    const auto down = 40'000 + static_cast<std::int64_t>(sched(rng));
    f.add(exchange(c, t, up, 5'000, down));
    if (k >= 160) worst_after_8s = std::max(worst_after_8s, std::abs(f.skew_ppm() + 100.0));
  }
  ASSERT_TRUE(f.converged());
  EXPECT_LT(worst_after_8s, 10.0) << "skew estimate error after 8 s [ppm]; resets " << f.counters().resets
                                  << ", gated " << f.counters().rtt_gated << ", outliers " << f.counters().outliers
                                  << ", accepted " << f.counters().accepted;
  EXPECT_LT(std::abs(f.offset_at(t) - c.true_offset(t)), 100'000);
}

TEST(ClockOffsetFilter, AsymmetryBoundHoldsForConstantAsymmetricPath) {
  const Clocks c{3'600'000'000'000, 0.0};
  ClockOffsetFilter f;
  std::int64_t t = 1'000'000'000;
  for (int k = 0; k < 50; ++k, t += 50'000'000) f.add(exchange(c, t, 20'000, 0, 300'000));
  const double err = std::abs(static_cast<double>(f.offset_at(t) - c.true_offset(t)));
  EXPECT_NEAR(err, 140'000.0, 1'000.0);      // the asymmetry /2: invisible to any two-way method
  EXPECT_LE(err, f.uncertainty_ns() + 1.0);  // ... but bounded by the reported uncertainty
}

TEST(ClockOffsetFilter, RejectsUnorderedTooLongAndOutliersThenFollowsARealJump) {
  const Clocks c{1'000'000, 0.0};
  ClockOffsetFilter f;
  std::int64_t t = 1'000'000'000;
  for (int k = 0; k < 20; ++k, t += 50'000'000) f.add(exchange(c, t, 50'000, 0, 50'000));
  ASSERT_TRUE(f.converged());
  TimeTransferSample u = exchange(c, t, 50'000, 0, 50'000);
  std::swap(u.t1, u.t4);
  EXPECT_EQ(f.add(u), TimeSampleVerdict::unordered);
  EXPECT_EQ(f.add(exchange(c, t, 60'000'000, 0, 50'000)), TimeSampleVerdict::rtt_too_long);
  // A sample whose offset is 5 ms off with a short round trip cannot be explained by the path.
  TimeTransferSample o = exchange(c, t, 50'000, 0, 50'000);
  o.t2 += 5'000'000;
  o.t3 += 5'000'000;
  EXPECT_EQ(f.add(o), TimeSampleVerdict::outlier);
  EXPECT_LT(std::abs(f.offset_at(t) - c.true_offset(t)), 1'000);
  // The peer's clock jumps by 2 s for good: after reset_after_outliers samples the filter follows.
  const Clocks jumped{2'001'000'000, 0.0};
  int resets = 0;
  for (int k = 0; k < 20; ++k, t += 50'000'000)
    resets += f.add(exchange(jumped, t, 50'000, 0, 50'000)) == TimeSampleVerdict::reset;
  EXPECT_EQ(resets, 1);
  EXPECT_TRUE(f.converged());
  EXPECT_LT(std::abs(f.offset_at(t) - jumped.true_offset(t)), 1'000);
}

TEST(ClockOffsetFilter, AddIsAllocationFree) {
  ClockOffsetFilter f;
  const Clocks c{42, 1e-5};
  std::int64_t t = 0;
  PHASELEAD_EXPECT_NO_ALLOC(for (int k = 0; k < 200; ++k, t += 50'000'000) f.add(exchange(c, t, 40'000, 0, 40'000)));
}

TEST(ClockOffsetFilter, BadParametersThrow) {
  ClockOffsetFilterParams p;
  p.gate_factor = 0.5;
  EXPECT_THROW(ClockOffsetFilter{p}, std::invalid_argument);
  p = {};
  p.max_skew_ppm = std::nan("");
  EXPECT_THROW(ClockOffsetFilter{p}, std::invalid_argument);
}

TEST(ClockMap, RoundTripsAndIdentityByDefault) {
  ClockMap m;
  EXPECT_FALSE(m.valid());
  EXPECT_EQ(m.to_reference(123'456'789), 123'456'789);
  m.set({5'000'000'000, 3'600'000'000'000, 100e-6});
  EXPECT_TRUE(m.valid());
  EXPECT_EQ(m.to_reference(5'000'000'000), 3'605'000'000'000);
  EXPECT_EQ(m.to_reference(6'000'000'000), 3'606'000'100'000);  // 1 s later: +100 us of skew
  for (std::int64_t x : {0LL, 5'000'000'000LL, 9'876'543'210'123LL})
    EXPECT_LE(std::abs(m.to_local(m.to_reference(x)) - x), 1);
}

TEST(ClockMap, ReadersNeverSeeHalfAnUpdate) {
  ClockMap m;
  std::atomic<bool> stop{false};
  std::atomic<long> torn{0}, reads{0};
  std::thread reader([&] {
    while (!stop.load()) {
      const ClockLine l = m.get();
      if (l.offset_ns != 2 * l.local_ref_ns || l.skew != static_cast<double>(l.local_ref_ns) * 1e-12) ++torn;
      ++reads;
    }
  });
  // Write until the reader has taken many snapshots while updates were going on.
  for (std::int64_t k = 1; reads.load() < 100'000 && k < 100'000'000; ++k) m.set({k, 2 * k, static_cast<double>(k) * 1e-12});
  stop = true;
  reader.join();
  EXPECT_EQ(torn.load(), 0);
  EXPECT_GE(reads.load(), 100'000);
  PHASELEAD_EXPECT_NO_ALLOC((void)m.to_reference(5));
}

TEST(ClockRateHook, ScalesAroundThePivotAndInvertsExactly) {
  EXPECT_EQ(clock_rate_for_testing(), 1.0);
  EXPECT_EQ(scaled_from_raw_ns(123), 123);
  EXPECT_THROW(set_clock_rate_for_testing(1.01), std::invalid_argument);
  set_clock_rate_for_testing(1.0 + 100e-6);
  const std::int64_t p = scaled_from_raw_ns(raw_monotonic_ns());
  const std::int64_t r0 = raw_from_scaled_ns(p);
  EXPECT_EQ(scaled_from_raw_ns(r0 + 1'000'000'000) - scaled_from_raw_ns(r0), 1'000'100'000);
  for (std::int64_t d : {0LL, 1'000'000LL, 3'600'000'000'000LL})
    EXPECT_LE(std::abs(raw_from_scaled_ns(scaled_from_raw_ns(r0 + d)) - (r0 + d)), 1);
  set_clock_rate_for_testing(1.0);
  EXPECT_EQ(scaled_from_raw_ns(r0), r0);
}

TEST(DelayEstimator, MedianIgnoresLateBurstsAndFollowsSteps) {
  DelayEstimator e;
  EXPECT_FALSE(e.has_estimate());
  EXPECT_TRUE(std::isnan(e.estimate()));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-3);
  double t = 0;
  for (int k = 0; k < 3000; ++k, t += 1e-3) e.add(0.060 + noise(rng), t);
  EXPECT_NEAR(e.estimate(), 0.060, 4e-4);
  EXPECT_NEAR(e.spread_s(), 1e-3, 3e-4);
  // A loaded host delivers 20 messages in a row 20 ms late (one-sided): the mean of the window
  // would move by 20/64 * 20 ms = 6 ms; the median by less than the noise.
  const double before = e.estimate();
  for (int k = 0; k < 20; ++k, t += 1e-3) e.add(0.080 + noise(rng), t);
  EXPECT_LT(e.estimate() - before, 1e-3);
  for (int k = 0; k < 200; ++k, t += 1e-3) e.add(0.090 + noise(rng), t);  // the path got 30 ms slower
  EXPECT_NEAR(e.estimate(), 0.090, 4e-4);
  e.add(std::nan(""), t);
  e.add(-1.0, t);
  EXPECT_EQ(e.ignored(), 2u);
  EXPECT_EQ(e.samples(), 3220);
  PHASELEAD_EXPECT_NO_ALLOC(e.add(0.08, t + 1e-3));
  DelayEstimatorParams bad;
  bad.window = 0;
  EXPECT_THROW(DelayEstimator{bad}, std::invalid_argument);
}

TEST(ReferenceClock, LoopSleepsUntilMappedDeadlines) {
  ClockMap m;
  m.set({monotonic_ns(), 3'600'000'000'000, 50e-6});  // reference 1 h ahead, 50 ppm fast
  const ReferenceClock rc{&m};
  // Taken before the start is chosen: a preemption in between must not shorten the lead.
  const std::int64_t local_start = monotonic_ns();
  PeriodicLoopParams lp;
  lp.period_ns = 1'000'000;
  lp.start_ns = rc.now_ns() + 2'000'000;
  lp.max_ticks = 5;
  std::atomic<bool> stop{false};
  auto stats = std::make_unique<LoopStatistics>(lp.period_ns);
  // Under load the loop may skip periods (index jumps): check each tick that ran against its index.
  std::int64_t deadlines[5]{}, wakes[5]{};
  bool ran[5]{};
  std::uint64_t n = 0;
  PeriodicLoop(lp).run([&](const TickInfo& ti) noexcept {
    if (ti.index < 5) { deadlines[ti.index] = ti.deadline_ns; wakes[ti.index] = ti.wake_ns; ran[ti.index] = true; }
    ++n;
  }, stop, *stats, rc);
  // A loaded machine may skip periods (counted); every tick index ran or was counted as missed.
  EXPECT_EQ(n + stats->missed_periods(), 5u);
  EXPECT_TRUE(ran[0]);
  for (int k = 0; k < 5; ++k) {
    if (!ran[k]) continue;
    EXPECT_EQ(deadlines[k], lp.start_ns + k * lp.period_ns);
    EXPECT_GE(wakes[k], deadlines[k]) << "woke before the mapped deadline";
  }
  // Slept on the mapped deadline, not an hour: the loop took at least the 2 ms lead.
  EXPECT_GE(monotonic_ns() - local_start, 2'000'000 - 10'000);
}
