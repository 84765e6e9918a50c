#pragma once
// The paper's virtual environment (eq. 18): 22 cm of free motion, then a viscoelastic wall
// Z_e = b + k/s along `axis`:
//   f_e = 0                                   for p < p_wall
//   f_e = max(0, k (p - p_wall) + b dp/dt)    for p >= p_wall   (a wall never pulls)
// with p = axis . (x - home) the distance from home. f_e >= 0 is the magnitude of the push-back;
// the force ON the end effector in device coordinates is -f_e * axis.
// An environment that changes during the run (the wall moves or stiffens): from change_at_s on
// (the follower's clock; advance(t) is called once per tick before its physics, so the change
// acts from the first physics step ending at or after change_at_s) the wall is at
// changed_position with changed_stiffness and changed_damping (NaN: unchanged). Never by default.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Core>

namespace phaselead {

struct WallParams {
  double position = 0.22;   ///< [m] wall distance from home (paper: 22 cm)
  double stiffness = 400.0; ///< [N/m] k (paper: 400)
  double damping = 5.0;     ///< [N s/m] b (paper: 5)
  double home = 0.0;        ///< [m] home position along the axis
  double change_at_s = std::numeric_limits<double>::infinity();  ///< [s] when the wall changes (inf: never)
  double changed_position = std::numeric_limits<double>::quiet_NaN();   ///< [m] from then on (NaN: position)
  double changed_stiffness = std::numeric_limits<double>::quiet_NaN();  ///< [N/m] (NaN: stiffness)
  double changed_damping = std::numeric_limits<double>::quiet_NaN();    ///< [N s/m] (NaN: damping)

  [[nodiscard]] bool changes() const noexcept { return std::isfinite(change_at_s); }
  /// The wall after the change (itself without one).
  [[nodiscard]] WallParams changed() const noexcept {
    WallParams w = *this;
    if (!changes()) return w;
    if (!std::isnan(changed_position)) w.position = changed_position;
    if (!std::isnan(changed_stiffness)) w.stiffness = changed_stiffness;
    if (!std::isnan(changed_damping)) w.damping = changed_damping;
    w.change_at_s = std::numeric_limits<double>::infinity();
    return w;
  }

  void validate() const {
    if (!(stiffness >= 0)) throw std::invalid_argument("wall: stiffness must be >= 0");
    if (!(damping >= 0)) throw std::invalid_argument("wall: damping must be >= 0");
    if (!(change_at_s >= 0)) throw std::invalid_argument("wall: change_at_s must be >= 0 (inf: never)");
    if (!std::isnan(changed_position) && !std::isfinite(changed_position)) throw std::invalid_argument("wall: changed_position must be finite");
    if (!(std::isnan(changed_stiffness) || (changed_stiffness >= 0 && std::isfinite(changed_stiffness))))
      throw std::invalid_argument("wall: changed_stiffness must be >= 0");
    if (!(std::isnan(changed_damping) || (changed_damping >= 0 && std::isfinite(changed_damping))))
      throw std::invalid_argument("wall: changed_damping must be >= 0");
  }
};

template <class Scalar, int Dof>
class ViscoelasticWall {
 public:
  using V = Eigen::Matrix<Scalar, Dof, 1>;
  explicit ViscoelasticWall(const WallParams& p = {}, const V& axis = unit_x())
      : p_(p), now_(p), axis_(axis.normalized()) {
    p_.validate();
  }

  /// The follower's clock reached t [s]: the wall changes once t reaches change_at_s. noexcept,
  /// allocation-free.
  void advance(double t) noexcept {
    if (!changed_ && t + 1e-9 >= p_.change_at_s) {
      now_ = p_.changed();
      changed_ = true;
    }
  }

  /// Push-back magnitude f_e >= 0 [N] for end-effector state (x, v).
  [[nodiscard]] Scalar magnitude(const V& x, const V& v) const noexcept {
    const Scalar p = axis_.dot(x) - Scalar(now_.home);
    if (p < Scalar(now_.position)) return Scalar(0);
    const Scalar pd = axis_.dot(v);
    return std::max(Scalar(0), Scalar(now_.stiffness) * (p - Scalar(now_.position)) + Scalar(now_.damping) * pd);
  }
  /// Force on the end effector [N, device coordinates].
  [[nodiscard]] V force(const V& x, const V& v) const noexcept { return -magnitude(x, v) * axis_; }

  [[nodiscard]] const V& axis() const noexcept { return axis_; }
  [[nodiscard]] const WallParams& params() const noexcept { return p_; }  ///< as configured (with its change)
  [[nodiscard]] const WallParams& current() const noexcept { return now_; }  ///< the wall now
  [[nodiscard]] bool changed() const noexcept { return changed_; }
  static V unit_x() {
    V a = V::Zero();
    a[0] = Scalar(1);
    return a;
  }

 private:
  WallParams p_, now_;
  V axis_;
  bool changed_ = false;
};

}  // namespace phaselead
