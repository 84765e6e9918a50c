// Devices, operator and environment against hand-computed cases.
#include <gtest/gtest.h>

#include <initializer_list>
#include <limits>

#include "alloc_counter.hpp"
#include "phaselead/devices/human_operator.hpp"
#include "phaselead/devices/simulated_device.hpp"
#include "phaselead/devices/viscoelastic_wall.hpp"

using namespace phaselead;
using V1 = Eigen::Matrix<double, 1, 1>;
using V3 = Eigen::Matrix<double, 3, 1>;

static_assert(HapticDevice<SimulatedDevice<double, 1>>);
static_assert(HapticDevice<SimulatedDevice<double, 3>>);
static_assert(HapticDevice<SimulatedDevice<float, 1>>);

TEST(Wall, Eq18HandComputed) {
  ViscoelasticWall<double, 1> w;
  double m = -1;
  PHASELEAD_EXPECT_NO_ALLOC(m = w.magnitude(V1(0.10), V1(0.5)));
  EXPECT_EQ(m, 0.0);                                        // free space
  EXPECT_EQ(w.magnitude(V1(0.2199), V1(1.0)), 0.0);
  EXPECT_NEAR(w.magnitude(V1(0.23), V1(0.0)), 4.0, 1e-12);  // 400 * 0.01
  EXPECT_NEAR(w.magnitude(V1(0.23), V1(0.2)), 5.0, 1e-12);  // + 5 * 0.2
  EXPECT_EQ(w.magnitude(V1(0.23), V1(-1.0)), 0.0);          // 4 - 5 < 0: never pulls
  EXPECT_NEAR(w.force(V1(0.25), V1(0.0))[0], -12.0, 1e-12);  // pushes back (toward home)
  // 3-DOF along a diagonal axis
  ViscoelasticWall<double, 3> w3({}, V3(1, 1, 0));
  const V3 x = V3(1, 1, 0).normalized() * 0.24;
  EXPECT_NEAR(w3.magnitude(x, V3::Zero()), 8.0, 1e-12);
  EXPECT_NEAR(w3.force(x, V3::Zero()).norm(), 8.0, 1e-12);
}

// An environment that changes during the run: the wall moves 2 cm closer and stiffens at 1 s.
TEST(Wall, ChangesOnceAtItsTime) {
  WallParams p;
  p.change_at_s = 1.0;
  p.changed_position = 0.20;
  p.changed_stiffness = 800.0;
  ViscoelasticWall<double, 1> w(p);
  PHASELEAD_EXPECT_NO_ALLOC(w.advance(0.999));
  EXPECT_FALSE(w.changed());
  EXPECT_EQ(w.magnitude(V1(0.21), V1(0.0)), 0.0);
  EXPECT_NEAR(w.magnitude(V1(0.23), V1(0.2)), 5.0, 1e-12);
  PHASELEAD_EXPECT_NO_ALLOC(w.advance(1.0));
  EXPECT_TRUE(w.changed());
  EXPECT_NEAR(w.magnitude(V1(0.21), V1(0.0)), 8.0, 1e-12);  // 800 * 0.01
  EXPECT_NEAR(w.magnitude(V1(0.23), V1(0.2)), 25.0, 1e-12);  // 800 * 0.03 + 5 * 0.2 (damping unchanged)
  w.advance(0.5);  // once changed, it stays changed
  EXPECT_DOUBLE_EQ(w.current().position, 0.20);
  EXPECT_DOUBLE_EQ(w.params().position, 0.22);
  for (auto bad : std::initializer_list<void (*)(WallParams&)>{[](WallParams& q) { q.change_at_s = -1.0; }, [](WallParams& q) { q.changed_stiffness = -5.0; },
                   [](WallParams& q) { q.changed_damping = std::numeric_limits<double>::infinity(); },
                   [](WallParams& q) { q.changed_position = std::numeric_limits<double>::infinity(); }}) {
    WallParams q = p;
    bad(q);
    EXPECT_THROW(q.validate(), std::invalid_argument);
  }
  EXPECT_FALSE(WallParams{}.changes());
}

TEST(Operator, ArmImpedanceHandComputed) {
  HumanOperatorParams p;
  p.intention.seed = 3;
  HumanOperator<double, 1> op(p);
  PHASELEAD_EXPECT_NO_ALLOC(op.update(0.0));
  // at t = 0 the intention is at home at rest: F = 150 (0 - x) + 10 (0 - v)
  EXPECT_NEAR(op.force(V1(0.01), V1(0.1))[0], -1.5 - 1.0, 1e-12);
  // later: F = K (xd - x) + B (vd - v)
  op.update(0.3);
  const auto s = op.intention();
  V1 f;
  PHASELEAD_EXPECT_NO_ALLOC(f = op.force(V1(0.05), V1(0.2)));
  EXPECT_NEAR(f[0], 150.0 * (s.position - 0.05) + 10.0 * (s.velocity - 0.2), 1e-12);
  EXPECT_GT(s.velocity, 0.0);  // first move goes out toward the target
  // intention's targets lie beyond the wall
  double xmax = 0;
  for (double t = 0; t < 20; t += 1e-3) {
    op.update(t);
    xmax = std::max(xmax, op.intention().position);
  }
  EXPECT_GT(xmax, 0.22);
  EXPECT_LE(xmax, 0.30 + 1e-12);
  HumanOperatorParams bad;
  bad.eop = 12.0;  // above the arm damping
  EXPECT_THROW((HumanOperator<double, 1>{bad}), std::invalid_argument);
}

