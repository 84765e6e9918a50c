// The model-mediated predictor's parts: the contact identifier, the follower-loop model, the
// command history, and the predictor in the closed loop with M-TDPC after it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "phaselead/compensation/model_mediated_compensator.hpp"
#include "phaselead/testbed/bilateral_sim.hpp"

using namespace phaselead;
using V1 = Eigen::Matrix<double, 1, 1>;

namespace {

// A wall whose parameters switch from `before` to `after` at `switch_s` of the clock `*t`.
struct SwitchingWall {
  ViscoelasticWall<double, 1> before, after;
  double switch_s = 1e9;
  const double* t = nullptr;
  [[nodiscard]] const ViscoelasticWall<double, 1>& now() const noexcept { return *t < switch_s ? before : after; }
  [[nodiscard]] V1 force(const V1& x, const V1& v) const noexcept { return now().force(x, v); }
};

struct FollowerTrace {
  std::vector<FollowerForce> sent;     // the follower's message per tick
  std::vector<double> cmd_x, cmd_v;    // the command it tracked per tick
  std::vector<double> true_force;      // the wall's push-back at the reading (noise-free)
};

// The follower side (its station on the HD^2 preset) tracking x_cmd(t) delivered without delay,
// against a wall that may switch; `noise` is the force sensor's.
template <class Command>
FollowerTrace run_follower(WallParams a, WallParams b, double switch_s, double duration, Command cmd,
                           double noise = 0.05) {
  double t = 0.0;
  SimDeviceParams dev = quanser_hd2_defaults();
  dev.force_noise_std = noise;
  SwitchingWall wall{ViscoelasticWall<double, 1>(a), ViscoelasticWall<double, 1>(b), switch_s, &t};
  FollowerSide<SimulatedDevice<double, 1>, SwitchingWall> side(SimulatedDevice<double, 1>(dev), wall, FollowerStationParams{});
  FollowerTrace out;
  const int n = static_cast<int>(std::lround(duration / 1e-3));
  for (int i = 0; i <= n; ++i) {
    t = i * 1e-3;
    LeaderState s;
    s.utime = to_utime(t);
    s.tick = i;
    s.num_dof = 1;
    const auto [x, v] = cmd(t);
    s.position[0] = x;
    s.velocity[0] = v;
    const auto& k = side.tick(t, [&](auto& station) noexcept { station.on_leader_state(s, t); });
    out.sent.push_back(k.force_msg);
    out.cmd_x.push_back(k.target_position[0]);
    out.cmd_v.push_back(k.target_velocity[0]);
    out.true_force.push_back(-side.device().external_force()[0]);
  }
  return out;
}

std::pair<double, double> pressing(double t) {  // 1 Hz, 0.23 .. 0.27 m: always beyond a wall at 0.22
  const double w = 2 * M_PI * 1.0;
  return {0.25 + 0.02 * std::sin(w * t), 0.02 * w * std::cos(w * t)};
}

V1 v1(double x) { return V1(x); }


// Feeds the identifier the follower's reported (position, velocity, force) of every message.
void identify_from_messages(EnvironmentIdentifier<double, 1>& id, const std::vector<FollowerForce>& sent) {
  for (const auto& m : sent) id.add(v1(m.position[0]), v1(m.velocity[0]), v1(m.force[0]));
}
}  // namespace

TEST(EnvironmentIdentifier, RecoversTheWallFromNoiselessSamples) {
  const WallParams w{0.22, 400.0, 5.0};
  const ViscoelasticWall<double, 1> wall(w);
  EnvironmentIdentifier<double, 1> id;
  for (int i = 0; i < 3000; ++i) {
    const double t = i * 1e-3, x = 0.24 + 0.015 * std::sin(2 * M_PI * 0.7 * t);
    const double v = 0.015 * 2 * M_PI * 0.7 * std::cos(2 * M_PI * 0.7 * t);
    id.add(v1(x), v1(v), v1(wall.magnitude(v1(x), v1(v))));
  }
  ASSERT_TRUE(id.has_model());
  EXPECT_NEAR(id.estimate(0).stiffness, 400.0, 0.4);
  EXPECT_NEAR(id.estimate(0).damping, 5.0, 0.05);
  EXPECT_NEAR(id.estimate(0).position, 0.22, 1e-5);
}

