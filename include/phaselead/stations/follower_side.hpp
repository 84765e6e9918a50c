#pragma once
// The follower half of the bilateral system (paper Fig. 15, right): the follower device touching
// its environment, and the FollowerStation between the device and the network. BilateralSim runs
// it with its in-process delay channels, the phaselead-follower process with its SPSC queues: the
// per-tick wiring of the follower exists here only.
//
// One tick at time t (tick(t, inbox)):
//   0. an environment that changes in time (advance(t), e.g. ViscoelasticWall) is advanced to t;
//   1. the device moves t - dt -> t under the last command and the environment's force
//      (re-evaluated at every physics substep) -- skipped at the first tick;
//   2. the device is read;
//   3. inbox(station) hands the station every leader state that arrived by t;
//   4. the station tracks the delayed leader (PD + local force feedback), the device is commanded;
// The caller then sends tick().force_msg (or, two-port, station().weights_msg()) to the leader.
// noexcept and allocation-free (as long as the inbox is).
#include <utility>

#include <Eigen/Core>

#include "phaselead/devices/environment_model.hpp"
#include "phaselead/devices/stepped_device.hpp"
#include "phaselead/stations/device_station_loop.hpp"
#include "phaselead/stations/follower_station.hpp"

namespace phaselead {

template <SteppedHapticDevice DeviceT, EnvironmentModel<typename DeviceT::V> EnvironmentT, int L = Eigen::Dynamic>
class FollowerSide {
 public:
  using Device = DeviceT;
  using Environment = EnvironmentT;
  using V = typename Device::V;
  using Scalar = typename V::Scalar;
  static constexpr int kDof = V::RowsAtCompileTime;
  using Station = FollowerStation<Scalar, kDof, L>;
  using Loop = DeviceStationLoop<Device, Station>;
  using Tick = typename Station::Tick;
  using Reading = typename Loop::Reading;

  FollowerSide(Device device, Environment environment, const FollowerStationParams& station)
      : environment_(std::move(environment)), loop_(std::move(device), station) {}

  /// One tick at time t [s] of the follower's clock; `inbox(Station&)` delivers the leader
  /// states that arrived by t.
  template <class Inbox>
  const Tick& tick(double t, Inbox&& inbox) noexcept {
    if constexpr (requires(Environment& e) { e.advance(t); }) environment_.advance(t);
    const Environment& env = environment_;
    const auto wall = [&env](const V& x, const V& v) noexcept { return env.force(x, v); };
    return loop_.tick(t, wall, Scalar(0), inbox);
  }

  [[nodiscard]] const Station& station() const noexcept { return loop_.station(); }
  [[nodiscard]] const Device& device() const noexcept { return loop_.device(); }
  [[nodiscard]] const Environment& environment() const noexcept { return environment_; }
  /// The device reading of the last tick.
  [[nodiscard]] const Reading& reading() const noexcept { return loop_.reading(); }

 private:
  Environment environment_;
  Loop loop_;
};

}  // namespace phaselead
