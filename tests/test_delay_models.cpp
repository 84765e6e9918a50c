#include <gtest/gtest.h>

#include <cstdio>
#include <algorithm>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "phaselead/network/delay_models.hpp"

using namespace phaselead;

TEST(DelayModel, ConstantAndTriangular) {
  DelayParams p;
  p.constant_ms = 42.0;
  DelayModel c(p);
  DelayDecision d;
  PHASELEAD_EXPECT_NO_ALLOC(d = c.decide(3.7));
  EXPECT_DOUBLE_EQ(d.delay_s, 0.042);
  EXPECT_FALSE(d.dropped);
  EXPECT_TRUE(c.fifo_compatible());

  DelayParams t;
  t.profile = DelayProfile::triangular;  // 60..100 ms, 0.5 Hz
  DelayModel tri(t);
  EXPECT_NEAR(tri.decide(0.0).delay_s, 0.060, 1e-12);
  EXPECT_NEAR(tri.decide(0.5).delay_s, 0.080, 1e-12);  // quarter period: halfway up
  EXPECT_NEAR(tri.decide(1.0).delay_s, 0.100, 1e-12);  // half period: maximum
  EXPECT_NEAR(tri.decide(1.5).delay_s, 0.080, 1e-12);
  EXPECT_NEAR(tri.decide(2.0).delay_s, 0.060, 1e-12);
  EXPECT_TRUE(tri.fifo_compatible());
}

TEST(DelayModel, JitterBoundsSeedAndFifo) {
  DelayParams p;
  p.constant_ms = 50.0;
  p.jitter = JitterKind::uniform;
  p.jitter_ms = 5.0;
  p.seed = 7;
  DelayModel a(p), b(p);
  EXPECT_FALSE(a.fifo_compatible());
  bool reordered = false;
  double prev_arrival = -1.0;
  for (int i = 0; i < 5000; ++i) {
    const double t = i * 1e-3;
    const auto da = a.decide(t);
    const auto db = b.decide(t);
    EXPECT_EQ(da.delay_s, db.delay_s);  // same seed, same draws
    EXPECT_GE(da.delay_s, 0.045 - 1e-12);
    EXPECT_LE(da.delay_s, 0.055 + 1e-12);
    if (t + da.delay_s < prev_arrival) reordered = true;
    prev_arrival = t + da.delay_s;
  }
  EXPECT_TRUE(reordered) << "5 ms jitter at 1 kHz must reorder without FIFO";

  p.fifo = true;
  p.jitter = JitterKind::gaussian;
  p.loss = LossKind::bernoulli;
  p.loss_prob = 0.2;
  DelayModel f(p);
  prev_arrival = -1.0;
  for (int i = 0; i < 5000; ++i) {
    const double t = i * 1e-3;
    DelayDecision d;
    PHASELEAD_EXPECT_NO_ALLOC(d = f.decide(t));
    if (d.dropped) continue;
    EXPECT_GE(t + d.delay_s, prev_arrival);
    EXPECT_GE(d.delay_s, 0.0);
    prev_arrival = t + d.delay_s;
  }
}

TEST(DelayModel, BernoulliAndBurstLossRates) {
  DelayParams p;
  p.loss = LossKind::bernoulli;
  p.loss_prob = 0.1;
  DelayModel m(p);
  int lost = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) lost += m.decide(i * 1e-3).dropped;
  EXPECT_NEAR(lost / double(n), 0.1, 0.005);
  EXPECT_EQ(m.dropped(), static_cast<std::uint64_t>(lost));

  // Gilbert-Elliott: stationary bad fraction p_gb/(p_gb+p_bg) = 0.01/0.31; losses come in bursts
  // of mean length 1/p_bg = 3.33.
  DelayParams g;
  g.loss = LossKind::gilbert_elliott;
  DelayModel ge(g);
  int losses = 0, bursts = 0;
  bool prev = false;
  for (int i = 0; i < n; ++i) {
    const bool d = ge.decide(i * 1e-3).dropped;
    losses += d;
    if (d && !prev) ++bursts;
    prev = d;
  }
  EXPECT_NEAR(losses / double(n), 0.01 / 0.31, 0.006);
  EXPECT_NEAR(losses / double(bursts), 1.0 / 0.3, 0.4);
}