TEST(EnvironmentIdentifier, RecoversTheWallFromTheSimulatedFollowersNoisySamples) {
  const WallParams w{0.22, 400.0, 5.0};
  const auto tr = run_follower(w, w, 1e9, 4.0, pressing);
  EnvironmentIdentifier<double, 1> id;
  identify_from_messages(id, tr.sent);
  ASSERT_TRUE(id.has_model());
  EXPECT_NEAR(id.estimate(0).stiffness, 400.0, 20.0);
  EXPECT_NEAR(id.estimate(0).damping, 5.0, 2.0);
  EXPECT_NEAR(id.estimate(0).position, 0.22, 1e-3);
}

// After the wall moves 2 cm or stiffens 2.5x, the prediction error (the model at each sample's
// state against the noise-free wall force) over [0.5, 1] s after the change is within twice the
// steady error (the larger of the old wall's, before, and the new wall's, 2-3 s after).
TEST(EnvironmentIdentifier, ReidentifiesAMovedOrStiffenedWallWithinHalfASecond) {
  const WallParams a{0.22, 400.0, 5.0};
  for (const WallParams b : {WallParams{0.24, 400.0, 5.0}, WallParams{0.20, 400.0, 5.0}, WallParams{0.22, 1000.0, 5.0}}) {
    const double t_switch = 3.0;
    const auto tr = run_follower(a, b, t_switch, t_switch + 3.0, pressing);
    EnvironmentIdentifier<double, 1> id;
    double sum[3] = {0, 0, 0};
    int count[3] = {0, 0, 0};
    for (std::size_t i = 0; i < tr.sent.size(); ++i) {
      const auto& m = tr.sent[i];
      const double t = i * 1e-3, e = id.force(v1(m.position[0]), v1(m.velocity[0]))[0] - tr.true_force[i];
      const int w = t >= 2.0 && t < t_switch ? 0 : t >= t_switch + 0.5 && t < t_switch + 1.0 ? 1 : t >= t_switch + 2.0 ? 2 : -1;
      if (w >= 0) { sum[w] += e * e; ++count[w]; }
      id.add(v1(m.position[0]), v1(m.velocity[0]), v1(m.force[0]));
    }
    double rms[3];
    for (int w = 0; w < 3; ++w) rms[w] = std::sqrt(sum[w] / count[w]);
    const std::string wall = std::to_string(b.position) + " m, " + std::to_string(b.stiffness) + " N/m";
    EXPECT_LT(rms[1], 2.0 * std::max(rms[0], rms[2])) << wall << ": steady before " << rms[0] << " N, after " << rms[2];
    EXPECT_LT(std::max(rms[0], rms[2]), 0.5) << wall << ": steady prediction error [N]";
    EXPECT_NEAR(id.estimate(0).position, b.position, 1.5e-3) << wall;
    EXPECT_NEAR(id.estimate(0).stiffness, b.stiffness, 0.1 * b.stiffness) << wall;
  }
}

TEST(EnvironmentIdentifier, FreeSpaceHasNoModelAndPredictsZero) {
  const WallParams w{0.22, 400.0, 5.0};
  const auto tr = run_follower(w, w, 1e9, 3.0, [](double t) {
    return std::pair{0.10 + 0.08 * std::sin(2 * M_PI * 0.8 * t), 0.08 * 2 * M_PI * 0.8 * std::cos(2 * M_PI * 0.8 * t)};
  });
  EnvironmentIdentifier<double, 1> id;
  identify_from_messages(id, tr.sent);
  EXPECT_FALSE(id.has_model());
  EXPECT_EQ(id.force(v1(0.30), v1(0.5))[0], 0.0);
  EXPECT_EQ(id.contact_samples(0), 0.0);
}

