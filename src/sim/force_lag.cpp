#include "sim/force_lag.hpp"

#include <algorithm>
#include <cmath>

namespace phaselead::tools::sim {
namespace {

// Σ xs[i]·ys[i], i < n, in four partial sums (i mod 4) added as (s0 + s1) + (s2 + s3).
double dot4(const double* xs, const double* ys, long n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  long i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += xs[i] * ys[i];
    s1 += xs[i + 1] * ys[i + 1];
    s2 += xs[i + 2] * ys[i + 2];
    s3 += xs[i + 3] * ys[i + 3];
  }
  for (; i < n; ++i) s0 += xs[i] * ys[i];
  return (s0 + s1) + (s2 + s3);
}

// dot4 for four lags at once: out[j] = dot4(xs - j, ys, n), each lag's sums in dot4's order (so
// the same bits), sharing the loads of ys and keeping 16 independent chains of additions.
void dot4_four_lags(const double* xs, const double* ys, long n, double out[4]) {
  double s[4][4] = {};
  long i = 0;
  for (; i + 4 <= n; i += 4) {
    const double y0 = ys[i], y1 = ys[i + 1], y2 = ys[i + 2], y3 = ys[i + 3];
    for (int j = 0; j < 4; ++j) {
      const double* xj = xs - j + i;
      s[j][0] += xj[0] * y0;
      s[j][1] += xj[1] * y1;
      s[j][2] += xj[2] * y2;
      s[j][3] += xj[3] * y3;
    }
  }
  for (int j = 0; j < 4; ++j) {
    for (long r = i; r < n; ++r) s[j][0] += xs[r - j] * ys[r];
    out[j] = (s[j][0] + s[j][1]) + (s[j][2] + s[j][3]);
  }
}

}  // namespace

// O(n) per lag: Σx² and Σy² over each lag's range from prefix sums, Σxy with four partial sums;
// four consecutive lags over the same range of y share one pass.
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
  // y(t) vs x(t − k·dt): i in [a, b) with j = i − k in [0, nx).
  const auto range = [&](long k, long& a, long& b) {
    a = std::max(static_cast<long>(i0), k);
    b = std::min(static_cast<long>(i1), nx + k);
  };
  double best = -1e300;
  long arg = 0;
  const auto consider = [&](long k, long a, long b, double sxy) {
    const double sxx = px[static_cast<std::size_t>(b - k - jx0)] - px[static_cast<std::size_t>(a - k - jx0)];
    const double syy = py[static_cast<std::size_t>(b) - i0] - py[static_cast<std::size_t>(a) - i0];
    const double c = (sxx > 0 && syy > 0) ? sxy / std::sqrt(sxx * syy) : -1e300;
    if (c > best) { best = c; arg = k; }
  };
  for (long k = lo; k <= hi;) {
    long a, b;
    range(k, a, b);
    long a3, b3;
    range(k + 3, a3, b3);
    if (k + 3 <= hi && a < b && a3 == a && b3 == b) {  // the ranges are monotone in k: k..k+3 share [a, b)
      double sxy[4];
      dot4_four_lags(x.data() + (a - k), y.data() + a, b - a, sxy);
      for (int j = 0; j < 4; ++j) consider(k + j, a, b, sxy[j]);
      k += 4;
      continue;
    }
    if (a < b) consider(k, a, b, dot4(x.data() + (a - k), y.data() + a, b - a));
    ++k;
  }
  return static_cast<double>(arg) * dt;
}

}  // namespace phaselead::tools::sim
