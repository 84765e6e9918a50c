#pragma once
// The 1 kHz loop bodies of phaselead-leader and phaselead-follower: one side of the bilateral
// system (stations/leader_side.hpp, stations/follower_side.hpp: device + operator or wall +
// station, the classes BilateralSim runs), fed from and feeding the comm thread's SPSC queues.
// What is here is the transport: wire messages -> station messages (and back), the log rows and
// the delay measurements; the per-tick wiring of the plant and the station is the side's, so a
// distributed run makes the simulator's computations whenever every message is used at the same
// tick.
//
// tick(n) is noexcept, allocation-free and lock-free: it only pops/pushes SPSC queues, calls
// LcmComm::notify() (a non-blocking eventfd write) and writes a preallocated log row.
// Station times are session seconds t = n·dt; on the wire utime = epoch + t (µs, shared clock).
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "phaselead/sim/bilateral_sim.hpp"
#include "phaselead/network/delay_estimator.hpp"
#include "phaselead/rt/spsc_queue.hpp"
#include "station/station_log_rows.hpp"
#include "transport/lcm_comm.hpp"
#include "transport/wire_messages.hpp"

namespace phaselead::tools {

inline constexpr std::size_t kInboxCapacity = 512;   ///< ~0.5 s of 1 kHz traffic
inline constexpr std::size_t kOutboxCapacity = 256;

/// `Side`: a LeaderSide over double with Dof axes (default: the simulated device and operator);
/// the log records the plant's ground truth, so its device and operator provide it
/// (true_position/true_velocity, intention()) as SimulatedDevice and HumanOperator do.
template <int Dof = 1, class Side = SimulatedLeaderSide<double, Dof>>
class LeaderRuntime {
 public:
  using V = Eigen::Matrix<double, Dof, 1>;
  using Station = typename Side::Station;
  static_assert(Side::kDof == Dof && std::is_same_v<typename Side::Scalar, double>, "LeaderRuntime: Side must be double, Dof axes");
  using ForceQueue = SpscQueue<WireFollowerForce, kInboxCapacity>;
  using WeightsQueue = SpscQueue<WireFollowerWeights, kInboxCapacity>;
  using StateQueue = SpscQueue<WireLeaderState, kOutboxCapacity>;

  /// The simulated leader side of `c`, its operator pushing along `axis`.
  LeaderRuntime(const BilateralSimConfig& c, std::int64_t instance_id,
                const V& axis = HumanOperator<double, Dof>::unit_x())
      : LeaderRuntime((c.validate(), c), instance_id, make_leader_side<double, Dof>(c, axis), axis) {}
  /// Any leader side; `axis`: the reaching axis the log projects onto.
  LeaderRuntime(const BilateralSimConfig& c, std::int64_t instance_id, Side side,
                const V& axis = HumanOperator<double, Dof>::unit_x())
      : c_((c.validate(), c)), axis_(axis.normalized()), side_(std::move(side)), instance_(instance_id),
        in_force_(std::make_unique<ForceQueue>()), in_weights_(std::make_unique<WeightsQueue>()),
        out_(std::make_unique<StateQueue>()), weights_in_(std::make_unique<WireFollowerWeights>()) {
    steps_ = std::llround(c_.duration_s / c_.dt) + 1;
  }

  /// Session epoch [µs] and the first tick this process runs (0, or later when (re)joining);
  /// allocates the log. Call before the real-time loop starts.
  void prepare(std::int64_t epoch_utime, std::int64_t first_tick) {
    epoch_ = epoch_utime;
    n0_ = first_tick;
    log_.assign(static_cast<std::size_t>(std::max<std::int64_t>(0, steps_ - n0_)), {});
  }

  /// Wires the queues to the comm thread (before comm.start()).
  /// `follower`: the follower instance the session is bound to (authenticated links only).
  void connect(LcmComm& comm, std::int64_t config_hash, const ValidationParams& vp,
               const std::atomic<std::int64_t>* follower = nullptr) {
    comm_ = &comm;
    comm.subscribe(comm.channel("FOLLOWER_FORCE_DELAYED"), vp, *in_force_, follower);
    ValidationParams vw = vp;
    vw.num_weights = two_port() ? c_.leader_station.compensator.rbmflc.grid.kernel_size() : 0;
    comm.subscribe(comm.channel("FOLLOWER_WEIGHTS_DELAYED"), vw, *in_weights_, follower);
    comm.add_outbound<phaselead_lcm::lcmt_leader_state>(comm.channel("LEADER_STATE"), config_hash, *out_);
  }