// A sensor ten times noisier (0.5 N): the pulls it reads raise the contact threshold to about
// six sigma, so free space stays free space and the wall is still found.
TEST(EnvironmentIdentifier, ANoisierSensorRaisesTheContactThreshold) {
  const WallParams w{0.22, 400.0, 5.0};
  const auto free = run_follower(w, w, 1e9, 3.0, [](double t) { return std::pair{0.15 + 0.03 * std::sin(5.0 * t), 0.15 * std::cos(5.0 * t)}; }, 0.5);
  EnvironmentIdentifier<double, 1> id;
  identify_from_messages(id, free.sent);
  EXPECT_FALSE(id.has_model());
  EXPECT_NEAR(id.contact_threshold(0), 3.0, 0.5);
  const auto press = run_follower(w, w, 1e9, 4.0, pressing, 0.5);
  identify_from_messages(id, press.sent);
  ASSERT_TRUE(id.has_model());
  EXPECT_NEAR(id.estimate(0).stiffness, 400.0, 40.0);
  EXPECT_NEAR(id.estimate(0).position, 0.22, 2e-3);
}

TEST(EnvironmentIdentifier, NeverPredictsAPull) {
  const WallParams w{0.22, 400.0, 5.0};
  const auto tr = run_follower(w, w, 1e9, 3.0, pressing);
  EnvironmentIdentifier<double, 1> id;
  identify_from_messages(id, tr.sent);
  ASSERT_TRUE(id.has_model());
  for (double x = 0.0; x <= 0.4; x += 0.005)
    for (double v = -3.0; v <= 3.0; v += 0.05) ASSERT_GE(id.force(v1(x), v1(v))[0], 0.0) << x << " " << v;
}

// A force that falls as the follower presses deeper is no wall (k < 0): no model is published.
TEST(EnvironmentIdentifier, RejectsAnUnphysicalFit) {
  EnvironmentIdentifier<double, 1> id;
  for (int i = 0; i < 2000; ++i) {
    const double x = 0.24 + 0.01 * std::sin(i * 1e-3 * 6.0);
    id.add(v1(x), v1(0.0), v1(20.0 - 400.0 * (x - 0.23)));
  }
  EXPECT_FALSE(id.has_model());
}

// A wall pressed at one depth only cannot tell k from x_w: no model until the depth varies.
TEST(EnvironmentIdentifier, OneDepthIsNotEnoughToPublish) {
  EnvironmentIdentifier<double, 1> id;
  for (int i = 0; i < 2000; ++i) id.add(v1(0.23), v1(0.0), v1(4.0));
  EXPECT_FALSE(id.has_model());
}

// A model the follower's free-space samples contradict (the wall went away) is dropped.
TEST(EnvironmentIdentifier, DropsAModelFreeSpaceRefutes) {
  const WallParams w{0.22, 400.0, 5.0};
  const auto tr = run_follower(w, WallParams{0.5, 400.0, 5.0}, 2.0, 3.0, pressing);
  EnvironmentIdentifier<double, 1> id;
  bool had = false;
  for (std::size_t i = 0; i < tr.sent.size(); ++i) {
    const auto& m = tr.sent[i];
    id.add(v1(m.position[0]), v1(m.velocity[0]), v1(m.force[0]));
    if (i == 1999) had = id.has_model();
  }
  EXPECT_TRUE(had);
  EXPECT_FALSE(id.has_model());
}

TEST(LeaderCommandHistory, FindsTheNewestCommandAtOrBeforeATime) {
  LeaderCommandHistory<double, 1> h(3);  // rounded up to 4
  EXPECT_EQ(h.index_at(5), -1);
  for (int i = 1; i <= 6; ++i) h.push(i * 1000, v1(i), v1(-i));
  h.push(6000, v1(99), v1(99));  // not newer: ignored
  EXPECT_EQ(h.size(), 4);
  EXPECT_EQ(h.time(0), 3000);
  EXPECT_EQ(h.index_at(2999), -1);
  EXPECT_EQ(h.index_at(3000), 0);
  EXPECT_EQ(h.index_at(4500), 1);
  EXPECT_EQ(h.index_at(1'000'000), 3);
  EXPECT_EQ(h.position(3)[0], 6.0);
  EXPECT_EQ(h.velocity(1)[0], -4.0);
}

