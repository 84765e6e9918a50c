#pragma once
// The lag of one force signal behind another (the simulator summary's "force_lag").
#include <cstddef>
#include <vector>

namespace phaselead::tools::sim {

/// Lag [s] of `y` behind `x` that maximises their correlation (positive: y lags x), searched
/// over [-0.1, 0.25] s on samples [i0, i1), terms with x outside its range left out.
double best_lag(const std::vector<double>& x, const std::vector<double>& y, std::size_t i0, std::size_t i1,
                double dt);

}  // namespace phaselead::tools::sim