  /// One 1 kHz tick at session tick index n (n ≥ first_tick, increasing).
  void tick(std::int64_t n, std::int64_t wake_latency_ns = 0) noexcept {
    const double t = static_cast<double>(n) * c_.dt;
    // Deliver everything the comm thread accepted (released by the shim for ticks <= n).
    const auto& k = side_.tick(t, [&](Station& station) noexcept {
      if (two_port()) {
        while (in_weights_->try_pop(*weights_in_)) deliver_weights(*weights_in_, t, station);
      } else {
        while (in_force_->try_pop(force_in_)) deliver_force(force_in_, t, station);
      }
    });
    // Send the leader state, stamped with the shared-clock time and session tick of this tick.
    state_out_.msg = k.state;
    stamp_for_sending(state_out_, epoch_, n, seq_, instance_);
    if (!out_->try_push(state_out_)) ++send_overflows_;
    if (comm_) comm_->notify();

    const std::int64_t idx = n - n0_;
    if (idx >= 0 && idx < static_cast<std::int64_t>(log_.size())) {
      LeaderLogRow& row = log_[static_cast<std::size_t>(idx)];
      row.tick = n;
      row.t = t;
      row.intention = side_.human().intention().position;
      const auto& device = side_.device();
      row.xl = axis_.dot(device.true_position());
      row.vl = axis_.dot(device.true_velocity());
      row.vl_meas = axis_.dot(side_.reading().velocity);
      row.f_operator = axis_.dot(side_.human().force(device.true_position(), device.true_velocity()));
      row.f_received = axis_.dot(k.received);
      row.f_compensated = axis_.dot(k.compensated);
      row.f_applied = axis_.dot(k.feedback);
      row.alpha = k.pc.alpha;
      row.energy = k.pc.energy;
      row.energy_after = k.pc.energy_after;
      row.delay_f2l = k.delay_s;
      row.delay_f2l_meas = last_measured_delay_s_;
      row.delay_f2l_meas_filtered = delay_est_.estimate();
      row.delay_f2l_est = station().one_port() ? station().one_port()->delay_estimator().estimate()
                                              : std::numeric_limits<double>::quiet_NaN();
      row.stale_gain = k.stale_gain;
      row.compensator_on = k.compensator_on;
      row.saturated = k.pc.saturated;
      row.stale = k.stale;
      row.wake_latency_ns = wake_latency_ns;
      logged_ = idx + 1;
    }
    if (!std::isfinite(row_check(k))) non_finite_ = true;
  }

  std::int64_t steps() const noexcept { return steps_; }  ///< ticks 0 .. steps-1
  std::int64_t first_tick() const noexcept { return n0_; }
  bool non_finite() const noexcept { return non_finite_; }
  const Side& side() const noexcept { return side_; }
  const Station& station() const noexcept { return side_.station(); }
  const typename Side::Device& device() const noexcept { return side_.device(); }
  const std::vector<LeaderLogRow>& log() const noexcept { return log_; }
  std::int64_t logged() const noexcept { return logged_; }
  std::uint64_t send_overflows() const noexcept { return send_overflows_; }
  /// Filtered per-message delay of the peer's data (session clock) [s].
  const DelayEstimator& delay_estimate() const noexcept { return delay_est_; }
  const BilateralSimConfig& config() const noexcept { return c_; }
  bool two_port() const noexcept { return c_.leader_station.mode == CompensatorMode::two_port; }

 private:
  template <class K>
  static double row_check(const K& k) noexcept { return k.feedback.sum() + k.command.sum(); }

  void deliver_force(WireFollowerForce& w, double t, Station& station) noexcept {
    measure_delay(w);
    const double receive_t = static_cast<double>(w.receive_utime - epoch_) * 1e-6;
    const FollowerForce& m = to_session_time(w, epoch_);
    // The one-port's filtered D̂ (compensator.delay_estimate = "filtered") learns from arrival −
    // source time: here the arrival is the comm thread's receive time on the session clock (µs),
    // not the tick that delivers the sample (the 1 ms grid, late by up to a tick under load).
    const bool filtered = c_.leader_station.compensator.delay == DelayEstimate::kFiltered;
    station.on_follower_force(m, filtered ? receive_t : t);
  }
  void deliver_weights(WireFollowerWeights& w, double t, Station& station) noexcept {
    measure_delay(w);
    station.on_follower_weights(to_session_time(w, epoch_), t);
  }

