#include "sim/force_lag.hpp"

#include <algorithm>
#include <cmath>

namespace phaselead::tools::sim {

// O(n) per lag: Σx² and Σy² over each lag's range from prefix sums, Σxy with four partial sums.
double best_lag(const std::vector<double>& x, const std::vector<double>& y, std::size_t i0, std::size_t i1,
                double dt) {
  const long lo = std::lround(-0.1 / dt), hi = std::lround(0.25 / dt);
  const long nx = static_cast<long>(x.size());
  i1 = std::min(i1, y.size());
  if (i0 >= i1) return 0.0;
  // Prefix sums of squares over the samples any lag touches: x on [jx0, jx1), y on [i0, i1).
  const long jx0 = std::max(0L, static_cast<long>(i0) - hi), jx1 = std::min(nx, static_cast<long>(i1) - lo);
  if (jx0 >= jx1) return 0.0;
  std::vector<double> px(static_cast<std::size_t>(jx1 - jx0) + 1, 0.0), py(i1 - i0 + 1, 0.0);
  for (long j = jx0; j < jx1; ++j) px[static_cast<std::size_t>(j - jx0 + 1)] = px[static_cast<std::size_t>(j - jx0)] + x[static_cast<std::size_t>(j)] * x[static_cast<std::size_t>(j)];
  for (std::size_t i = i0; i < i1; ++i) py[i - i0 + 1] = py[i - i0] + y[i] * y[i];
  double best = -1e300;
  long arg = 0;
  for (long k = lo; k <= hi; ++k) {
    // y(t) vs x(t − k·dt): i in [a, b) with j = i − k in [0, nx).
    const long a = std::max(static_cast<long>(i0), k), b = std::min(static_cast<long>(i1), nx + k);
    if (a >= b) continue;
    const double* xs = x.data() + (a - k);
    const double* ys = y.data() + a;
    const long n = b - a;
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    long i = 0;
    for (; i + 4 <= n; i += 4) {
      s0 += xs[i] * ys[i];
      s1 += xs[i + 1] * ys[i + 1];
      s2 += xs[i + 2] * ys[i + 2];
      s3 += xs[i + 3] * ys[i + 3];
    }
    for (; i < n; ++i) s0 += xs[i] * ys[i];
    const double sxy = (s0 + s1) + (s2 + s3);
    const double sxx = px[static_cast<std::size_t>(b - k - jx0)] - px[static_cast<std::size_t>(a - k - jx0)];
    const double syy = py[static_cast<std::size_t>(b) - i0] - py[static_cast<std::size_t>(a) - i0];
    const double c = (sxx > 0 && syy > 0) ? sxy / std::sqrt(sxx * syy) : -1e300;
    if (c > best) { best = c; arg = k; }
  }
  return static_cast<double>(arg) * dt;
}

}  // namespace phaselead::tools::sim
