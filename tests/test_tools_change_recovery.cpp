// The environment-change recovery metric (src/simulate/change_recovery.hpp) on constructed error
// series, and on the shipped changing-wall scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "config/scenario.hpp"
#include "simulate/change_recovery.hpp"
#include "simulate/runner.hpp"
#include "simulate/system.hpp"

using namespace phaselead;
using namespace phaselead::tools;
using namespace phaselead::tools::simulate;

namespace {

// 10 s at 1 kHz, the change at 6 s: contact (f_env = 5 N) from `contact_s` on, the prediction
// error a 0.2 N square wave of period 40 ms, plus `burst` N for burst_s from the first contact at
// or after the change.
ChangeRecoveryResult run(double contact_s, double burst, double burst_s, bool on_before = true) {
  ChangeRecovery r(ChangeRecoveryParams{6.0, 1e-3});
  for (int i = 0; i <= 10000; ++i) {
    const double t = i * 1e-3;
    const double f_env = t >= contact_s ? 5.0 : 0.0;
    double e = (i / 20) % 2 ? 0.2 : -0.2;
    const double felt = std::max(contact_s, 6.0);  // the first contact at or after the change
    if (t >= felt && t < felt + burst_s) e += burst;
    r.add(t, f_env, f_env + e, on_before || t >= 6.0);
  }
  return r.result();
}

}  // namespace

TEST(ChangeRecovery, MeasuresTheTimeUntilTheErrorIsBackWithinTwiceItsSteadyLevel) {
  const ChangeRecoveryResult calm = run(0.0, 0.0, 0.0);
  EXPECT_NEAR(calm.steady_n, 0.2, 1e-9);
  EXPECT_EQ(calm.recovery_s, 0.0) << "no excursion: recovered at once";
  EXPECT_EQ(calm.felt_after_s, 0.0) << "in contact at the change";
  const ChangeRecoveryResult burst = run(0.0, 3.0, 0.3);
  // the 0.1 s window RMS leaves 2 x 0.2 N with the burst and returns ~0.1 s after it ends
  EXPECT_NEAR(burst.recovery_s, 0.3 + 0.1, 0.02);
  EXPECT_GT(burst.peak_rms_n, 2.5);
  // in free space at the change: the clock starts at the first contact (7.5 s)
  const ChangeRecoveryResult late = run(7.5, 3.0, 0.3);
  EXPECT_NEAR(late.felt_after_s, 1.5, 1e-9);
  EXPECT_NEAR(late.recovery_s, 0.4, 0.02);
  EXPECT_TRUE(std::isnan(run(0.0, 3.0, 100.0).recovery_s)) << "never back within: not recovered";
  EXPECT_TRUE(std::isnan(run(0.0, 3.0, 0.3, false).steady_n)) << "no steady level with the compensator off before";
}

// The shipped scenario: the model predictor is back within 2x in well under a second; the same
// run with the "change" leaving the wall as it was reads (almost) no recovery at all.
TEST(ChangeRecovery, TheShippedChangingWallScenarioRecovers) {
  const std::string f = std::string(PHASELEAD_SOURCE_DIR) + "/scenarios/task_wall_moves_one_port.toml";
  const Scenario s = load_scenario(f, {"analysis.paired_baseline=false", "analysis.oracle=false"});
  ASSERT_TRUE(bilateral_system(s).wall.changes());
  const nlohmann::json moved = run_scenario(s)["results"]["environment_change"];
  ASSERT_TRUE(moved["recovered"].get<bool>());
  EXPECT_LT(moved["recovery_s"].get<double>(), 1.0);
  EXPECT_GT(moved["peak_window_rms_N"].get<double>(), 2 * moved["steady_level_N"].get<double>())
      << "the move shows in the prediction error";
  const Scenario same = load_scenario(f, {"analysis.paired_baseline=false", "analysis.oracle=false",
                                          "environment.changed_position=0.22", "environment.changed_stiffness=400"});
  const nlohmann::json unchanged = run_scenario(same)["results"]["environment_change"];
  EXPECT_LT(unchanged["recovery_s"].get<double>(), 0.1);
}
