#include <gtest/gtest.h>

#include <random>

#include "alloc_counter.hpp"
#include "phaselead/passivity/mtdpc.hpp"
#include "phaselead/passivity/tdpa.hpp"

using namespace phaselead;
using V1 = Vec<double, 1>;
using V3 = Vec<double, 3>;

// Sign convention: pressing (v > 0) against a push-back force (f > 0) is power INTO the
// teleoperator, so a spring-like wall is passive and never triggers the PC.
TEST(Tdpa, SignConventionPassiveWallNeverTriggers) {
  TdpaImpedance<double, 1> pc;
  const double dt = 1e-3;
  double x = 0.0;
  for (int n = 0; n < 4000; ++n) {
    const double v = 0.2 * std::cos(2 * M_PI * 0.5 * n * dt);
    x += v * dt;
    const double f = 400.0 * x + 5.0 * v;  // a passive spring-damper (x starts at 0)
    V1 out;
    PHASELEAD_EXPECT_NO_ALLOC(out = pc.step(V1(f), V1(v)));
    EXPECT_EQ(pc.last().alpha, 0.0) << n;
    EXPECT_EQ(out[0], f);
  }
  EXPECT_GT(pc.energy(), 0.0);  // damping dissipated energy: credit accumulated
}

TEST(Tdpa, PurelyActiveElementTriggersAndIsDissipated) {
  // A negative damper f = -c v generates energy continuously: the PC must act on every step
  // after the first, and the output must become passive (f_out . v >= 0 up to eps).
  TdpaImpedance<double, 1> pc;
  int active = 0;
  for (int n = 0; n < 1000; ++n) {
    const double v = 0.1 + 0.05 * std::sin(n * 0.01);
    const double f = -8.0 * v;
    const V1 out = pc.step(V1(f), V1(v));
    if (pc.last().alpha > 0) ++active;
    EXPECT_GE(pc.last().energy_after, -pc.last().alpha * pc.params().epsilon - 1e-15);
    // energy_after is the energy delivered by the PC's OUTPUT so far (sum f_out v dt)
    (void)out;
  }
  EXPECT_EQ(active, 1000);
  EXPECT_GT(pc.dissipated_total(), 0.0);
}

TEST(Tdpa, AdmittanceCausalityCorrectsVelocity) {
  TdpaAdmittance<double, 1> pc;
  for (int n = 0; n < 200; ++n) {
    const double f = 2.0;
    const double v = -0.05;  // flow out against the force: active
    V1 vout;
    PHASELEAD_EXPECT_NO_ALLOC(vout = pc.step(V1(f), V1(v)));
    const double beta = pc.last().alpha;
    EXPECT_GT(beta, 0.0);
    EXPECT_DOUBLE_EQ(vout[0], v + beta * f);
  }
}

// Property: random forces, velocities and delays (the force is a randomly delayed copy of a
// spring reacting to the velocity -- the classic delay-induced active element). With the PC on,
// the observer energy after dissipation is never below -alpha_max*eps except at counted
// saturations, for every seed.
template <class PC>
void random_delay_property(PC& pc, std::uint64_t seed, double alpha_max_eps, int* sat_seen) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double dt = 1e-3;
  const int delay = 20 + static_cast<int>(u(rng) * 180);  // 20..200 ms
  const double k = 100 + 900 * u(rng), freq = 0.3 + 2.0 * u(rng), amp = 0.05 + 0.3 * u(rng);
  std::vector<double> xs(20000, 0.0);
  double x = 0;
  int saturated = 0;
  for (int n = 0; n < 20000; ++n) {
    const double v = amp * std::sin(2 * M_PI * freq * n * dt) + 0.02 * (u(rng) - 0.5);
    x += v * dt;
    xs[n] = x;
    const double xd = n >= delay ? xs[n - delay] : 0.0;
    const double f = std::max(0.0, k * xd) + 3.0 * (u(rng) - 0.5);
    Vec<double, 1> out;
    PHASELEAD_EXPECT_NO_ALLOC(out = pc.step(Vec<double, 1>(f), Vec<double, 1>(v)));
    const auto& s = pc.last();
    if (s.saturated) {
      ++saturated;
    } else {
      ASSERT_GE(s.energy_after, -alpha_max_eps * (1 + 1e-9)) << "seed " << seed << " n " << n;
    }
  }
  EXPECT_EQ(static_cast<std::uint64_t>(saturated), pc.saturation_count());
  *sat_seen += saturated;
}

