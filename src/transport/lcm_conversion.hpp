#pragma once
// Station message <-> LCM-generated type, driven by the message's one field list
// (message_fields<Msg>, phaselead/network/messages.hpp): the same member names on both sides, so
// a field the LCM type lacks does not compile. Per-DOF vectors hold num_dof values; the weights
// matrix is LCM's weights[num_dof][num_weights] and the message's packed [dof][weight] array.
// Comm thread only (the LCM types allocate).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "phaselead_lcm/lcmt_follower_force.hpp"
#include "phaselead_lcm/lcmt_follower_weights.hpp"
#include "phaselead_lcm/lcmt_leader_state.hpp"
#include "transport/wire_messages.hpp"

namespace phaselead::tools {

template <class Msg>
struct lcm_type_of;
template <>
struct lcm_type_of<LeaderState> {
  using type = phaselead_lcm::lcmt_leader_state;
};
template <>
struct lcm_type_of<FollowerForce> {
  using type = phaselead_lcm::lcmt_follower_force;
};
template <>
struct lcm_type_of<FollowerWeights> {
  using type = phaselead_lcm::lcmt_follower_weights;
};
/// The LCM type that carries Msg.
template <class Msg>
using LcmTypeOf = typename lcm_type_of<Msg>::type;

/// Weights per DOF of a message (0 for one without weights).
template <class Msg>
int weights_per_dof(const Msg& m) noexcept {
  if constexpr (requires { m.num_weights; }) return m.num_weights;
  else return 0;
}

/// Wire message -> LCM type (before publishing); `config_hash` is the session's. The
/// authentication trailer is LcmComm::publish's.
template <class Msg>
void to_lcm(const Wire<Msg>& in, std::int64_t config_hash, LcmTypeOf<Msg>& out) {
  out.seq = in.seq;
  out.config_hash = config_hash;
  out.instance_id = in.instance_id;
  const auto dof = static_cast<std::size_t>(in.msg.num_dof);
  const auto nw = static_cast<std::size_t>(weights_per_dof(in.msg));
  for_each_field(in.msg, out, [&](const MessageField&, const auto& from, auto& to) {
    using To = std::decay_t<decltype(to)>;
    if constexpr (std::is_same_v<To, std::vector<std::vector<double>>>) {
      to.resize(dof);
      for (std::size_t d = 0; d < dof; ++d) to[d].assign(from.begin() + d * nw, from.begin() + (d + 1) * nw);
    } else if constexpr (std::is_same_v<To, std::vector<double>>) {
      to.assign(from.begin(), from.begin() + dof);
    } else {
      static_assert(std::is_arithmetic_v<To>);
      to = from;
    }
  });
}

/// LCM type -> wire message, after validation (counts within kMsgMaxDof / kMsgMaxWeights and the
/// arrays sized by them, as a decoded LCM message always is). `receive_utime`: when it was accepted.
template <class Msg>
void from_lcm(const LcmTypeOf<Msg>& in, std::int64_t receive_utime, Wire<Msg>& out) noexcept {
  out.seq = in.seq;
  out.instance_id = in.instance_id;
  out.receive_utime = receive_utime;
  for_each_field(out.msg, in, [&](const MessageField&, auto& to, const auto& from) {
    using From = std::decay_t<decltype(from)>;
    if constexpr (std::is_same_v<From, std::vector<std::vector<double>>>) {
      std::size_t k = 0;
      for (const auto& row : from)
        for (double x : row) to[k++] = x;
    } else if constexpr (std::is_same_v<From, std::vector<double>>) {
      std::copy(from.begin(), from.end(), to.begin());
    } else {
      to = from;
    }
  });
}

}  // namespace phaselead::tools
