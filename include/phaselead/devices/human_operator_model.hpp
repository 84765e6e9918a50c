#pragma once
// What the leader side needs of a (simulated) human operator holding the handle, for a device
// vector type V (human_operator.hpp is the shipped model):
//
//   update(t)          advance the operator's intention to time t [s] (once per tick, t increasing);
//   force(x, v)        the arm's force on the handle [N] for handle state (x, v), const (it is
//                      evaluated at every physics substep);
//   mass()             the arm mass [kg] moving rigidly with the handle;
//   feel(feedback)     the force the device applied to the hand this tick (push-back positive).
// All noexcept: the operator runs inside the 1 kHz tick.
#include <concepts>

namespace phaselead {

template <class O, class V>
concept HumanOperatorModel = requires(O op, const O& cop, const V& x, const V& v, double t) {
  { op.update(t) } noexcept;
  { cop.force(x, v) } noexcept -> std::convertible_to<V>;
  { cop.mass() } noexcept -> std::convertible_to<typename V::Scalar>;
  { op.feel(x) } noexcept;
};

}  // namespace phaselead