TEST(SimulatedDevice, FreeMassHandComputed) {
  SimDeviceParams p;
  p.mass = 2.0;
  p.viscous = 0.0;
  p.encoder_resolution = 0.0;
  p.velocity_cutoff_hz = 0.0;
  p.substeps = 10;
  SimulatedDevice<double, 1> d(p);
  PHASELEAD_EXPECT_NO_ALLOC(d.write(V1(4.0)));  // a = 2 m/s^2
  for (int n = 0; n < 1000; ++n) PHASELEAD_EXPECT_NO_ALLOC(d.advance());
  // semi-implicit Euler over 10000 substeps of h = 1e-4: v = a t exactly,
  // x = a h^2 N(N+1)/2 = 2 * 1e-8 * 10000 * 10001 / 2
  EXPECT_NEAR(d.true_velocity()[0], 2.0, 1e-9);
  EXPECT_NEAR(d.true_position()[0], 1.0001, 1e-9);
  const auto& r = d.read();
  EXPECT_NEAR(r.time_s, 1.0, 1e-9);
  EXPECT_NEAR(r.position[0], 1.0001, 1e-9);
}

TEST(SimulatedDevice, FrictionSaturationQuantisationFilterNoise) {
  SimDeviceParams p;
  p.mass = 1.0;
  p.viscous = 4.0;
  p.force_max = 2.0;
  p.encoder_resolution = 1e-3;
  p.velocity_cutoff_hz = 20.0;
  p.force_sensor = true;
  p.force_noise_std = 0.1;
  SimulatedDevice<double, 1> d(p);
  d.write(V1(100.0));  // saturates to 2 N
  EXPECT_EQ(d.command()[0], 2.0);
  EXPECT_EQ(d.counters().saturated_writes, 1u);
  d.write(V1(std::nan("")));
  EXPECT_EQ(d.command()[0], 0.0);
  EXPECT_EQ(d.counters().rejected_writes, 1u);
  d.write(V1(2.0));
  for (int n = 0; n < 5000; ++n) {
    d.advance();
    PHASELEAD_EXPECT_NO_ALLOC(d.read());
  }
  EXPECT_NEAR(d.true_velocity()[0], 0.5, 1e-6);  // terminal velocity F / b
  const auto& r = d.last_reading();
  EXPECT_NEAR(r.velocity[0], 0.5, 0.1);           // filtered difference of a coarse 1 mm encoder
  const double q = r.position[0] / 1e-3;
  EXPECT_NEAR(q, std::round(q), 1e-9);             // quantised to counts
  EXPECT_NE(r.force[0], 0.0);                      // noise only (no external force)
  EXPECT_LT(std::abs(r.force[0]), 1.0);
  // same seed, same noise
  SimulatedDevice<double, 1> a(p), b(p);
  a.advance();
  b.advance();
  EXPECT_EQ(a.read().force[0], b.read().force[0]);
}

TEST(SimulatedDevice, ExternalForceEvaluatedPerSubstepAnd3Dof) {
  // mass-spring from the external callback: x'' = -k/m x; period 2 pi sqrt(m/k)
  SimDeviceParams p;
  p.mass = 1.0;
  p.viscous = 0.0;
  p.encoder_resolution = 0.0;
  p.home = 0.1;
  SimulatedDevice<double, 3> d(p);
  const double k = 100.0;  // omega = 10 rad/s
  auto spring = [k](const V3& x, const V3&) { return (-k * x).eval(); };
  const int n = static_cast<int>(std::round(2 * M_PI / 10.0 / 1e-3));
  for (int i = 0; i < n; ++i) PHASELEAD_EXPECT_NO_ALLOC(d.advance(spring));
  EXPECT_NEAR(d.true_position()[0], 0.1, 2e-3);  // back after one period
  EXPECT_NEAR(d.true_position()[2], 0.1, 2e-3);
  // attached mass halves the acceleration
  SimDeviceParams np;
  np.viscous = 0.0;
  SimulatedDevice<double, 1> e{np}, e2{np};
  e.write(V1(1.0));
  e2.write(V1(1.0));
  e.advance();
  e2.advance([](const V1&, const V1&) { return V1::Zero().eval(); }, 1.0);
  EXPECT_NEAR(e2.true_velocity()[0] * 2.0, e.true_velocity()[0], 1e-12);
}