  // Per-message delay on the session clock (receive time − source time), filtered.
  template <class Msg>
  void measure_delay(const Wire<Msg>& w) noexcept {
    last_measured_delay_s_ = static_cast<double>(w.receive_utime - w.msg.utime) * 1e-6;
    delay_est_.add(last_measured_delay_s_, static_cast<double>(w.msg.utime - epoch_) * 1e-6);
  }
  double last_measured_delay_s_ = std::numeric_limits<double>::quiet_NaN();
  DelayEstimator delay_est_{};

  BilateralSimConfig c_;
  V axis_;
  Side side_;
  std::int64_t n0_ = 0, instance_, steps_ = 0, epoch_ = 0, seq_ = 0, logged_ = 0;
  std::unique_ptr<ForceQueue> in_force_;
  std::unique_ptr<WeightsQueue> in_weights_;
  std::unique_ptr<StateQueue> out_;
  std::unique_ptr<WireFollowerWeights> weights_in_;
  WireFollowerForce force_in_{};
  WireLeaderState state_out_{};
  LcmComm* comm_ = nullptr;
  std::vector<LeaderLogRow> log_;
  std::uint64_t send_overflows_ = 0;
  bool non_finite_ = false;
};

/// `Side`: a FollowerSide over double with Dof axes (default: the simulated device and wall);
/// the log records the plant's ground truth (true_position/true_velocity, the environment's
/// magnitude()) as SimulatedDevice and ViscoelasticWall provide it.
template <int Dof = 1, class Side = SimulatedFollowerSide<double, Dof>>
class FollowerRuntime {
 public:
  using V = Eigen::Matrix<double, Dof, 1>;
  using Station = typename Side::Station;
  static_assert(Side::kDof == Dof && std::is_same_v<typename Side::Scalar, double>, "FollowerRuntime: Side must be double, Dof axes");
  using StateQueue = SpscQueue<WireLeaderState, kInboxCapacity>;
  using ForceQueue = SpscQueue<WireFollowerForce, kOutboxCapacity>;
  using WeightsQueue = SpscQueue<WireFollowerWeights, kOutboxCapacity>;

  /// The simulated follower side of `c`, its wall along `axis`.
  FollowerRuntime(const BilateralSimConfig& c, std::int64_t instance_id,
                  const V& axis = HumanOperator<double, Dof>::unit_x())
      : FollowerRuntime((c.validate(), c), instance_id, make_follower_side<double, Dof>(c, axis), axis) {}
  /// Any follower side; `axis`: the reaching axis the log projects onto.
  FollowerRuntime(const BilateralSimConfig& c, std::int64_t instance_id, Side side,
                  const V& axis = HumanOperator<double, Dof>::unit_x())
      : c_((c.validate(), c)), axis_(axis.normalized()), side_(std::move(side)), instance_(instance_id),
        in_(std::make_unique<StateQueue>()), out_force_(std::make_unique<ForceQueue>()),
        out_weights_(std::make_unique<WeightsQueue>()), weights_out_(std::make_unique<WireFollowerWeights>()) {
    steps_ = std::llround(c_.duration_s / c_.dt) + 1;
  }

  /// Session epoch [µs] and the first tick this process runs (0, or later when (re)joining);
  /// allocates the log. Call before the real-time loop starts.
  void prepare(std::int64_t epoch_utime, std::int64_t first_tick) {
    epoch_ = epoch_utime;
    n0_ = first_tick;
    log_.assign(static_cast<std::size_t>(std::max<std::int64_t>(0, steps_ - n0_)), {});
  }

  /// `leader`: the leader instance the session is bound to (authenticated links only).
  void connect(LcmComm& comm, std::int64_t config_hash, const ValidationParams& vp,
               const std::atomic<std::int64_t>* leader = nullptr) {
    comm_ = &comm;
    comm.subscribe(comm.channel("LEADER_STATE_DELAYED"), vp, *in_, leader);
    comm.add_outbound<phaselead_lcm::lcmt_follower_force>(comm.channel("FOLLOWER_FORCE"), config_hash, *out_force_);
    comm.add_outbound<phaselead_lcm::lcmt_follower_weights>(comm.channel("FOLLOWER_WEIGHTS"), config_hash, *out_weights_);
  }