// With the true wall, the loop model run 100 ticks forward from a follower reading under the
// commands the follower used lands on the simulated follower's reading.
TEST(FollowerLoopModel, PredictsTheSimulatedFollowerWithTrueParameters) {
  for (const WallParams w : {WallParams{0.22, 400.0, 5.0}, WallParams{0.22, 2000.0, 5.0}}) {
    const auto tr = run_follower(w, w, 1e9, 4.0, [](double t) {  // in and out of contact
      const double om = 2 * M_PI * 0.7;
      return std::pair{0.22 + 0.04 * std::sin(om * t), 0.04 * om * std::cos(om * t)};
    }, 0.0);
    const ContactEstimate truth{w.stiffness, w.damping, w.position, true};
    const auto contact = [&](const V1& x, const V1& v) noexcept { return V1(truth.force(x[0], v[0])); };
    FollowerLoopModel<double, 1> model;
    double max_dx = 0, max_df = 0, max_f = 0;
    for (std::size_t s = 1000; s + 100 < tr.sent.size(); s += 37) {
      const auto& m = tr.sent[s];
      model.start(v1(m.position[0]), v1(m.velocity[0]), v1(m.force[0]));
      for (std::size_t j = s; j < s + 100; ++j) model.step(v1(tr.cmd_x[j]), v1(tr.cmd_v[j]), contact);
      max_dx = std::max(max_dx, std::abs(model.position()[0] - tr.sent[s + 100].position[0]));
      max_df = std::max(max_df, std::abs(model.force()[0] - tr.true_force[s + 100]));
      max_f = std::max(max_f, tr.true_force[s + 100]);
    }
    EXPECT_GT(max_f, 10.0) << "the samples reach into the wall";
    EXPECT_LT(max_dx, 0.25e-3) << w.stiffness << " N/m: position error [m] after 100 ticks";
    EXPECT_LT(max_df, 0.05 + 0.02 * max_f) << w.stiffness << " N/m: force error [N] after 100 ticks";
  }
}

