#pragma once
// Haptic device interface: the shape a real driver (e.g. a Quanser HIL card wrapper) fills and
// the simulated drivers in simulated_device.hpp implement.
//
//   const DeviceReading& read()   sample the device: time, encoder position, velocity estimate
//                                 (filtered difference of the encoder), force sensor if fitted;
//   void write(const V& force)    command the actuator force [N] in device coordinates
//                                 (positive = toward the environment), saturated by the driver.
// Both are noexcept and allocation-free; a driver reports rejected commands (saturation,
// non-finite input) through counters rather than by throwing.
#include <concepts>
#include <cstdint>

#include <Eigen/Core>

namespace phaselead {

template <class Scalar, int Dof>
struct DeviceReading {
  using V = Eigen::Matrix<Scalar, Dof, 1>;
  double time_s = 0.0;        ///< [s] sample time
  V position = V::Zero();     ///< [m] encoder position (quantised)
  V velocity = V::Zero();     ///< [m/s] filtered difference of the encoder position
  V force = V::Zero();        ///< [N] force sensor (external force on the end effector)
  bool has_force_sensor = false;
};

/// Counters every driver keeps.
struct DeviceCounters {
  std::uint64_t saturated_writes = 0;  ///< commands clipped to the force limit
  std::uint64_t rejected_writes = 0;   ///< non-finite commands replaced by zero
};

/// A device driver: `V` its force/position vector (a fixed-size Eigen column), read() a noexcept
/// sample as a DeviceReading of V's scalar and size, write() a noexcept force command, counters()
/// the rejected/saturated writes. A type missing any of these, or with other types, is rejected.
template <class D>
concept HapticDevice = requires(D d, const D& cd, const typename D::V& f) {
  requires D::V::ColsAtCompileTime == 1 && D::V::RowsAtCompileTime >= 1;
  { d.read() } noexcept -> std::convertible_to<const DeviceReading<typename D::V::Scalar, D::V::RowsAtCompileTime>&>;
  { d.write(f) } noexcept;
  { cd.counters() } noexcept -> std::convertible_to<DeviceCounters>;
};

}  // namespace phaselead
