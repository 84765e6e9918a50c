#pragma once
// A haptic device whose physics the loop advances one period at a time: the simulated drivers
// (simulated_device.hpp), and the shape a hardware-in-the-loop wrapper fills (there the world
// moves the device and advance() only waits for the next sample).
//
//   advance(external, attached_mass)   integrate t -> t + dt under the last write(), the external
//                                      force external(x, v) [N, device coordinates] evaluated at
//                                      every physics substep, and `attached_mass` [kg] moving
//                                      rigidly with the handle (the operator's arm); noexcept.
#include <concepts>

#include "phaselead/devices/device.hpp"

namespace phaselead {

namespace detail {
/// The external force of a free device, as the concept's probe of advance().
template <class V>
struct NoExternalForce {
  V operator()(const V&, const V&) const noexcept { return V::Zero(); }
};
}  // namespace detail

template <class D>
concept SteppedHapticDevice =
    HapticDevice<D> && requires(D d, detail::NoExternalForce<typename D::V> external, typename D::V::Scalar mass) {
      { d.advance(external, mass) } noexcept;
    };

}  // namespace phaselead
