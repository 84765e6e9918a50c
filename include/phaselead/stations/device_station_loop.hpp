#pragma once
// What both halves of the bilateral system do each tick, between what acts on the device (the
// operator's arm on the leader, the environment on the follower) and the network: the device
// and the station that commands it, stepped together (paper Fig. 15, each side's inner loop).
// LeaderSide and FollowerSide hold one and add what acts on their device.
//
// One tick at time t (tick(t, external, attached_mass, inbox)):
//   1. the device moves t - dt -> t under the last command, the external force external(x, v)
//      (re-evaluated at every physics substep) and `attached_mass` moving with the handle --
//      skipped at the first tick;
//   2. the device is read;
//   3. inbox(station) hands the station every message that arrived by t;
//   4. the station ticks on the reading and the device is commanded with its output.
// noexcept and allocation-free (as long as the inbox is).
#include <utility>

#include "phaselead/devices/device.hpp"
#include "phaselead/devices/stepped_device.hpp"

namespace phaselead {

template <SteppedHapticDevice DeviceT, class StationT>
class DeviceStationLoop {
 public:
  using Device = DeviceT;
  using Station = StationT;
  using V = typename Device::V;
  using Scalar = typename V::Scalar;
  using Tick = typename Station::Tick;
  using Reading = DeviceReading<Scalar, V::RowsAtCompileTime>;

  template <class StationParams>
  DeviceStationLoop(Device device, const StationParams& station) : device_(std::move(device)), station_(station) {}

  template <class External, class Inbox>
  const Tick& tick(double t, const External& external, Scalar attached_mass, Inbox& inbox) noexcept {
    static_assert(noexcept(inbox(station_)), "the inbox runs inside the 1 kHz tick, it must be noexcept");
    if (started_) device_.advance(external, attached_mass);
    started_ = true;
    reading_ = device_.read();
    inbox(station_);
    const Tick& k = station_.tick(reading_, t);
    device_.write(k.command);
    return k;
  }

  [[nodiscard]] const Station& station() const noexcept { return station_; }
  [[nodiscard]] const Device& device() const noexcept { return device_; }
  /// The device reading of the last tick.
  [[nodiscard]] const Reading& reading() const noexcept { return reading_; }

 private:
  Device device_;
  Station station_;
  Reading reading_{};
  bool started_ = false;
};

}  // namespace phaselead
