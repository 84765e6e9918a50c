#pragma once
// What a predictor bank hands its members (bank_member.hpp): the bank-wide settings at
// construction, a sample with its context on receive, a query with its context on predict, and
// the vocabulary of the horizon form a member's prediction collapses into (mixture_layout.hpp).
//
// The contexts carry more than (y, t_s) for members that model the remote side instead of
// extrapolating the signal: a member predicting the follower's force from a model of the
// follower's loop and contact needs the follower's reported state with each sample and the
// leader's own recent commands when it predicts (members/model_member.hpp; a leader keeps them in
// a CommandWindow, command_window.hpp). Members that only extrapolate ignore them; the pointers
// may be null (the bank's callers pass what they have: the leader station both, offline tools
// neither).
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>

#include "phaselead/core/gain_params.hpp"
#include "phaselead/core/harmonic_grid.hpp"

namespace phaselead {

/// Settings every member of a bank shares.
struct BankSettings {
  double update_dt = 1e-3;  ///< [s] source sample period (every sample updates every member)
  GainUpdate update = GainUpdate::kRotating;  ///< R-BMFLC gain mode
};

/// The remote side's state reported with a sample (e.g. the follower's with its force).
struct RemoteState {
  std::span<const double> position;  ///< per DOF, at the sample's source time t_s
  std::span<const double> velocity;  ///< per DOF (empty: not reported)
  /// [µs] source (leader) time of the command the remote side was tracking at t_s, on the same
  /// clock as CommandHistory::utimes (kUnknownCommand: none, e.g. it was holding).
  std::int64_t command_utime = kUnknownCommand;
  static constexpr std::int64_t kUnknownCommand = -1;
};

/// The receiver's own recent commands (e.g. the leader's sent positions), oldest first.
struct CommandHistory {
  std::span<const std::int64_t> utimes;  ///< [µs] ascending
  std::span<const double> positions;     ///< utimes.size() × dof, command k at [k * dof, (k + 1) * dof)
  std::span<const double> velocities;    ///< same layout (empty: not kept)
  int dof = 1;
};

/// One received sample: y taken at source time ts, with what the remote side reported (or null).
template <class Y>
struct MemberSample {
  const Y& y;
  double ts;
  const RemoteState* remote = nullptr;
};

/// A prediction request for receiver time t (horizon τ = t − t_s of the member's newest sample),
/// with the receiver's own recent commands (or null). With a phase lead ξ ≠ 1 (adaptive_compensator.hpp)
/// t is the lead time t_s + ξ (t_now − t_s) and `now` the receiver's actual time t_now: a member that
/// predicts the remote side's state from a model (members/model_member.hpp) has no lag for ξ to
/// over- or under-compensate and predicts for `now` (NaN: t is the actual time).
struct MemberQuery {
  double t;
  const CommandHistory* commands = nullptr;
  double now = std::numeric_limits<double>::quiet_NaN();
  [[nodiscard]] double actual_time() const noexcept { return std::isnan(now) ? t : now; }
};

/// One bank row: the member's prediction on every DOF.
template <typename Scalar, int Dof>
using MemberRow = typename Eigen::Matrix<Scalar, Eigen::Dynamic, Dof>::RowXpr;

/// Which shared coefficient blocks a member's horizon form uses (known from its parameters
/// alone, so that source and receiver build the same layout).
struct HorizonShape {
  std::optional<HarmonicGrid> harmonics;  ///< a harmonic block on this grid ...
  double xi = 1.0;                        ///< ... evaluated at kernel time t_s + ξ τ
  double damping_s = 0.0;                 ///< > 0: a saturating term b (1 − e^(−τ/τ_d)), τ_d [s]
};

/// A member's prediction on one DOF as a function of the horizon τ = t − t_s:
///     hᵀ X(t_s + ξ τ) + c0 + c1 τ + c2 τ² + b (1 − e^(−τ/τ_d)),
/// h the member's N harmonic weights on that DOF (null without a harmonic block).
template <typename Scalar>
struct HorizonTerms {
  const Scalar* harmonics = nullptr;
  double c0 = 0.0, c1 = 0.0, c2 = 0.0;
  double b = 0.0;
};

}  // namespace phaselead
