#pragma once
// What the follower side needs of the environment its device touches, for a device vector type V
// (viscoelastic_wall.hpp is the paper's, eq. 18):
//
//   force(x, v)   the environment's force on the end effector [N, device coordinates] for the
//                 end-effector state (x, v); const and noexcept (evaluated at every physics
//                 substep of the 1 kHz tick).
//   advance(t)    optional: an environment that changes in time is told the follower's clock t
//                 [s] once per tick, before that tick's physics (noexcept).
#include <concepts>

namespace phaselead {

template <class E, class V>
concept EnvironmentModel = requires(const E& env, const V& x, const V& v) {
  { env.force(x, v) } noexcept -> std::convertible_to<V>;
};

}  // namespace phaselead