TEST(DelayModel, TraceInterpolateLoopAndHold) {
  DelayParams p;
  std::vector<std::pair<double, double>> tr{{0.0, 10.0}, {1.0, 30.0}, {2.0, 20.0}};
  DelayModel loop(p, tr);
  EXPECT_NEAR(loop.decide(0.5).delay_s, 0.020, 1e-12);
  EXPECT_NEAR(loop.decide(1.5).delay_s, 0.025, 1e-12);
  // period = span 2 s + mean spacing 1 s = 3 s; at 2.5 s half way from 20 back to 10
  EXPECT_NEAR(loop.decide(2.5).delay_s, 0.015, 1e-12);
  EXPECT_NEAR(loop.decide(3.5).delay_s, 0.020, 1e-12);
  p.trace_loop = false;
  DelayModel hold(p, tr);
  EXPECT_NEAR(hold.decide(10.0).delay_s, 0.020, 1e-12);

}

TEST(DelayModel, ValidateRejects) {
  DelayParams p;
  p.loss_prob = 1.5;
  EXPECT_THROW(DelayModel{p}, std::invalid_argument);
  DelayParams t;
  t.profile = DelayProfile::triangular;
  t.tri_max_ms = 10.0;
  EXPECT_THROW(DelayModel{t}, std::invalid_argument);
  DelayParams tr;
  tr.profile = DelayProfile::trace;
  EXPECT_THROW(DelayModel{tr}, std::invalid_argument);
}

TEST(DelayLine, OrdersByArrivalAndCountsOverflow) {
  DelayLine<int> line(4);
  PHASELEAD_EXPECT_NO_ALLOC(line.push(1, 0.30));
  PHASELEAD_EXPECT_NO_ALLOC(line.push(2, 0.10));  // overtakes
  PHASELEAD_EXPECT_NO_ALLOC(line.push(3, 0.20));
  PHASELEAD_EXPECT_NO_ALLOC(line.push(4, 0.20));  // equal arrival keeps send order
  EXPECT_FALSE(line.push(5, 0.0));
  EXPECT_EQ(line.overflows(), 1u);
  int out = 0;
  EXPECT_FALSE(line.pop_ready(0.05, out));
  std::vector<int> got;
  got.reserve(8);
  std::size_t n = 0;
  PHASELEAD_EXPECT_NO_ALLOC(n = line.deliver(0.25, [&](int m, double) { got.push_back(m); }));
  EXPECT_EQ(n, 3u);
  EXPECT_EQ(got, (std::vector<int>{2, 3, 4}));
  EXPECT_TRUE(line.pop_ready(1.0, out));
  EXPECT_EQ(out, 1);
  EXPECT_EQ(line.size(), 0u);
  // wrap-around
  for (int round = 0; round < 10; ++round) {
    for (int k = 0; k < 3; ++k) line.push(k, round + 0.1 * (3 - k));
    for (int k = 2; k >= 0; --k) {
      ASSERT_TRUE(line.pop_ready(round + 1.0, out));
      EXPECT_EQ(out, k);
    }
  }
}

// The ring grows in place (64 slots, doubling up to the capacity): against a plain sorted list
// with random arrival times, bursts that cross every growth step, a capacity that is not a power
// of two and messages that own memory, the line delivers the same messages in the same order and
// drops the same ones.
TEST(DelayLine, GrowsInPlaceAndMatchesASortedReference) {
  for (const std::size_t capacity : {std::size_t{1}, std::size_t{3}, std::size_t{64}, std::size_t{65}, std::size_t{300},
                                     std::size_t{1024}}) {
    DelayLine<std::string> line(capacity);
    std::vector<std::pair<double, std::string>> ref;  // arrival order, stable
    std::uint64_t ref_overflows = 0;
    std::mt19937_64 rng(capacity);
    std::uniform_real_distribution<double> delay(0.0, 0.2);
    std::uniform_int_distribution<int> burst(0, 40);
    double now = 0;
    std::size_t max_in_flight = 0;
    for (int step = 0; step < 400; ++step) {
      const int n = (step % 50 < 25) ? burst(rng) : burst(rng) / 8;  // fill, then drain
      for (int i = 0; i < n; ++i) {
        const double arrival = now + delay(rng);
        const std::string msg = "message number " + std::to_string(step * 100 + i) + " with a long enough body";
        const bool pushed = line.push(msg, arrival);
        if (ref.size() == capacity) {
          ++ref_overflows;
          EXPECT_FALSE(pushed);
        } else {
          EXPECT_TRUE(pushed);
          auto it = std::upper_bound(ref.begin(), ref.end(), arrival,
                                     [](double a, const auto& e) { return a < e.first; });
          ref.insert(it, {arrival, msg});
        }
        max_in_flight = std::max(max_in_flight, ref.size());
      }
      now += 0.01;
      std::vector<std::string> got;
      line.deliver(now, [&](const std::string& m, double) { got.push_back(m); });
      std::vector<std::string> want;
      while (!ref.empty() && ref.front().first <= now) {
        want.push_back(ref.front().second);
        ref.erase(ref.begin());
      }
      ASSERT_EQ(got, want) << "capacity " << capacity << " step " << step;
      ASSERT_EQ(line.size(), ref.size());
    }
    EXPECT_EQ(line.overflows(), ref_overflows);
    EXPECT_LE(line.slots_in_use(), capacity);
    // Only what was in flight was ever constructed: at most the next doubling past it.
    EXPECT_LE(line.slots_in_use(), std::max<std::size_t>(64, 2 * max_in_flight)) << "capacity " << capacity;
    if (capacity >= 300) EXPECT_GT(line.slots_in_use(), 64u) << "the bursts should have widened the ring";
  }
}

