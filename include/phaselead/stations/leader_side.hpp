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
  using Tick = typename Station::Tick;
  using Reading = DeviceReading<Scalar, kDof>;

  LeaderSide(Device device, Operator op, const LeaderStationParams& station)
      : device_(std::move(device)), operator_(std::move(op)), station_(station) {}

  /// One tick at time t [s]; `inbox(Station&)` delivers the messages that arrived by t.
  template <class Inbox>
  const Tick& tick(double t, Inbox&& inbox) noexcept {
    static_assert(noexcept(inbox(station_)), "LeaderSide: the inbox runs inside the 1 kHz tick, it must be noexcept");
    operator_.update(t);
    if (started_) {
      const Operator& arm = operator_;
      device_.advance([&arm](const V& x, const V& v) noexcept { return arm.force(x, v); }, arm.mass());
    }
    started_ = true;
    reading_ = device_.read();
    inbox(station_);
    const Tick& k = station_.tick(reading_, t);
    device_.write(k.command);
    operator_.feel(k.feedback);
    return k;
  }

  [[nodiscard]] const Station& station() const noexcept { return station_; }
  [[nodiscard]] const Device& device() const noexcept { return device_; }
  [[nodiscard]] const Operator& human() const noexcept { return operator_; }
  /// The device reading of the last tick.
  [[nodiscard]] const Reading& reading() const noexcept { return reading_; }

 private:
  Device device_;
  Operator operator_;
  Station station_;
  Reading reading_{};
  bool started_ = false;
};

}  // namespace phaselead
