#pragma once
// A bank of delay predictors run side by side on the same received samples (issue 9): several
// R-BMFLC configurations, linear extrapolators, constant-acceleration Kalman predictors and hold
// (no compensation). R-BMFLC members whose gain (R + δI)⁻¹x is the same -- same grid, λ and δ,
// differing only in α or ξ -- share one GainSequence, so the O(N) gain step runs once for them.
// Every member predicts over the horizon τ = ξ (t − t_s) of the newest sample, like
// OnePortCompensator with the measured delay. Allocation-free after construction.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "phaselead/compensation/baseline_predictors.hpp"
#include "phaselead/core/gain_sequence.hpp"
#include "phaselead/core/rbmflc.hpp"

namespace phaselead {

/// One R-BMFLC member, memories as time constants so that it means the same at any rate:
/// λ = e^(−Δt/τ_λ), α = e^(−Δt/τ_α).
struct RbmflcMemberParams {
  std::string name;
  HarmonicGrid grid{};
  double lambda_memory_s = 0.0213;  ///< τ_λ [s], correlation memory
  double alpha_memory_s = 8.65;     ///< τ_α [s], model memory (weight leakage)
  double delta = 1e-4;
  double xi = 1.0;
  /// > 0: the member models the residual of its own constant-acceleration Kalman trend with this
  /// white-jerk PSD (a smooth trend that follows slow voluntary motion without lag and leaves a
  /// tremor band to the harmonics; BMFLC's tremor use, Veluvolu & Ang 2011). 0: no trend.
  double trend_jerk_psd = 0.0;

  /// The member's R-BMFLC at update period `update_dt` [s]: λ = e^(−Δt/τ_λ), α = e^(−Δt/τ_α).
  [[nodiscard]] RbmflcParams rbmflc_params(double update_dt, GainUpdate update) const {
    RbmflcParams r;
    r.grid = grid;
    r.lambda = std::exp(-update_dt / lambda_memory_s);
    r.alpha = std::exp(-update_dt / alpha_memory_s);
    r.delta = delta;
    r.update_dt = update_dt;
    r.update = update;
    return r;
  }
  void validate() const {
    grid.validate();
    if (!(trend_jerk_psd >= 0.0) || !std::isfinite(trend_jerk_psd))
      throw std::invalid_argument("bank member " + name + ": trend jerk PSD must be >= 0");
    if (!(lambda_memory_s > 0.0) || !std::isfinite(lambda_memory_s))
      throw std::invalid_argument("bank member " + name + ": lambda memory must be > 0 s");
    if (!(alpha_memory_s > 0.0)) throw std::invalid_argument("bank member " + name + ": alpha memory must be > 0 s");
    if (!(delta >= 0.0) || !std::isfinite(delta)) throw std::invalid_argument("bank member " + name + ": delta must be >= 0");
    if (!(xi >= 0.0) || !std::isfinite(xi)) throw std::invalid_argument("bank member " + name + ": xi must be >= 0");
  }
};

/// Damped trend: y + v̂ τ_d (1 − e^(−τ/τ_d)) with v̂ a low-passed finite difference -- linear
/// extrapolation for short horizons, a hold of the extrapolated offset for long ones (Gardner's
/// damped trend): a member between linear and hold for signals that stop (dwells, force holds).
struct DampedTrendMemberParams {
  std::string name = "damped";
  double velocity_cutoff_hz = 5.0;
  double damping_s = 0.05;  ///< τ_d [s]
  void validate() const {
    if (!(velocity_cutoff_hz > 0.0) || !std::isfinite(velocity_cutoff_hz))
      throw std::invalid_argument("bank member " + name + ": velocity cutoff must be > 0 Hz");
    if (!(damping_s > 0.0) || !std::isfinite(damping_s)) throw std::invalid_argument("bank member " + name + ": damping must be > 0 s");
  }
};

struct LinearMemberParams {
  std::string name = "linear";
  LinearExtrapolationParams p{};
};
struct KalmanMemberParams {
  std::string name = "kalman";
  KalmanPredictorParams p{};
};

struct PredictorBankParams {
  std::vector<RbmflcMemberParams> rbmflc;
  std::vector<LinearMemberParams> linear;
  std::vector<KalmanMemberParams> kalman;
  std::vector<DampedTrendMemberParams> damped;
  bool hold = true;
  double update_dt = 1e-3;  ///< [s] source sample period (every sample updates every member)
  GainUpdate update = GainUpdate::kRotating;