TEST(DelayLine, WideningDoesNotAllocateAndKeepsOrder) {
  DelayLine<int> line(2048);
  EXPECT_EQ(line.slots_in_use(), 64u);
  for (int i = 0; i < 200; ++i) PHASELEAD_EXPECT_NO_ALLOC(line.push(i, 1.0 - 1e-3 * (i % 7)));
  EXPECT_EQ(line.slots_in_use(), 256u);
  EXPECT_EQ(line.capacity(), 2048u);
  int out = 0, prev_key = -1;
  double prev = -1;
  for (int i = 0; i < 200; ++i) {
    double arrival = 0;
    ASSERT_TRUE(line.pop_ready(2.0, out, &arrival));
    EXPECT_GE(arrival, prev);
    if (arrival == prev) EXPECT_GT(out, prev_key);  // equal arrivals keep send order
    prev = arrival;
    prev_key = out;
  }
  DelayLine<int> moved(std::move(line));
  EXPECT_EQ(moved.capacity(), 2048u);
  EXPECT_TRUE(moved.push(7, 0.0));
  EXPECT_TRUE(moved.pop_ready(0.0, out));
  EXPECT_EQ(out, 7);
}

// construct_all_slots() (the netshim's real-time lines) constructs every slot at once, with
// messages in flight and the head mid-ring, keeping their order; later pushes never widen.
TEST(DelayLine, ConstructAllSlotsKeepsOrderAndNeverWidensAgain) {
  DelayLine<std::string> line(1000);
  for (int i = 0; i < 50; ++i) line.push("m" + std::to_string(i), 0.01 * i);
  std::string out;
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(line.pop_ready(1.0, out));  // head at slot 30
  for (int i = 50; i < 70; ++i) line.push("m" + std::to_string(i), 0.01 * i);  // wraps the 64-slot ring
  ASSERT_EQ(line.slots_in_use(), 64u);
  line.construct_all_slots();
  EXPECT_EQ(line.slots_in_use(), 1000u);
  EXPECT_EQ(line.size(), 40u);
  for (int i = 70; i < 900; ++i) PHASELEAD_EXPECT_NO_ALLOC(line.push(std::to_string(i), 0.01 * i));
  EXPECT_EQ(line.slots_in_use(), 1000u);
  for (int i = 30; i < 70; ++i) {
    ASSERT_TRUE(line.pop_ready(100.0, out));
    EXPECT_EQ(out, "m" + std::to_string(i));
  }
  EXPECT_EQ(line.size(), 830u);
}

TEST(SimulatedChannel, ConstantDelayDeliversOnTime) {
  DelayParams p;
  p.constant_ms = 5.0;
  SimulatedChannel<int> ch(p, 64);
  std::vector<int> got;
  got.reserve(64);
  for (int i = 0; i < 20; ++i) {
    const double t = i * 1e-3;
    PHASELEAD_EXPECT_NO_ALLOC(ch.send(i, t));
    PHASELEAD_EXPECT_NO_ALLOC(ch.deliver(t + 1e-9, [&](int m, double) { got.push_back(m); }));
    if (i >= 5) EXPECT_EQ(got.back(), i - 5);
  }
}
