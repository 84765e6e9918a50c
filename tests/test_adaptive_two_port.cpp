// The adaptive two-port (compensation/adaptive_two_port.hpp): the follower runs the bank scored at
// the scoring delay and sends the mixture in horizon form; the leader regenerates it. Pinned
// against the one-port at zero delay error, the horizon form against every member's prediction,
// stability under lost messages, allocation-free station ticks, float beside double, DOF 3.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "expect_throw_message.hpp"
#include "phaselead/evaluation/offline.hpp"
#include "phaselead/signals/signal_corpus.hpp"
#include "phaselead/stations/follower_station.hpp"
#include "phaselead/stations/leader_station.hpp"

using namespace phaselead;

namespace {

std::vector<double> times(std::size_t n, double dt) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i) * dt;
  return t;
}
double rms(const std::vector<double>& y) {
  double s = 0;
  for (double v : y) s += v * v;
  return std::sqrt(s / static_cast<double>(y.size()));
}
double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

}  // namespace

// The regenerated mixture at any horizon equals Σ_m w_m ŷ_m evaluated member by member: every
// member kind (R-BMFLC with and without trend, linear, Kalman, damped, hold) in horizon form.
TEST(AdaptiveTwoPort, HorizonFormEqualsTheMixtureOfEveryMember) {
  const AdaptiveParams a = AdaptiveParams::defaults(1e-3);
  const auto y = signals::generate_signal(signals::SignalKind::kMixture, 5, 6.0, 1000.0);
  AdaptiveTwoPortSource<double> src(a, 0.08);
  AdaptiveTwoPortRegenerator<double> regen(a);
  EXPECT_EQ(src.layout().size, 140) << "31 + 61 + 43 harmonics, 3 polynomial, 2 damped";
  Eigen::Matrix<double, 1, 1> in, out;
  AdaptiveTwoPortSource<double>::Bank::Predictions pred(src.bank().size(), 1);
  int checked = 0;
  for (std::size_t n = 0; n < y.size(); ++n) {
    in[0] = y[n];
    const double ts = static_cast<double>(n) * 1e-3;
    src.update(in, ts);
    if (n % 997 != 0 || n < 2000) continue;
    regen.receive(src.coefficients(), ts);
    for (double tau : {0.0, 0.013, 0.06, 0.15, 0.4}) {
      src.bank().predict(ts + tau, pred);
      const double direct = src.mixer().weights().col(0).dot(pred.col(0));
      regen.output(ts + tau, out);
      EXPECT_NEAR(out[0], direct, 1e-10 * (1.0 + pred.cwiseAbs().maxCoeff())) << "n " << n << " tau " << tau;
      ++checked;
    }
  }
  EXPECT_GE(checked, 15);
}

// Zero delay error: scored at the actual delay, the follower's mixer sees the same predictions for
// the same targets as the one-port's, so the weights are bit-identical (times on an exact binary
// grid) and the outputs agree to rounding (the collapse re-associates the sums); ξ ≠ 1 too.
TEST(AdaptiveTwoPort, ZeroDelayErrorReproducesTheOnePort) {
  const double dt = 1.0 / 1024.0;
  const int d = 80;
  const auto y = signals::generate_signal(signals::SignalKind::kMixture, 3, 8.0, 1024.0);
  const auto t = times(y.size(), dt);
  for (double xi : {1.0, 1.3}) {
    AdaptiveParams a = AdaptiveParams::defaults(dt);
    a.xi = xi;
    AdaptiveCompensator<double> one(a);
    AdaptiveTwoPortSource<double> src(a, d * dt);
    std::vector<Eigen::MatrixXd> w(y.size());
    Eigen::Matrix<double, 1, 1> in;
    int differing = 0;
    for (std::size_t n = 0; n < y.size(); ++n) {
      in[0] = y[n];
      src.update(in, t[n]);
      w[n] = src.mixer().weights();
      if (n < static_cast<std::size_t>(d)) continue;
      const std::size_t s = n - d;
      in[0] = y[s];
      one.receive(in, t[s], static_cast<std::int64_t>(s), t[n]);
      differing += (one.weights().array() != w[s].array()).count() > 0;
    }
    EXPECT_EQ(differing, 0) << "weights of the one-port and the follower differ (xi " << xi << ")";
    EXPECT_GT(src.mixer().scored(), static_cast<std::int64_t>(y.size()) - 2 * d);
    AdaptiveCompensator<double> one2(a);
    const auto r1 = run_one_port_offline(one2, t, y, d);
    const auto r2 = run_adaptive_two_port_offline(a, t, y, d);
    EXPECT_LT(max_abs_diff(r1.compensated, r2.compensated), 1e-9 * rms(y)) << "xi " << xi;
  }
  // On the 1 ms grid t_s + D̂ and t_n may differ in the last bit; the outputs still agree closely.
  const auto y2 = signals::generate_signal(signals::SignalKind::kReaching, 4, 8.0, 1000.0);
  const auto t2 = times(y2.size(), 1e-3);
  const AdaptiveParams a = AdaptiveParams::defaults(1e-3);
  AdaptiveCompensator<double> one(a);
  const auto r1 = run_one_port_offline(one, t2, y2, 100);
  const auto r2 = run_adaptive_two_port_offline(a, t2, y2, 100);
  EXPECT_LT(max_abs_diff(r1.compensated, r2.compensated), 1e-6 * rms(y2));
}

