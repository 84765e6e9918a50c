// The model-mediated bank member (members/model_member.hpp) and the contexts the leader station
// feeds it: the command window, the replay through a CommandHistory, the bank in the closed loop.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "alloc_counter.hpp"
#include "phaselead/compensation/command_window.hpp"
#include "phaselead/compensation/predictor_bank.hpp"
#include "phaselead/testbed/bilateral_sim.hpp"

using namespace phaselead;
using V1 = Eigen::Matrix<double, 1, 1>;

static_assert(BankMember<ModelMember<double, 1>>);
static_assert(BankMember<ModelMember<float, 3>>);
static_assert(BankMember<ModelMember<double, Eigen::Dynamic>>);

TEST(CommandWindow, ViewsTheNewestCommandsOldestFirstAcrossWraps) {
  CommandWindow w(3, 2);
  EXPECT_TRUE(w.view().utimes.empty());
  for (int i = 1; i <= 7; ++i) {
    w.push(i * 1000, Eigen::Vector2d(i, 10 * i), Eigen::Vector2d(-i, -10 * i));
    w.push(i * 1000, Eigen::Vector2d(99, 99), Eigen::Vector2d(99, 99));  // not newer: ignored
    const CommandHistory h = w.view();
    const int n = std::min(i, 3);
    ASSERT_EQ(static_cast<int>(h.utimes.size()), n);
    ASSERT_EQ(static_cast<int>(h.positions.size()), 2 * n);
    for (int k = 0; k < n; ++k) {
      const int c = i - n + 1 + k;  // the command held at view index k
      EXPECT_EQ(h.utimes[k], c * 1000) << i << " " << k;
      EXPECT_EQ(h.positions[2 * k + 1], 10.0 * c);
      EXPECT_EQ(h.velocities[2 * k], -1.0 * c);
    }
  }
  const CommandHistory h = w.view();
  const CommandHistoryView<double, 2> v(h);
  EXPECT_EQ(v.index_at(4999), -1);
  EXPECT_EQ(v.index_at(5000), 0);
  EXPECT_EQ(v.index_at(6500), 1);
  EXPECT_EQ(v.index_at(1'000'000), 2);
  EXPECT_EQ(v.position(2)[1], 70.0);
}

// Without the contexts (offline tools, the two-port source) the member is the hold.
TEST(ModelMember, WithoutContextsItHolds) {
  PredictorBankParams p;
  p.of<HoldMember>() = {HoldMemberParams{}};
  p.of<ModelMember>() = {ModelMemberParams{}};
  PredictorBank<double, 1> bank(p);
  PredictorBank<double, 1>::Predictions out(2, 1);
  for (int i = 0; i < 500; ++i) {
    const double t = i * 1e-3;
    bank.receive(V1(5.0 + std::sin(7 * t)), t);
    bank.predict(MemberQuery{t + 0.08}, out);
    ASSERT_EQ(out(1, 0), out(0, 0)) << i;
  }
  PredictorBankParams bad = p;
  bad.update_dt = 2e-3;  // the model's follower loop runs at 1 kHz
  EXPECT_THROW(PredictorBank<double> b(bad), std::invalid_argument);
}

namespace {

BilateralSimConfig loop_config(CompensatorPredictor predictor) {
  BilateralSimConfig c;
  c.duration_s = 12.0;
  c.leader_to_follower.profile = c.follower_to_leader.profile = DelayProfile::triangular;
  c.leader_station.mode = c.follower_station.mode = CompensatorMode::one_port;
  c.leader_station.predictor = predictor;
  c.leader_station.switch_on_s = 2.0;
  return c;
}

// The leader's adaptive bank: the given members, plus the model member on the session's model.
BilateralSimConfig bank_config(AdaptiveParams a) {
  BilateralSimConfig c = loop_config(CompensatorPredictor::adaptive);
  a.bank.of<ModelMember>() = {ModelMemberParams{"model", c.leader_station.model}};
  c.leader_station.adaptive = a;
  return c;
}

}  // namespace

// The contexts carry exactly what the model predictor's own compensator sees: a bank of the
// model member alone (weight 1) reflects bit for bit the force the model predictor does, at any
// phase lead of the bank's output (it does not apply to the model).
TEST(ModelMember, InTheLeadersBankItIsTheModelPredictor) {
  for (const double xi : {1.0, 1.2}) {
    AdaptiveParams alone;
    alone.xi = xi;
    BilateralSim<double, 1> a(loop_config(CompensatorPredictor::model));
    BilateralSim<double, 1> b(bank_config(alone));
    int differ = 0, modelled = 0;
    while (!a.done()) {
      const auto& sa = a.step();
      const auto& sb = b.step();
      if (sa.f_compensated != sb.f_compensated || sa.f_applied != sb.f_applied) ++differ;
      if (sa.f_compensated != sa.f_received) ++modelled;
    }
    EXPECT_EQ(differ, 0) << "xi " << xi;
    EXPECT_GT(modelled, 3000) << "the model predicted, not only held";
    EXPECT_TRUE(b.leader_station().adaptive()->bank().members<ModelMember>()[0].model().environment().has_model());
  }
}

// In the shipped bank it carries the contact: the mixture's force error against the current
// environment force is well below the received (held) force's, and the model member leads the
// mixture most of the time in contact.
TEST(ModelMember, TheBankWithItPredictsTheContactFarBetterThanHold) {
  BilateralSim<double, 1> sim(bank_config(AdaptiveParams::defaults(1e-3)));
  const auto& bank = sim.leader_station().adaptive()->bank();
  const int model = bank.size() - 1;
  ASSERT_EQ(bank.name(model), "model");
  double e_mix = 0, e_hold = 0;
  int contact = 0, led = 0;
  while (!sim.done()) {
    const auto& s = sim.step();
    if (s.t < 4.0) continue;
    e_mix += std::pow(s.f_compensated - s.f_env, 2);
    e_hold += std::pow(s.f_received - s.f_env, 2);
    if (s.f_env > 1.0) {
      ++contact;
      if (sim.leader_station().adaptive()->leader(0) == model) ++led;
    }
  }
  ASSERT_GT(contact, 1000);
  EXPECT_LT(std::sqrt(e_mix / e_hold), 0.5);
  EXPECT_GT(led, contact / 2);
}

TEST(ModelMember, TheBilateralSimulatorWithItInTheBankDoesNotAllocatePerTick) {
  BilateralSimConfig c = bank_config(AdaptiveParams::defaults(1e-3));
  c.duration_s = 4.0;
  BilateralSim<double, 1> sim(c);
  while (!sim.done()) PHASELEAD_EXPECT_NO_ALLOC(sim.step());
  EXPECT_TRUE(sim.leader_station().adaptive()->bank().members<ModelMember>()[0].modelled());
}
