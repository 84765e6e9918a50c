// A robot controller's own 3-DOF arms as the leader and the follower, on the installed library
// only: the stations at 1 kHz (PeriodicLoop), an 80 ms network between them (a ring buffer), an
// oblique wall at the follower. The devices, the operator's push and the wall are this file's:
// nothing of phaselead's simulator is linked in. Exits 0 when the follower reached the wall, the
// leader felt it along the wall's normal, M-TDPC kept the port passive, and no tick allocated.
#include <phaselead/phaselead.hpp>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

namespace {

std::atomic<long> g_allocations{0};  // every operator new of the process, to prove the ticks need none

using V3 = Eigen::Vector3d;

/// The user's device driver: a 3-DOF point mass under force control, 1 µm encoder, a force sensor
/// at the end effector, a force limit.
class PointMassArm {
 public:
  using V = V3;
  PointMassArm(double mass, double force_max, const V& start) : mass_(mass), force_max_(force_max), x_(start) {}

  const phaselead::DeviceReading<double, 3>& read() noexcept {
    reading_.time_s = t_;
    reading_.position = (x_ / 1e-6).array().round() * 1e-6;
    reading_.velocity = v_;
    reading_.force = external_;
    reading_.has_force_sensor = true;
    return reading_;
  }
  void write(const V& f) noexcept {
    if (!f.allFinite()) {
      ++counters_.rejected_writes;
      command_.setZero();
      return;
    }
    command_ = f.cwiseMax(-force_max_).cwiseMin(force_max_);
    if (command_ != f) ++counters_.saturated_writes;
  }
  phaselead::DeviceCounters counters() const noexcept { return counters_; }
  /// The arm's physics over one period under the command and an external force.
  void step(const V& external, double dt) noexcept {
    external_ = external;
    v_ += (command_ + external) / mass_ * dt;
    x_ += v_ * dt;
    t_ += dt;
  }
  const V& position() const noexcept { return x_; }
  const V& velocity() const noexcept { return v_; }

 private:
  double mass_, force_max_, t_ = 0;
  V x_, v_ = V::Zero(), command_ = V::Zero(), external_ = V::Zero();
  phaselead::DeviceReading<double, 3> reading_{};
  phaselead::DeviceCounters counters_{};
};
static_assert(phaselead::HapticDevice<PointMassArm>, "the user's arm satisfies the library's device concept");

/// A fixed network delay of `Ticks` periods: what is pushed at tick n comes out at n + Ticks.
template <class Msg, int Ticks>
struct DelayRing {
  std::array<Msg, Ticks + 1> slots{};
  std::array<bool, Ticks + 1> full{};
  void push(long n, const Msg& m) noexcept { slots[n % (Ticks + 1)] = m, full[n % (Ticks + 1)] = true; }
  const Msg* pop(long n) noexcept {
    if (n < Ticks || !full[(n - Ticks) % (Ticks + 1)]) return nullptr;
    full[(n - Ticks) % (Ticks + 1)] = false;
    return &slots[(n - Ticks) % (Ticks + 1)];
  }
};

}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // the replaced new above is malloc's
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