  [[nodiscard]] int size() const {
    return static_cast<int>(rbmflc.size() + linear.size() + kalman.size() + damped.size()) + (hold ? 1 : 0);
  }
  /// The bank reduced to its member m alone (members in order: rbmflc, linear, kalman, damped, hold).
  [[nodiscard]] PredictorBankParams only(int m) const {
    const int wanted = m;
    PredictorBankParams q = *this;
    q.rbmflc.clear();
    q.linear.clear();
    q.kalman.clear();
    q.damped.clear();
    q.hold = false;
    auto pick = [&m](const auto& from, auto& to) {
      if (m >= 0 && m < static_cast<int>(from.size())) to.push_back(from[static_cast<std::size_t>(m)]);
      m -= static_cast<int>(from.size());
    };
    pick(rbmflc, q.rbmflc);
    pick(linear, q.linear);
    pick(kalman, q.kalman);
    pick(damped, q.damped);
    if (m == 0 && hold) q.hold = true;
    if (q.size() != 1) throw std::invalid_argument("predictor bank: no member " + std::to_string(wanted));
    return q;
  }

  void validate() const {
    if (size() < 1) throw std::invalid_argument("predictor bank: no member");
    if (!(update_dt > 0.0) || !std::isfinite(update_dt)) throw std::invalid_argument("predictor bank: update_dt must be > 0");
    for (const auto& m : rbmflc) m.validate();
    for (const auto& m : linear) m.p.validate();
    for (const auto& m : kalman) m.p.validate();
    for (const auto& m : damped) m.validate();
  }
};

template <typename Scalar, int Dof = 1>
class PredictorBank {
 public:
  using Sample = Eigen::Matrix<Scalar, Dof, 1>;
  using Gains = GainSequence<Scalar, Eigen::Dynamic>;
  using Kernel = typename Gains::Kernel;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  /// Predictions of every member, one row per member, one column per DOF.
  using Predictions = Eigen::Matrix<Scalar, Eigen::Dynamic, Dof>;

  explicit PredictorBank(const PredictorBankParams& p, int dof = (Dof == Eigen::Dynamic ? 1 : Dof))
      : p_((p.validate(), p)), dof_(dof) {
    if (Dof != Eigen::Dynamic && dof != Dof) throw std::invalid_argument("predictor bank: dof does not match Dof");
    gains_.reserve(p_.rbmflc.size());
    for (const auto& m : p_.rbmflc) {
      const RbmflcParams r = m.rbmflc_params(p_.update_dt, p_.update);
      int group = -1;
      for (std::size_t i = 0; i < gains_.size(); ++i)
        if (gains_[i].params().same_uniform_gains(r)) group = static_cast<int>(i);
      if (group < 0) {
        group = static_cast<int>(gains_.size());
        gains_.emplace_back(r.gain_params());
      }
      const int n = gains_[static_cast<std::size_t>(group)].basis().size();
      rb_.push_back({group, Scalar(r.alpha), m.xi, Matrix::Zero(n, dof), Kernel::Zero(n), -1});
      if (m.trend_jerk_psd > 0.0) {
        rb_.back().trend = static_cast<int>(trends_.size());
        trends_.emplace_back(KalmanPredictorParams{m.trend_jerk_psd, 1e-8, 1.0}, dof);
      }
      names_.push_back(m.name);
    }
    for (const auto& m : p_.linear) {
      linear_.emplace_back(m.p, dof);
      names_.push_back(m.name);
    }
    for (const auto& m : p_.kalman) {
      kalman_.emplace_back(m.p, dof);
      names_.push_back(m.name);
    }
    for (const auto& m : p_.damped) {
      damped_.push_back({Scalar(m.velocity_cutoff_hz), Scalar(m.damping_s)});
      names_.push_back(m.name);
    }
    damped_y_ = Sample::Zero(dof);
    damped_v_ = Matrix::Zero(dof, static_cast<Eigen::Index>(damped_.size()));
    if (p_.hold) names_.emplace_back("hold");
    int nmax = 1;
    for (const auto& g : gains_) nmax = std::max(nmax, g.basis().size());
    e_ = Sample::Zero(dof);
    last_ = Sample::Zero(dof);
    tmp_ = Sample::Zero(dof);
    reset();
  }