TEST(Mtdpc, PassivityPropertyRandomSignalsAndDelays) {
  int sat_seen = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    MtdpcParams<double> p;
    p.alpha_max = (seed % 2) ? 1e9 : 15.0;  // unbounded and a tight device limit
    p.xi_h = (seed % 3) * 1.5;
    Mtdpc<double, 1> pc(p);
    random_delay_property(pc, seed, p.alpha_max * p.epsilon, &sat_seen);
    EXPECT_GT(pc.dissipated_total(), 0.0) << "delay made the loop active: the PC must have acted";
  }
  EXPECT_GT(sat_seen, 0) << "the tight alpha_max cases should saturate at least once";
}

TEST(Tdpa, PassivityPropertyRandomSignalsAndDelays) {
  int sat_seen = 0;
  for (std::uint64_t seed = 100; seed < 110; ++seed) {
    TdpaParams<double> p;
    p.gain_max = (seed % 2) ? 30.0 : 3.0;  // a device limit and a very tight one
    TdpaImpedance<double, 1> pc(p);
    random_delay_property(pc, seed, p.gain_max * p.epsilon, &sat_seen);
  }
  EXPECT_GT(sat_seen, 0) << "the tight gain_max cases should saturate at least once";
}

TEST(Mtdpc, XiHZeroEqualsTdpaBitForBit) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  MtdpcParams<double> mp;
  mp.xi_h = 0.0;
  mp.alpha_max = 40.0;
  TdpaParams<double> tp;
  tp.gain_max = 40.0;
  Mtdpc<double, 3> m(mp);
  TdpaImpedance<double, 3> t(tp);
  for (int n = 0; n < 20000; ++n) {
    const V3 f(g(rng) * 5, g(rng) * 5, g(rng));
    const V3 v(g(rng) * 0.1, g(rng) * 0.1, g(rng) * 0.1);
    V3 a, b;
    PHASELEAD_EXPECT_NO_ALLOC(a = m.step(f, v));
    PHASELEAD_EXPECT_NO_ALLOC(b = t.step(f, v));
    ASSERT_EQ(a[0], b[0]);
    ASSERT_EQ(a[1], b[1]);
    ASSERT_EQ(a[2], b[2]);
    ASSERT_EQ(m.lop(), t.energy());
    ASSERT_EQ(m.last().alpha, t.last().alpha);
  }
  EXPECT_EQ(m.saturation_count(), t.saturation_count());
  EXPECT_GT(m.saturation_count(), 0u);
}

TEST(Mtdpc, EopCreditDelaysActivationAndReserveRemovesIt) {
  // A mildly active element f = -2 v: with EoP 3 N s/m the credit (3 - 2) v^2 keeps LOP >= 0;
  // with a reserve xi_r = 1.5 the net credit is negative and the PC acts.
  auto run = [](double xi_h, double xi_r) {
    MtdpcParams<double> p;
    p.xi_h = xi_h;
    p.xi_r = xi_r;
    Mtdpc<double, 1> pc(p);
    for (int n = 0; n < 2000; ++n) pc.step(V1(-2.0 * 0.1), V1(0.1));
    return pc.dissipated_total();
  };
  EXPECT_EQ(run(3.0, 0.0), 0.0);
  EXPECT_GT(run(3.0, 1.5), 0.0);
  EXPECT_GT(run(0.0, 0.0), 0.0);
}

TEST(Mtdpc, ForgettingAndBudgetAndDisable) {
  MtdpcParams<double> p;
  p.xi_h = 0.0;
  p.lop0 = 0.01;
  Mtdpc<double, 1> pc(p);
  pc.step(V1(-1.0), V1(1.0));  // generates 1e-3 J: covered by the budget
  EXPECT_EQ(pc.last().alpha, 0.0);
  EXPECT_NEAR(pc.lop(), 0.009, 1e-15);

  p.forgetting = 0.5;
  Mtdpc<double, 1> f(p);
  f.step(V1(0.0), V1(0.0));
  EXPECT_NEAR(f.lop(), 0.005, 1e-15);  // positive budget halves per step

  Mtdpc<double, 1> off(MtdpcParams<double>{});
  off.step(V1(-10.0), V1(1.0), /*enabled=*/false);
  EXPECT_EQ(off.last().alpha, 0.0);
  EXPECT_LT(off.lop(), 0.0);  // observer still runs

  MtdpcParams<double> badp;
  badp.forgetting = 1.5;
  EXPECT_THROW((Mtdpc<double, 1>{badp}), std::invalid_argument);
  badp = {};
  badp.xi_h = -1;
  EXPECT_THROW((Mtdpc<double, 1>{badp}), std::invalid_argument);
}
