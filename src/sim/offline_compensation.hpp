#pragma once
// phaselead-compensate without its command line: parameter resolution and every predictor of
// SPEC §3's offline definition, so the tests run exactly what the tool runs.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "phaselead/compensation/adaptive_compensator.hpp"
#include "phaselead/compensation/baseline_predictors.hpp"
#include "phaselead/compensation/delay_compensator.hpp"
#include "phaselead/compensation/offline.hpp"

namespace phaselead::tools {

struct CompensateOptions {
  std::string input, output;        ///< CSV paths (the tool's command line)
  std::string mode = "one-port";       ///< one-port | two-port (R-BMFLC only)
  std::string predictor = "adaptive";  ///< adaptive | rbmflc | none | linear | kalman | lms
  std::string preset = "default", params, update;
  double delay_ms = 100.0, warmup_s = 3.0;
  std::optional<double> xi, f_min, f_max, df, lambda, alpha, rho_lambda, rho_alpha, window_s, delta;
  std::optional<int> decimation;
  LinearExtrapolationParams linear;
  KalmanPredictorParams kalman;
  double lms_mu = 0.005;  ///< normalised LMS step (baseline_predictors.hpp)
  bool compare = false, explain = false;
  OutputLimits limits;  ///< physical output limits, applied to every predictor
};

/// Predictor labels of `--compare` ("rbmflc <mode>" or the baseline's name), in print order.
/// (`--compare` also prints the adaptive default and each of its bank members, "member:<index>".)
inline constexpr std::array<const char*, 6> kComparedPredictors{"rbmflc one-port", "rbmflc two-port", "none",
                                                                "linear",          "kalman",          "lms"};

/// The adaptive default at sample period `dt` with the options' output limits.
AdaptiveParams adaptive_compensate_params(const CompensateOptions& o, double dt);

/// The adaptive default per the offline definition, recording per step the member carrying the
/// mixture (`leader`, the hold index before the first sample) and each member's mean weight.
OfflineResult run_adaptive_explained(const AdaptiveParams& a, const std::vector<double>& t,
                                     const std::vector<double>& y, int d, std::vector<double>& leader,
                                     std::vector<double>& mean_weight);

/// The R-BMFLC parameters for sample period `dt`: preset or file, then the overrides.
/// Throws ToolError for conflicting or out-of-range values.
CompensatorParams resolve_compensate_params(const CompensateOptions& o, double dt);

/// Gives the baseline predictors the compensation factor of `p` and validates them.
void prepare_baselines(CompensateOptions& o, const CompensatorParams& p);

/// Runs one predictor ("adaptive", "member:<index>" of its bank, "rbmflc" in `mode`, or a
/// baseline) per the offline definition with a delay of `d` samples, output limits applied.
OfflineResult run_offline_predictor(const std::string& name, const std::string& mode, const CompensateOptions& o,
                                    const CompensatorParams& p, const std::vector<double>& t,
                                    const std::vector<double>& y, int d);

}  // namespace phaselead::tools