int main() {
  constexpr double dt = 1e-3;
  constexpr int kDelayTicks = 80;
  const V3 normal = V3(1.0, 1.0, 0.5).normalized();  // the wall's outward normal, back toward the arm
  const double wall_at = 0.02, wall_k = 800.0, wall_b = 5.0;  // [m] along -normal, [N/m], [N s/m]

  phaselead::LeaderStationParams lp;
  lp.expected_delay_s = kDelayTicks * dt;
  lp.switch_on_s = 0.5;
  lp.mtdpc.alpha_max = 1000.0;  // this arm's damping limit: M-TDPC is never clipped here
  phaselead::FollowerStationParams fp;
  fp.expected_delay_s = kDelayTicks * dt;
  phaselead::LeaderStation<double, 3> leader(lp);
  phaselead::FollowerStation<double, 3> follower(fp);
  PointMassArm leader_arm(0.8, 20.0, V3::Zero()), follower_arm(0.6, 20.0, V3::Zero());
  DelayRing<phaselead::LeaderState, kDelayTicks> to_follower;
  DelayRing<phaselead::FollowerForce, kDelayTicks> to_leader;

  constexpr long kTicks = 2500;
  V3 felt = V3::Zero();
  double min_energy = 0.0, depth = 0.0, late_speed = 0.0;
  long clipped = 0;
  long allocations = 0;
  phaselead::PeriodicLoop loop(phaselead::PeriodicLoopParams{1'000'000, 0, kTicks});
  phaselead::LoopStatistics stats(1'000'000);
  std::atomic<bool> stop{false};
  loop.run(
      [&](const phaselead::TickInfo& ti) noexcept {
        const long before = g_allocations.load(std::memory_order_relaxed);
        const long n = static_cast<long>(ti.index);
        const double t = n * dt;
        // The operator's hand: a spring pulling the handle 4 cm into the wall over 1 s, then holding.
        const V3 hand = -normal * 0.04 * std::min(1.0, t);
        leader_arm.step(300.0 * (hand - leader_arm.position()) - 20.0 * leader_arm.velocity(), dt);
        // The wall: spring-damper along its normal, no pull, no friction along it.
        const double pen = -follower_arm.position().dot(normal) - wall_at;
        const double push = pen > 0 ? std::max(0.0, wall_k * pen - wall_b * follower_arm.velocity().dot(normal)) : 0.0;
        follower_arm.step(push * normal, dt);
        depth = std::max(depth, pen);

        if (const auto* m = to_follower.pop(n)) follower.on_leader_state(*m, t);
        if (const auto* m = to_leader.pop(n)) leader.on_follower_force(*m, t);
        const auto& f = follower.tick(follower_arm.read(), t);
        follower_arm.write(f.command);
        to_leader.push(n, f.force_msg);
        const auto& l = leader.tick(leader_arm.read(), t);
        leader_arm.write(l.command);
        to_follower.push(n, l.state);

        if (t > 2.0) felt += l.feedback, late_speed = std::max(late_speed, leader_arm.velocity().norm());
        clipped += l.pc.saturated;
        min_energy = std::min(min_energy, static_cast<double>(l.pc.energy_after));
        allocations += g_allocations.load(std::memory_order_relaxed) - before;
      },
      stop, stats);

  // The reflected force is in the push-back convention: along the motion into the wall (-normal).
  const double cos_felt = felt.norm() > 0 ? felt.normalized().dot(-normal) : 0.0;
  const auto s = stats.summary();
  std::printf("3-DOF arms at 1 kHz, %d ms each way: wall reached %.1f mm deep, felt force along the normal "
              "cos %.3f, min observer energy %.3g J (M-TDPC clipped %ld ticks), leader speed at the end %.3f m/s, "
              "%ld allocations in %llu ticks, wake-up p99 %.0f us\n",
              kDelayTicks, depth * 1e3, cos_felt, min_energy, clipped, late_speed, allocations,
              static_cast<unsigned long long>(s.cycles), s.latency_p99_ns / 1e3);
  // M-TDPC's damping alpha = -E / (dt |v|^2 + epsilon) leaves at most alpha_max epsilon unabsorbed.
  const double floor = -lp.mtdpc.alpha_max * lp.mtdpc.epsilon;
  const bool ok = depth > 0.002 && cos_felt > 0.95 && min_energy >= floor && clipped == 0 && late_speed < 0.05 &&
                  allocations == 0;
  if (!ok)
    std::printf("FAILED: expected depth > 2 mm, cos > 0.95, energy >= %.3g J unclipped, speed < 0.05 m/s, no allocation\n",
                floor);
  return ok ? 0 : 1;
}
