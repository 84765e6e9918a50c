#pragma once
// The 1 kHz loop bodies of phaselead-leader and phaselead-follower: the simulated plant of one
// side (device + operator, or device + wall) wired to the side's station (leader_station.hpp /
// follower_station.hpp), fed from and feeding the comm thread's SPSC queues. Same blocks and the
// same per-tick order as BilateralSim::step() (physics t-dt -> t, read, deliver, station tick,
// write, send), split at the network, so a distributed run makes the simulator's computations
// whenever every message is used at the same tick.
//
// tick(n) is noexcept, allocation-free and lock-free: it only pops/pushes SPSC queues, calls
// LcmComm::notify() (a non-blocking eventfd write) and writes a preallocated log row.
// Station times are session seconds t = n·dt; on the wire utime = epoch + t (µs, shared clock).
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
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

template <int Dof = 1>
class LeaderRuntime {
 public:
  using V = Eigen::Matrix<double, Dof, 1>;
  using ForceQueue = SpscQueue<WireFollowerForce, kInboxCapacity>;
  using WeightsQueue = SpscQueue<WireFollowerWeights, kInboxCapacity>;
  using StateQueue = SpscQueue<WireLeaderState, kOutboxCapacity>;

  LeaderRuntime(const BilateralSimConfig& c, std::int64_t instance_id,
                const V& axis = HumanOperator<double, Dof>::unit_x())
      : c_((c.validate(), c)), axis_(axis.normalized()), device_(c.leader), op_(c.op, axis),
        station_(c.leader_station), instance_(instance_id),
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
    op_.update(t);
    if (started_) {
      const auto& opr = op_;
      device_.advance([&opr](const V& x, const V& v) { return opr.force(x, v); }, op_.mass());
    }
    started_ = true;
    const auto& r = device_.read();
    // Deliver everything the comm thread accepted (released by the shim for ticks <= n).
    if (two_port()) {
      while (in_weights_->try_pop(*weights_in_)) deliver_weights(*weights_in_, t);
    } else {
      while (in_force_->try_pop(force_in_)) deliver_force(force_in_, t);
    }
    const auto& k = station_.tick(r, t);
    device_.write(k.command);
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
      row.intention = op_.intention().position;
      row.xl = axis_.dot(device_.true_position());
      row.vl = axis_.dot(device_.true_velocity());
      row.vl_meas = axis_.dot(r.velocity);
      row.f_operator = axis_.dot(op_.force(device_.true_position(), device_.true_velocity()));
      row.f_received = axis_.dot(k.received);
      row.f_compensated = axis_.dot(k.compensated);
      row.f_applied = axis_.dot(k.feedback);
      row.alpha = k.pc.alpha;
      row.energy = k.pc.energy;
      row.energy_after = k.pc.energy_after;
      row.delay_f2l = k.delay_s;
      row.delay_f2l_meas = last_measured_delay_s_;
      row.delay_f2l_meas_filtered = delay_est_.estimate();
      row.delay_f2l_est = station_.one_port() ? station_.one_port()->delay_estimator().estimate()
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
  const LeaderStation<double, Dof>& station() const noexcept { return station_; }
  const SimulatedDevice<double, Dof>& device() const noexcept { return device_; }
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

  void deliver_force(WireFollowerForce& w, double t) noexcept {
    measure_delay(w);
    const double receive_t = static_cast<double>(w.receive_utime - epoch_) * 1e-6;
    const FollowerForce& m = to_session_time(w, epoch_);
    // The one-port's filtered D̂ (compensator.delay_estimate = "filtered") learns from arrival −
    // source time: here the arrival is the comm thread's receive time on the session clock (µs),
    // not the tick that delivers the sample (the 1 ms grid, late by up to a tick under load).
    const bool filtered = c_.leader_station.compensator.delay == DelayEstimate::kFiltered;
    station_.on_follower_force(m, filtered ? receive_t : t);
  }
  void deliver_weights(WireFollowerWeights& w, double t) noexcept {
    measure_delay(w);
    station_.on_follower_weights(to_session_time(w, epoch_), t);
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
  SimulatedDevice<double, Dof> device_;
  HumanOperator<double, Dof> op_;
  LeaderStation<double, Dof> station_;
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
  bool started_ = false, non_finite_ = false;
};

template <int Dof = 1>
class FollowerRuntime {
 public:
  using V = Eigen::Matrix<double, Dof, 1>;
  using StateQueue = SpscQueue<WireLeaderState, kInboxCapacity>;
  using ForceQueue = SpscQueue<WireFollowerForce, kOutboxCapacity>;
  using WeightsQueue = SpscQueue<WireFollowerWeights, kOutboxCapacity>;

  FollowerRuntime(const BilateralSimConfig& c, std::int64_t instance_id,
                  const V& axis = HumanOperator<double, Dof>::unit_x())
      : c_((c.validate(), c)), axis_(axis.normalized()), device_(c.follower), wall_(c.wall, axis),
        station_(c.follower_station), instance_(instance_id),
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
    if (started_) {
      const auto& w = wall_;
      device_.advance([&w](const V& x, const V& v) { return w.force(x, v); });
    }
    started_ = true;
    const auto& r = device_.read();
    while (in_->try_pop(state_in_)) {
      measure_delay(state_in_);
      station_.on_leader_state(to_session_time(state_in_, epoch_), t);
    }
    const auto& k = station_.tick(r, t);
    device_.write(k.command);
    // Send this tick's message, stamped with the shared-clock time and session tick.
    if (k.sends_weights) {
      weights_out_->msg = station_.weights_msg();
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
      row.xf = axis_.dot(device_.true_position());
      row.vf = axis_.dot(device_.true_velocity());
      row.f_env = wall_.magnitude(device_.true_position(), device_.true_velocity());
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
  const FollowerStation<double, Dof>& station() const noexcept { return station_; }
  const SimulatedDevice<double, Dof>& device() const noexcept { return device_; }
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
  SimulatedDevice<double, Dof> device_;
  ViscoelasticWall<double, Dof> wall_;
  FollowerStation<double, Dof> station_;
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
  bool started_ = false, non_finite_ = false;
};

}  // namespace phaselead::tools
