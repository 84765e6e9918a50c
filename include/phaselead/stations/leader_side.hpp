#pragma once
// The leader half of the bilateral system (paper Fig. 15, left): the operator's hand on the
// leader device, and the LeaderStation between the device and the network. BilateralSim runs it
// with its in-process delay channels, the phaselead-leader process with its SPSC queues: the
// per-tick wiring of the leader exists here only.
//
// One tick at time t (tick(t, inbox)):
//   1. the operator's intention advances to t;
//   2. the device moves t - dt -> t under the last command and the arm's force (re-evaluated at
//      every physics substep, the arm's mass moving with the handle) -- skipped at the first tick;
//   3. the device is read;
//   4. inbox(station) hands the station every follower message that arrived by t;
//   5. the station reflects the force (compensator or regenerator -> M-TDPC) and the device is
//      commanded with it;
//   6. the operator feels the feedback.
// The caller then sends tick().state to the follower. noexcept and allocation-free (as long as
// the inbox is).
#include <utility>

#include <Eigen/Core>

#include "phaselead/devices/human_operator_model.hpp"
#include "phaselead/devices/stepped_device.hpp"
#include "phaselead/stations/device_station_loop.hpp"
#include "phaselead/stations/leader_station.hpp"

namespace phaselead {

template <SteppedHapticDevice DeviceT, HumanOperatorModel<typename DeviceT::V> OperatorT, int L = Eigen::Dynamic>
class LeaderSide {
 public:
  using Device = DeviceT;
  using Operator = OperatorT;
  using V = typename Device::V;
  using Scalar = typename V::Scalar;
  static constexpr int kDof = V::RowsAtCompileTime;
  using Station = LeaderStation<Scalar, kDof, L>;
  using Loop = DeviceStationLoop<Device, Station>;
  using Tick = typename Station::Tick;
  using Reading = typename Loop::Reading;

  LeaderSide(Device device, Operator op, const LeaderStationParams& station)
      : operator_(std::move(op)), loop_(std::move(device), station) {}

  /// One tick at time t [s]; `inbox(Station&)` delivers the messages that arrived by t.
  template <class Inbox>
  const Tick& tick(double t, Inbox&& inbox) noexcept {
    operator_.update(t);
    const Operator& arm = operator_;
    const auto hand = [&arm](const V& x, const V& v) noexcept { return arm.force(x, v); };
    const Tick& k = loop_.tick(t, hand, arm.mass(), inbox);
    operator_.feel(k.feedback);
    return k;
  }

  [[nodiscard]] const Station& station() const noexcept { return loop_.station(); }
  [[nodiscard]] const Device& device() const noexcept { return loop_.device(); }
  [[nodiscard]] const Operator& human() const noexcept { return operator_; }
  /// The device reading of the last tick.
  [[nodiscard]] const Reading& reading() const noexcept { return loop_.reading(); }

 private:
  Operator operator_;
  Loop loop_;
};

}  // namespace phaselead