  void tick(std::int64_t n, std::int64_t wake_latency_ns = 0) noexcept {
    const double t = static_cast<double>(n) * c_.dt;
    const auto& k = side_.tick(t, [&](Station& station) noexcept {
      while (in_->try_pop(state_in_)) {
        measure_delay(state_in_);
        station.on_leader_state(to_session_time(state_in_, epoch_), t);
      }
    });
    // Send this tick's message, stamped with the shared-clock time and session tick.
    if (k.sends_weights) {
      weights_out_->msg = station().weights_msg();
      stamp_for_sending(*weights_out_, epoch_, n, seq_, instance_);
      if (!out_weights_->try_push(*weights_out_)) ++send_overflows_;
    } else {
      force_out_.msg = k.force_msg;
      stamp_for_sending(force_out_, epoch_, n, seq_, instance_);
      if (!out_force_->try_push(force_out_)) ++send_overflows_;
    }
    if (comm_) comm_->notify();

    const std::int64_t idx = n - n0_;
    if (idx >= 0 && idx < static_cast<std::int64_t>(log_.size())) {
      FollowerLogRow& row = log_[static_cast<std::size_t>(idx)];
      row.tick = n;
      row.t = t;
      const auto& device = side_.device();
      row.xf = axis_.dot(device.true_position());
      row.vf = axis_.dot(device.true_velocity());
      row.f_env = side_.environment().magnitude(device.true_position(), device.true_velocity());
      row.f_env_meas = axis_.dot(k.env_force);
      row.target = axis_.dot(k.target_position);
      row.delay_l2f = k.delay_s;
      row.delay_l2f_meas = last_measured_delay_s_;
      row.delay_l2f_meas_filtered = delay_est_.estimate();
      row.stale = k.stale;
      row.wake_latency_ns = wake_latency_ns;
      logged_ = idx + 1;
    }
    if (!std::isfinite(k.command.sum())) non_finite_ = true;
  }

  std::int64_t steps() const noexcept { return steps_; }
  std::int64_t first_tick() const noexcept { return n0_; }
  bool non_finite() const noexcept { return non_finite_; }
  const Side& side() const noexcept { return side_; }
  const Station& station() const noexcept { return side_.station(); }
  const typename Side::Device& device() const noexcept { return side_.device(); }
  const std::vector<FollowerLogRow>& log() const noexcept { return log_; }
  std::int64_t logged() const noexcept { return logged_; }
  std::uint64_t send_overflows() const noexcept { return send_overflows_; }
  /// Filtered per-message delay of the peer's data (session clock) [s].
  const DelayEstimator& delay_estimate() const noexcept { return delay_est_; }
  const BilateralSimConfig& config() const noexcept { return c_; }

 private:
  // Per-message delay on the session clock (receive time − source time), filtered.
  template <class Msg>
  void measure_delay(const Wire<Msg>& w) noexcept {
    last_measured_delay_s_ = static_cast<double>(w.receive_utime - w.msg.utime) * 1e-6;
    delay_est_.add(last_measured_delay_s_, static_cast<double>(w.msg.utime - epoch_) * 1e-6);
  }
  double last_measured_delay_s_ = std::numeric_limits<double>::quiet_NaN();
  DelayEstimator delay_est_{};

  BilateralSimConfig c_;
  V axis_;
  Side side_;
  std::int64_t n0_ = 0, instance_, steps_ = 0, epoch_ = 0, seq_ = 0, logged_ = 0;
  std::unique_ptr<StateQueue> in_;
  std::unique_ptr<ForceQueue> out_force_;
  std::unique_ptr<WeightsQueue> out_weights_;
  std::unique_ptr<WireFollowerWeights> weights_out_;
  WireLeaderState state_in_{};
  WireFollowerForce force_out_{};
  LcmComm* comm_ = nullptr;
  std::vector<FollowerLogRow> log_;
  std::uint64_t send_overflows_ = 0;
  bool non_finite_ = false;
};

}  // namespace phaselead::tools
