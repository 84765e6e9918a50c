#pragma once
// The member kinds of the shipped predictor bank, in bank order. Everything else is derived from
// this one list: PredictorBankParams (one vector of parameters per kind), PredictorBank (one
// vector of members per kind, walked in this order), only(m), validate(), MixtureLayout and the
// adaptive two-port's source and regenerator, the member names phaselead-compensate --explain /
// --compare / phaselead-evaluate --members print.
//
// Adding a member kind:
//   1. one header compensation/members/<kind>_member.hpp with its parameters (a `name` and
//      validate()) and `template <typename Scalar, int Dof> class <Kind>Member` satisfying
//      BankMember (members/bank_member.hpp: reset, receive(MemberSample), predict(MemberQuery),
//      the horizon form or has_horizon_form = false);
//   2. its #include and its entry in BankMemberKinds below (appended: the existing members keep
//      their rows, so every existing output stays bit-identical while the bank has none of it).
// To ship members of the kind, add them to AdaptiveParams::defaults (adaptive_compensator.hpp);
// that changes the default outputs. The bank's parameters are not read from files (the tools run
// AdaptiveParams::defaults), so there is no parsing to extend.
#include "phaselead/compensation/members/damped_trend_member.hpp"
#include "phaselead/compensation/members/hold_member.hpp"
#include "phaselead/compensation/members/kalman_member.hpp"
#include "phaselead/compensation/members/linear_member.hpp"
#include "phaselead/compensation/members/member_kind_list.hpp"
#include "phaselead/compensation/members/model_member.hpp"
#include "phaselead/compensation/members/rbmflc_member.hpp"
#include "phaselead/compensation/predictor_bank_params.hpp"

namespace phaselead {

using BankMemberKinds = MemberKindList<RbmflcMember, LinearMember, KalmanMember, DampedTrendMember, HoldMember, ModelMember>;

using PredictorBankParams = BankParams<BankMemberKinds>;

}  // namespace phaselead
