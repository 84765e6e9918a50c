// One name table per enum (phaselead/detail/enum_names.hpp): every value round-trips through its
// name, the old aliases are gone, and an unknown name's error lists the accepted ones.
#include <gtest/gtest.h>

#include <stdexcept>

#include "expect_throw_message.hpp"
#include "phaselead/core/gain_sequence.hpp"
#include "phaselead/rt/realtime_policy.hpp"
#include "phaselead/stations/compensator_mode.hpp"

using namespace phaselead;

TEST(EnumNames, EveryValueRoundTripsThroughItsName) {
  for (const auto& e : kGainUpdateNames) EXPECT_EQ(gain_update_from_string(to_string(e.value)), e.value);
  for (const auto& e : kCompensatorModeNames) EXPECT_EQ(compensator_mode_from_string(to_string(e.value)), e.value);
  for (const auto& e : kCompensatorPredictorNames)
    EXPECT_EQ(compensator_predictor_from_string(to_string(e.value)), e.value);
  EXPECT_THROW(compensator_predictor_from_string("kalman"), std::invalid_argument);
  for (const auto& e : kRealtimePolicyNames) EXPECT_EQ(parse_realtime_policy(to_string(e.value)), e.value);
  EXPECT_STREQ(to_string(GainUpdate::kPeriodicTable), "table");
  EXPECT_STREQ(to_string(CompensatorMode::two_port), "two_port");
  EXPECT_STREQ(to_string(RealtimePolicy::best_effort), "best-effort");
}

TEST(EnumNames, NoSilentAliases) {
  for (const char* alias : {"literal", "n2", "fast", "Rotating", ""})
    EXPECT_THROW_MESSAGE(gain_update_from_string(alias), std::invalid_argument,
                         "(reference|recursive|rotating|table)");
  for (const char* alias : {"off", "one-port", "two-port", "ONE_PORT"})
    EXPECT_THROW_MESSAGE(compensator_mode_from_string(alias), std::invalid_argument, "(none|one_port|two_port)");
  EXPECT_FALSE(parse_realtime_policy("best_effort").has_value());
  EXPECT_EQ(detail::names_list(kRealtimePolicyNames), "require|best-effort|off");
}