  void reset() noexcept {
    for (auto& g : gains_) g.reset();
    for (auto& m : rb_) m.w.setZero();
    for (auto& m : linear_) m.reset();
    for (auto& m : kalman_) m.reset();
    for (auto& m : trends_) m.reset();
    damped_v_.setZero();
    last_.setZero();
    ts_ = 0.0;
    received_ = 0;
  }

  /// The sample y taken at source time ts. No allocation.
  template <typename Derived>
  void receive(const Eigen::MatrixBase<Derived>& y, double ts) noexcept {
    for (auto& g : gains_) g.step(ts);
    for (auto& k : trends_) k.receive(y, ts, 0, ts);
    for (auto& m : rb_) {
      const Gains& g = gains_[static_cast<std::size_t>(m.group)];
      if (m.trend >= 0) {
        trends_[static_cast<std::size_t>(m.trend)].output(ts, tmp_);  // filtered trend at ts
        e_.noalias() = y - tmp_ - m.w.transpose() * g.kernel();
      } else {
        e_.noalias() = y - m.w.transpose() * g.kernel();
      }
      m.w *= m.alpha;
      m.w.noalias() += g.gain() * e_.transpose();
    }
    for (auto& m : linear_) m.receive(y, ts, 0, ts);
    for (auto& m : kalman_) m.receive(y, ts, 0, ts);
    if (received_ > 0 && ts > ts_) {
      const double h = ts - ts_;
      for (std::size_t i = 0; i < damped_.size(); ++i) {
        const Scalar a = Scalar(1.0 - std::exp(-2.0 * std::numbers::pi * static_cast<double>(damped_[i].cutoff_hz) * h));
        damped_v_.col(static_cast<Eigen::Index>(i)) += a * ((y - last_) / Scalar(h) - damped_v_.col(static_cast<Eigen::Index>(i)));
      }
    }
    last_ = y;
    ts_ = ts;
    ++received_;
  }

  /// Every member's prediction for receiver time t (rows in member order). No allocation.
  void predict(double t, Predictions& out) const noexcept {
    int row = 0;
    for (const auto& m : rb_) {
      gains_[static_cast<std::size_t>(m.group)].basis().evaluate(ts_ + m.xi * (t - ts_), m.x);
      out.row(row).noalias() = m.x.transpose() * m.w;
      if (m.trend >= 0) {
        trends_[static_cast<std::size_t>(m.trend)].output(t, tmp_);
        out.row(row) += tmp_.transpose();
      }
      ++row;
    }
    for (const auto& m : linear_) {
      m.output(t, tmp_);
      out.row(row++) = tmp_.transpose();
    }
    for (const auto& m : kalman_) {
      m.output(t, tmp_);
      out.row(row++) = tmp_.transpose();
    }
    for (std::size_t i = 0; i < damped_.size(); ++i) {
      const double tau = t - ts_, td = static_cast<double>(damped_[i].damping_s);
      out.row(row++) = (last_ + damped_v_.col(static_cast<Eigen::Index>(i)) * Scalar(td * (1.0 - std::exp(-tau / td)))).transpose();
    }
    if (p_.hold) out.row(row++) = last_.transpose();
  }

  /// One member's prediction on one DOF as a function of the horizon τ = t − t_s (what predict()
  /// evaluates): hᵀ X(t_s + ξ τ) + c0 + c1 τ + c2 τ² + b (1 − e^(−τ/τ_d)), with h the R-BMFLC
  /// member's weight column (`harmonics`, null for the other kinds) and b the damped trend's term.
  struct HorizonTerms {
    int rbmflc = -1;                    ///< R-BMFLC member index (bank order), or −1
    const Scalar* harmonics = nullptr;  ///< its N weights on this DOF
    double c0 = 0.0, c1 = 0.0, c2 = 0.0;
    int damped = -1;                    ///< damped member index (bank order), or −1
    double b = 0.0;
  };

