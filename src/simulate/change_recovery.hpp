#pragma once
// How fast the force prediction recovers after the environment changes during a run
// ([environment] change_at_s, devices/viscoelastic_wall.hpp), for phaselead-sim's summary.
//
// Prediction error e(t) = f_compensated(t) - f_env(t): what the leader's predictor reflects
// against the environment force of the same tick (the one-port predicts the follower's force one
// delay ahead, so this is its error; with the compensator off it is the delayed force's).
//   window   the RMS of e over the window_s ending at a tick;
//   steady   the level the window RMS keeps to in steady operation: its `quantile` over the
//            steady_s before the change (compensator on throughout). Not the plain RMS over that
//            time: contact onsets lift a 0.1 s window well above the average even with no change
//            (Fig. 19 condition, 10 seeds, a "change" to the same wall: 2x the plain RMS reads
//            0.35 +- 0.28 s of recovery; 2x the 95th percentile 0.02 +- 0.04 s);
//   felt     the change can only show in contact: the first tick at or after change_at_s with
//            f_env > contact_n (the change itself when the follower is in contact then);
//   recovery the time from `felt` until the window RMS is within factor x steady and stays
//            there for hold_s (0: it never left); not recovered if that does not happen before
//            the run ends.
// Tools code (allocates); one add() per tick.
#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

namespace phaselead::tools::simulate {

struct ChangeRecoveryParams {
  double change_at_s = 0.0;  ///< [s] when the environment changes
  double dt = 1e-3;          ///< [s] tick
  double steady_s = 4.0;     ///< [s] window before the change the steady error is taken over
  double window_s = 0.1;     ///< [s] RMS window after the change
  double hold_s = 1.0;       ///< [s] how long the error must stay within
  double quantile = 0.95;    ///< the steady level: this quantile of the window RMS before the change
  double factor = 2.0;       ///< within factor x the steady level
  double contact_n = 1.0;    ///< [N] environment force that is contact
};

struct ChangeRecoveryResult {
  double steady_n = 0.0;      ///< [N] steady level (NaN: the compensator was not on for the whole steady window)
  double steady_rms_n = 0.0;  ///< [N] plain RMS of e over the steady window (for reference)
  double felt_after_s = 0.0;  ///< [s] from the change to the first contact after it (NaN: none)
  double recovery_s = 0.0;    ///< [s] from that contact (NaN: not recovered within the run)
  double peak_rms_n = 0.0;    ///< [N] largest window RMS after the change
};

class ChangeRecovery {
 public:
  explicit ChangeRecovery(const ChangeRecoveryParams& p);
  /// One tick: the environment force, the leader's reflected prediction, whether it was used.
  void add(double t, double f_env, double f_predicted, bool compensator_on);
  [[nodiscard]] ChangeRecoveryResult result() const;
  [[nodiscard]] nlohmann::json to_json() const;

 private:
  ChangeRecoveryParams p_;
  bool steady_ok_ = true;
  std::vector<double> sq_;   // e² per tick from change_at_s - steady_s - window_s on
  std::ptrdiff_t change_ = -1, steady_ = -1, felt_ = -1;  // indices into sq_
};

}  // namespace phaselead::tools::simulate
