#pragma once
// The self-adapting one-port compensator, the library's default (ARCHITECTURE.md, "The default compensator is a bank mixed by realised errors"): a
// PredictorBank (several R-BMFLC configurations, linear, Kalman, damped trends, hold; at a
// bilateral leader the model member too, members/model_member.hpp) mixed
// online by the realised errors of each member (RealisedErrorMixer: the prediction made for time
// t is scored when the sample of time t arrives, one delay later). Same receive/output interface
// as OnePortCompensator; output limits (output_limits.hpp) are applied to every member before it
// is scored and mixed, so the mixture -- a convex combination -- obeys them too.
//
// Per received sample: score pending predictions, update every member, predict every member for
// the arrival time, push those predictions, mix them with the current weights (cached for an
// output() at the arrival time, the 1 kHz receiver's usual call). Allocation-free after
// construction; per DOF (each DOF has its own losses and weights); Scalar float or double.
//
// Phase lead ξ (the paper's eq. 8 factor, `xi`): the output is the mixture evaluated at the
// kernel/extrapolation time t_s + ξ (t − t_s) (core/lead_time.hpp), t_s the newest sample's
// source time; members are always *scored* at ξ = 1 (their realised error for the true target),
// so ξ ≠ 1 over- or under-compensates the mixture as the paper's ξ does for the R-BMFLC, without
// changing which member is trusted. A member that models the remote side (the model member)
// predicts for the actual time whatever ξ (MemberQuery::now), like predictor = "model". Default 1
// (predict the delay exactly).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "phaselead/compensation/output_limits.hpp"
#include "phaselead/compensation/predictor_bank.hpp"
#include "phaselead/compensation/realised_error_mixer.hpp"
#include "phaselead/core/lead_time.hpp"

namespace phaselead {

/// The adaptive compensator's parameters over a list of member kinds (the shipped list by default).
template <class Kinds = BankMemberKinds>
struct AdaptiveParamsOf {
  BankParams<Kinds> bank{};
  MixerParams mixer{};
  OutputLimits limits{};
  double xi = 1.0;  ///< output horizon factor ξ (members scored at ξ = 1), [0, 10]

  /// The shipped default bank at source sample period `sample_dt` (ARCHITECTURE.md, "The default compensator is a bank mixed by realised errors");
  /// defined for the shipped kind list (bank_member_kinds.hpp) only.
  static AdaptiveParamsOf defaults(double sample_dt = 1e-3);

  void validate() const {
    bank.validate();
    mixer.validate();
    limits.validate();
    if (!(xi >= 0.0 && xi <= 10.0)) throw std::invalid_argument("adaptive: xi must be in [0, 10]");
    if (std::abs(bank.update_dt - mixer.sample_dt) > 1e-12 * bank.update_dt)
      throw std::invalid_argument("adaptive: bank.update_dt must equal mixer.sample_dt");
  }
};

using AdaptiveParams = AdaptiveParamsOf<BankMemberKinds>;

template <>
inline AdaptiveParams AdaptiveParams::defaults(double sample_dt) {
  AdaptiveParams p;
  auto& b = p.bank;
  b.update_dt = sample_dt;
  p.mixer.sample_dt = sample_dt;
  // R-BMFLC (the paper's method): the tuned configuration (0.1–1.5 Hz) with its long and a short
  // model memory, the earlier hand preset's band and memories (0.1–3 Hz), and a tremor band
  // (3–13 Hz) on the residual of a smooth trend.
  auto& rbmflc = b.of<RbmflcMember>();
  rbmflc.push_back({"rbmflc-slow", {0.1, 1.5, 0.1}, 0.0213, 8.65, 1e-4, 1.0});
  rbmflc.push_back({"rbmflc-slow-short", {0.1, 1.5, 0.1}, 0.0213, 1.0, 1e-4, 1.0});
  rbmflc.push_back({"rbmflc-reach", {0.1, 3.0, 0.1}, 0.44, 0.55, 0.1, 1.0});
  rbmflc.push_back({"rbmflc-tremor", {3.0, 13.0, 0.5}, 0.5, 5.0, 1.0, 1.0, 0.05});
  // Polynomial extrapolators over three decades of smoothness, and damped trends.
  b.of<LinearMember>() = {{"linear", {5.0, 1.0}}, {"linear-2hz", {2.0, 1.0}}};
  b.of<KalmanMember>() = {{"kalman", {50.0, 1e-8, 1.0}},
                          {"kalman-smooth", {0.5, 1e-8, 1.0}},
                          {"kalman-agile", {5000.0, 1e-8, 1.0}},
                          {"kalman-q10", {10.0, 1e-8, 1.0}},
                          {"kalman-q250", {250.0, 1e-8, 1.0}}};
  b.of<DampedTrendMember>() = {{"damped-50ms", 5.0, 0.05}, {"damped-150ms", 3.0, 0.15}};
  b.of<HoldMember>() = {HoldMemberParams{}};
  return p;
}

template <typename Scalar, int Dof = 1, class Kinds = BankMemberKinds>
class AdaptiveCompensator {
 public:
  using Params = AdaptiveParamsOf<Kinds>;
  using Bank = PredictorBank<Scalar, Dof, Kinds>;
  using Mixer = RealisedErrorMixer<Scalar, Dof>;
  using Sample = Eigen::Matrix<Scalar, Dof, 1>;
  using Predictions = typename Bank::Predictions;