  /// Calls f(member, terms) for every member in order, on DOF j (mixture_layout.hpp: the two-port
  /// sends the mixture in this form). No allocation.
  template <class F>
  void for_each_horizon_terms(int j, F&& f) const noexcept {
    int row = 0;
    for (std::size_t i = 0; i < rb_.size(); ++i) {
      HorizonTerms h;
      h.rbmflc = static_cast<int>(i);
      h.harmonics = rb_[i].w.col(j).data();
      if (rb_[i].trend >= 0) {  // the trend predictor's xi is 1 (constructor)
        const auto& x = trends_[static_cast<std::size_t>(rb_[i].trend)].state();
        h.c0 = x(0, j), h.c1 = x(1, j), h.c2 = 0.5 * x(2, j);
      }
      f(row++, h);
    }
    for (const auto& m : linear_) {
      HorizonTerms h;
      h.c0 = static_cast<double>(m.last()[j]);
      h.c1 = m.params().xi * static_cast<double>(m.velocity()[j]);
      f(row++, h);
    }
    for (const auto& m : kalman_) {
      HorizonTerms h;
      const double xi = m.params().xi;
      h.c0 = m.state()(0, j), h.c1 = xi * m.state()(1, j), h.c2 = 0.5 * xi * xi * m.state()(2, j);
      f(row++, h);
    }
    for (std::size_t i = 0; i < damped_.size(); ++i) {
      HorizonTerms h;
      h.c0 = static_cast<double>(last_[j]);
      h.damped = static_cast<int>(i);
      h.b = static_cast<double>(damped_v_(j, static_cast<Eigen::Index>(i))) * static_cast<double>(damped_[i].damping_s);
      f(row++, h);
    }
    if (p_.hold) {
      HorizonTerms h;
      h.c0 = static_cast<double>(last_[j]);
      f(row++, h);
    }
  }

  [[nodiscard]] int size() const noexcept { return static_cast<int>(names_.size()); }
  [[nodiscard]] int dof() const noexcept { return dof_; }
  [[nodiscard]] const std::string& name(int m) const { return names_.at(static_cast<std::size_t>(m)); }
  /// Index of the hold member, or −1.
  [[nodiscard]] int hold_index() const noexcept { return p_.hold ? size() - 1 : -1; }
  /// Distinct gain sequences (≤ the number of R-BMFLC members: shared where configurations allow).
  [[nodiscard]] int gain_sequences() const noexcept { return static_cast<int>(gains_.size()); }
  [[nodiscard]] std::int64_t received() const noexcept { return received_; }
  [[nodiscard]] double last_source_time() const noexcept { return ts_; }
  [[nodiscard]] const Sample& last_sample() const noexcept { return last_; }
  [[nodiscard]] const PredictorBankParams& params() const noexcept { return p_; }

 private:
  struct RbmflcMember {
    int group;
    Scalar alpha;
    double xi;
    Matrix w;          // N × dof weights
    mutable Kernel x;  // scratch: X at the output's kernel time
    int trend;         // index into trends_, or −1
  };
  struct Damped {
    Scalar cutoff_hz, damping_s;
  };
  PredictorBankParams p_;
  int dof_;
  std::vector<Gains> gains_;
  std::vector<RbmflcMember> rb_;
  std::vector<LinearExtrapolation<Scalar, Dof>> linear_;
  std::vector<KalmanPredictor<Scalar, Dof>> kalman_;
  std::vector<KalmanPredictor<Scalar, Dof>> trends_;
  std::vector<Damped> damped_;
  Sample damped_y_;
  Matrix damped_v_;  // dof × damped members: low-passed velocities
  std::vector<std::string> names_;
  Sample e_, last_;
  mutable Sample tmp_;
  double ts_ = 0.0;
  std::int64_t received_ = 0;
};

}  // namespace phaselead