TEST(ModelMediatedPredictor, WithoutAModelOrATrackedStateItIsTheSampleItself) {
  ModelMediatedPredictor<double, 1> p(ModelMediatedParams{});
  LeaderCommandHistory<double, 1> h(64);
  V1 out;
  p.predict(0.1, h, out);
  EXPECT_EQ(out[0], 0.0);
  p.receive(v1(0.07), 0.05, {v1(0.1), v1(0.0), 40'000});
  p.predict(0.11, h, out);
  EXPECT_EQ(out[0], 0.07);
}

TEST(ModelMediatedCompensator, DoesNotAllocatePerTick) {
  ModelMediatedCompensator<double, 1> c(ModelMediatedParams{});
  const ViscoelasticWall<double, 1> wall{};
  V1 out;
  for (int i = 0; i < 3000; ++i) {
    const double t = i * 1e-3;
    const auto [x, v] = pressing(t);
    PHASELEAD_EXPECT_NO_ALLOC(c.record(to_utime(t), v1(x), v1(v)));
    if (i >= 80) {
      const double ts = t - 0.08;
      const auto [xf, vf] = pressing(ts - 0.06);
      PHASELEAD_EXPECT_NO_ALLOC(c.receive(V1(wall.magnitude(v1(xf), v1(vf))), ts, {v1(xf), v1(vf), to_utime(ts - 0.06)}));
    }
    PHASELEAD_EXPECT_NO_ALLOC(c.output(t, out));
  }
  EXPECT_TRUE(c.predictor().environment().has_model());
}

namespace {

struct LoopCheck {
  int violations = 0;    // unsaturated ticks whose observed energy after M-TDPC is below -alpha_max eps
  int saturated = 0;
  double min_energy = 0, max_abs_x = 0, max_abs_f = 0;
  bool finite = true, had_model = false;
};

// The bilateral loop of BilateralSim, but against a wall that may switch at `switch_s`; 60 ms
// each way; the model predictor on from 2 s. Every tick's M-TDPC observer is checked.
LoopCheck run_loop(BilateralSimConfig c, const WallParams& after, double switch_s) {
  double t = 0.0;
  auto leader = make_leader_side<double, 1>(c, V1(1.0));
  SwitchingWall wall{ViscoelasticWall<double, 1>(c.wall), ViscoelasticWall<double, 1>(after), switch_s, &t};
  FollowerSide<SimulatedDevice<double, 1>, SwitchingWall> follower(SimulatedDevice<double, 1>(c.follower), wall,
                                                                   c.follower_station);
  SimulatedChannel<LeaderState> l2f(c.leader_to_follower, 2048);
  SimulatedChannel<FollowerForce> f2l(c.follower_to_leader, 2048);
  const double floor = -c.leader_station.mtdpc.alpha_max * c.leader_station.mtdpc.epsilon * (1 + 1e-9);
  LoopCheck r;
  const int n = static_cast<int>(std::lround(c.duration_s / c.dt));
  for (int i = 0; i <= n; ++i) {
    t = i * c.dt;
    const double now = t + 1e-9;
    const auto& fk = follower.tick(t, [&](auto& fs) noexcept {
      l2f.deliver(now, [&](const LeaderState& m, double) { fs.on_leader_state(m, t); });
    });
    const auto& lk = leader.tick(t, [&](auto& ls) noexcept {
      f2l.deliver(now, [&](const FollowerForce& m, double) { ls.on_follower_force(m, t); });
    });
    l2f.send(lk.state, t);
    f2l.send(fk.force_msg, t);
    if (lk.pc.saturated) ++r.saturated;
    else if (lk.pc.energy_after < floor) ++r.violations;
    r.min_energy = std::min(r.min_energy, lk.pc.energy_after);
    r.max_abs_x = std::max({r.max_abs_x, std::abs(leader.device().true_position()[0]),
                            std::abs(follower.device().true_position()[0])});
    r.max_abs_f = std::max(r.max_abs_f, std::abs(lk.feedback[0]));
    r.finite = r.finite && lk.feedback.allFinite() && follower.device().true_position().allFinite();
    r.had_model = r.had_model || leader.station().model()->predictor().environment().has_model();
  }
  return r;
}

BilateralSimConfig model_loop_config(double stiffness) {
  BilateralSimConfig c;
  c.duration_s = 10.0;
  c.wall.stiffness = stiffness;
  c.leader_station.mode = c.follower_station.mode = CompensatorMode::one_port;
  c.leader_station.predictor = CompensatorPredictor::model;
  c.leader_station.switch_on_s = 2.0;
  return c;
}

}  // namespace

// M-TDPC stays after the model: on a 2000 N/m wall, after that wall moves 2 cm closer, and with
// every parameter of the follower-loop model off by 2x, the stabilised loop's observed energy
// never goes below the observer's floor at an unsaturated tick, and the loop stays bounded.
TEST(ModelMediatedPredictor, MtdpcKeepsTheLoopPassiveBehindIt) {
  const WallParams stiff{0.22, 2000.0, 5.0}, moved{0.20, 2000.0, 5.0};
  BilateralSimConfig wrong = model_loop_config(2000.0);
  auto& f = wrong.leader_station.model.follower;
  f.kp *= 0.5;
  f.kd *= 0.5;
  f.mass *= 2.0;
  f.viscous *= 2.0;
  f.force_max *= 2.0;
  struct Case {
    const char* name;
    BilateralSimConfig c;
    WallParams after;
    double switch_s;
  };
  for (const Case& k : {Case{"2000 N/m", model_loop_config(2000.0), stiff, 1e9},
                        Case{"wall moved 2 cm at 6 s", model_loop_config(2000.0), moved, 6.0},
                        Case{"model off by 2x", wrong, stiff, 1e9}}) {
    const LoopCheck r = run_loop(k.c, k.after, k.switch_s);
    EXPECT_TRUE(r.had_model) << k.name;
    EXPECT_EQ(r.violations, 0) << k.name << ": min observed energy " << r.min_energy << " J";
    EXPECT_TRUE(r.finite) << k.name;
    EXPECT_LT(r.max_abs_x, 0.5) << k.name;
    EXPECT_LT(r.max_abs_f, 200.0) << k.name;
  }
}

TEST(ModelMediatedPredictor, TheBilateralSimulatorWithItDoesNotAllocatePerTick) {
  BilateralSimConfig c = model_loop_config(400.0);
  c.duration_s = 4.0;
  c.leader_to_follower.profile = c.follower_to_leader.profile = DelayProfile::triangular;
  BilateralSim<double, 1> sim(c);
  while (!sim.done()) PHASELEAD_EXPECT_NO_ALLOC(sim.step());
  ASSERT_NE(sim.leader_station().model(), nullptr);
  EXPECT_TRUE(sim.leader_station().model()->predictor().environment().has_model());
}