  explicit AdaptiveCompensator(const Params& p, int dof = (Dof == Eigen::Dynamic ? 1 : Dof))
      : p_((p.validate(), p)), bank_(p.bank, dof), mixer_(p.mixer, bank_.size(), bank_.hold_index(), dof) {
    pred_ = Predictions::Zero(bank_.size(), dof);
    scratch_ = Predictions::Zero(bank_.size(), dof);
    cached_ = Sample::Zero(dof);
    safe_ = Sample::Zero(dof);
    y_ = Sample::Zero(dof);
    reset();
  }

  void reset() noexcept {
    bank_.reset();
    mixer_.reset();
    received_ = 0;
    cached_t_ = std::numeric_limits<double>::quiet_NaN();
  }
  void set_safe_value(const Sample& v) noexcept { safe_ = v; }

  /// A sample taken at source time t_source arrived at receiver time t_arrival (n_source is
  /// unused: every sample updates every member). `remote`: what the remote side reported with
  /// it; `commands`: the receiver's own recent commands (members/member_context.hpp; null: the
  /// members that model the remote side hold).
  template <typename Derived>
  void receive(const Eigen::MatrixBase<Derived>& y, double t_source, std::int64_t n_source, double t_arrival,
               const RemoteState* remote = nullptr, const CommandHistory* commands = nullptr) noexcept {
    (void)n_source;
    y_ = y.template cast<Scalar>();
    mixer_.observe(y_, t_source);
    bank_.receive(y_, t_source, remote);
    predict(MemberQuery{t_arrival, commands}, pred_);
    mixer_.push(pred_, t_arrival);
    if (p_.xi != 1.0) predict(MemberQuery{output_time(t_arrival), commands, t_arrival}, pred_);
    mixer_.mix(pred_, cached_);
    p_.limits.apply_to(cached_);  // Σ w = 1 up to rounding: keep the mixture inside the limits exactly
    cached_t_ = t_arrival;
    ++received_;
  }

  /// The mixture's prediction for receiver time t (`commands` as in receive()).
  template <typename Derived>
  void output(double t, Eigen::MatrixBase<Derived>& out, const CommandHistory* commands = nullptr) const noexcept {
    using Out = typename Derived::Scalar;
    if (received_ == 0) {
      out = safe_.template cast<Out>();
      return;
    }
    if (t == cached_t_) {
      out = cached_.template cast<Out>();
      return;
    }
    predict(MemberQuery{p_.xi != 1.0 ? output_time(t) : t, commands, t}, scratch_);
    mixer_.mix(scratch_, out);
    p_.limits.apply_to(out);
  }

  /// Changes the output's phase lead ξ (clamped to [0, 10]); the next output() uses it.
  void set_xi(double xi) noexcept {
    p_.xi = std::isfinite(xi) ? std::clamp(xi, 0.0, 10.0) : 1.0;
    cached_t_ = std::numeric_limits<double>::quiet_NaN();
  }

  /// Every member's (limited) prediction for receiver time t, rows in member order.
  void member_predictions(double t, Predictions& out, const CommandHistory* commands = nullptr) const noexcept {
    predict(MemberQuery{t, commands}, out);
  }

  [[nodiscard]] const Bank& bank() const noexcept { return bank_; }
  [[nodiscard]] const Mixer& mixer() const noexcept { return mixer_; }
  /// Mixture weights (members × dof) and the member carrying the most weight on DOF j.
  [[nodiscard]] const typename Mixer::Weights& weights() const noexcept { return mixer_.weights(); }
  [[nodiscard]] int leader(int j = 0) const noexcept { return mixer_.leader(j); }
  [[nodiscard]] std::int64_t received() const noexcept { return received_; }
  [[nodiscard]] const Params& params() const noexcept { return p_; }

 private:
  /// The time the mixture is evaluated at for an output at t: the lead time with the output's ξ.
  double output_time(double t) const noexcept { return lead_time(bank_.last_source_time(), p_.xi, t); }
  void predict(const MemberQuery& q, Predictions& out) const noexcept {
    bank_.predict(q, out);
    p_.limits.apply_to(out);
    for (Eigen::Index i = 0; i < out.size(); ++i)  // a diverged member must not poison the mixture
      if (!std::isfinite(static_cast<double>(out(i)))) out(i) = bank_.last_sample()[i / out.rows()];
  }

  Params p_;
  Bank bank_;
  Mixer mixer_;
  Predictions pred_;
  mutable Predictions scratch_;
  Sample cached_, safe_, y_;
  double cached_t_ = 0.0;
  std::int64_t received_ = 0;
};

}  // namespace phaselead