// With output limits the one-port clamps each member before mixing, the two-port the mixture:
// both stay inside the limits, and score alike on a contact force.
TEST(AdaptiveTwoPort, LimitsClampTheMixture) {
  AdaptiveParams a = AdaptiveParams::defaults(1e-3);
  a.limits = OutputLimits::unilateral();
  const auto y = signals::generate_signal(signals::SignalKind::kContactForce, 2, 20.0, 1000.0);
  const auto t = times(y.size(), 1e-3);
  AdaptiveCompensator<double> one(a);
  const auto r1 = run_one_port_offline(one, t, y, 100);
  const auto r2 = run_adaptive_two_port_offline(a, t, y, 100);
  double lo = 0;
  for (double v : r2.compensated) lo = std::min(lo, v);
  EXPECT_GE(lo, 0.0);
  const double e1 = score(t, y, r1, 100, 3.0).nrmse(), e2 = score(t, y, r2, 100, 3.0).nrmse();
  EXPECT_LT(e2, 1.0);
  EXPECT_NEAR(e2, e1, 0.1 * e1) << "one-port " << e1 << ", two-port " << e2;
}

namespace {

double dof_force(int j, double t) { return 5.0 + (2.0 + j) * std::sin(2 * M_PI * (0.6 + 0.35 * j) * t + j); }

template <class Scalar, int Dof>
struct Loop {
  FollowerStation<Scalar, Dof> fs;
  LeaderStation<Scalar, Dof> ls;
  double err_comp[Dof] = {}, err_delayed[Dof] = {}, max_abs = 0.0;
  std::int64_t allocations = 0;
  std::vector<double> compensated;  // DOF 0
  std::uint64_t stale_ticks = 0;

  static FollowerStationParams fparams() {
    FollowerStationParams p;
    p.mode = CompensatorMode::two_port;
    p.predictor = CompensatorPredictor::adaptive;
    p.scoring_delay_s = 0.06;
    return p;
  }
  static LeaderStationParams lparams() {
    LeaderStationParams p;
    p.mode = CompensatorMode::two_port;
    p.predictor = CompensatorPredictor::adaptive;
    return p;
  }
  Loop() : fs(fparams()), ls(lparams()) {}

  // 60 ms each way; `lost(n)` drops the message sent at tick n.
  template <class Lost>
  void run(double seconds, Lost&& lost) {
    std::vector<FollowerWeights> line(60);
    std::vector<bool> sent(60, false);
    DeviceReading<Scalar, Dof> r;
    r.has_force_sensor = true;
    DeviceReading<Scalar, Dof> lr;
    for (int n = 0; n < static_cast<int>(seconds * 1000); ++n) {
      const double t = n * 1e-3;
      for (int j = 0; j < Dof; ++j) r.force[j] = Scalar(-dof_force(j, t));  // push-back = dof_force(j, t)
      const auto slot = static_cast<std::size_t>(n % 60);
      const typename LeaderStation<Scalar, Dof>::Tick* k = nullptr;
      {
        phaselead::testing::AllocationCounter c;
        fs.tick(r, t);
        if (sent[slot]) ls.on_follower_weights(line[slot], t);  // sent 60 ticks ago
        sent[slot] = !lost(n);
        if (sent[slot]) line[slot] = fs.weights_msg();
        k = &ls.tick(lr, t);
        allocations += c.count();
      }
      compensated.push_back(static_cast<double>(k->compensated[0]));
      for (int j = 0; j < Dof; ++j) max_abs = std::max(max_abs, std::abs(static_cast<double>(k->compensated[j])));
      if (t < 3.0 || k->stale) continue;
      for (int j = 0; j < Dof; ++j) {
        err_comp[j] += std::pow(static_cast<double>(k->compensated[j]) - dof_force(j, t), 2);
        err_delayed[j] += std::pow(static_cast<double>(k->received[j]) - dof_force(j, t), 2);
      }
    }
    stale_ticks = ls.counters().stale_ticks;
  }
};

}  // namespace

// 3 DOF through both stations: no allocation per tick, each DOF beats the delay, and each DOF of
// the 3-DOF run is the 1-DOF run of its own signal (the mixture is per DOF).
TEST(AdaptiveTwoPort, ThreeDofStationsAllocationFreeAndPerDof) {
  auto three = std::make_unique<Loop<double, 3>>();
  three->run(8.0, [](int) { return false; });
  EXPECT_EQ(three->allocations, 0) << "follower tick + leader receive + tick allocated";
  EXPECT_EQ(three->stale_ticks, 0u);
  for (int j = 0; j < 3; ++j) EXPECT_LT(three->err_comp[j], 0.1 * three->err_delayed[j]) << "DOF " << j;
  auto single = std::make_unique<Loop<double, 1>>();
  single->run(8.0, [](int) { return false; });
  ASSERT_EQ(single->compensated.size(), three->compensated.size());
  EXPECT_LT(max_abs_diff(single->compensated, three->compensated), 1e-9);
  EXPECT_EQ(two_port_weights_per_dof(Loop<double, 3>::lparams()), 140);
}

TEST(AdaptiveTwoPort, FloatRunsBesideDouble) {
  auto d = std::make_unique<Loop<double, 1>>();
  auto f = std::make_unique<Loop<float, 1>>();
  d->run(8.0, [](int) { return false; });
  f->run(8.0, [](int) { return false; });
  EXPECT_EQ(f->allocations, 0);
  double diff = 0, norm = 0;
  for (std::size_t i = 3000; i < d->compensated.size(); ++i) {
    diff += std::pow(f->compensated[i] - d->compensated[i], 2);
    norm += d->compensated[i] * d->compensated[i];
  }
  EXPECT_LT(std::sqrt(diff / norm), 0.02);
  EXPECT_LT(f->err_comp[0], 0.1 * f->err_delayed[0]);
}

// Lost messages only lengthen the horizon of the newest mixture: with 30 % random loss plus a
// 400 ms outage the output stays finite and bounded (the horizon is capped at the stale limit,
// where the leader ramps the force to zero), and the error outside the outage stays far below the
// delay's.
TEST(AdaptiveTwoPort, StaysBoundedWhenMessagesAreLost) {
  std::mt19937_64 rng(7);
  std::bernoulli_distribution drop(0.3);
  auto lossy = std::make_unique<Loop<double, 1>>();
  lossy->run(12.0, [&](int n) { return (n >= 6000 && n < 6400) || drop(rng); });
  auto clean = std::make_unique<Loop<double, 1>>();
  clean->run(12.0, [](int) { return false; });
  EXPECT_GT(lossy->stale_ticks, 200u) << "the outage makes the input stale";
  for (double v : lossy->compensated) ASSERT_TRUE(std::isfinite(v));
  EXPECT_LT(lossy->max_abs, 1.5 * clean->max_abs) << "the held mixture ran away";
  EXPECT_LT(lossy->err_comp[0], 0.2 * lossy->err_delayed[0]);
  EXPECT_LT(lossy->err_comp[0], 4.0 * clean->err_comp[0]);
  const auto* g = lossy->ls.adaptive_regenerator();
  ASSERT_NE(g, nullptr);
  EXPECT_DOUBLE_EQ(g->max_horizon(), 0.06 + 0.05);
}

TEST(AdaptiveTwoPort, ValidationNamesTheProblem) {
  FollowerStationParams f = Loop<double, 1>::fparams();
  f.decimation = 2;
  EXPECT_THROW_MESSAGE((FollowerStation<double, 1>{f}), std::invalid_argument, "decimation 1");
  f = Loop<double, 1>::fparams();
  f.scoring_delay_s = 3.0;
  EXPECT_THROW_MESSAGE((FollowerStation<double, 1>{f}), std::invalid_argument, "scoring_delay_s");
  f = Loop<double, 1>::fparams();
  f.adaptive.bank.of<RbmflcMember>().push_back({"wide", {0.1, 13.0, 0.1}, 0.02, 5.0, 1e-4, 1.0});  // 261 more numbers
  EXPECT_THROW_MESSAGE((FollowerStation<double, 1>{f}), std::invalid_argument, "larger than kMsgMaxWeights");
  LeaderStationParams l = Loop<double, 1>::lparams();
  l.adaptive = f.adaptive;
  EXPECT_THROW_MESSAGE((LeaderStation<double, 1>{l}), std::invalid_argument, "larger than kMsgMaxWeights");
  l = Loop<double, 1>::lparams();
  l.adaptive = AdaptiveParams::defaults(2e-3);
  EXPECT_THROW_MESSAGE((LeaderStation<double, 1>{l}), std::invalid_argument, "sample period must equal dt");
  // A message of the wrong size is rejected and counted, not evaluated.
  LeaderStation<double, 1> ls(Loop<double, 1>::lparams());
  FollowerWeights m;
  m.num_dof = 1;
  m.num_weights = 61;
  m.utime = 1000;
  ls.on_follower_weights(m, 0.1);
  EXPECT_EQ(ls.counters().rejected, 1u);
  EXPECT_THROW_MESSAGE((AdaptiveTwoPortRegenerator<double>{AdaptiveParams::defaults(), 1, 0.0}), std::invalid_argument,
                       "max horizon");
}
