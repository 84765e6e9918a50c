#pragma once
// CompareMatrices-style helper (cf. Drake): element-wise |a - b| <= abs_tol + rel_tol * max(|a|, |b|),
// with a failure message naming the worst element, its values and both tolerances.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace phaselead::testing {

template <typename A, typename B>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                           double abs_tol, double rel_tol = 0.0) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "size mismatch: " << a.rows() << "x" << a.cols() << " vs " << b.rows()
                                         << "x" << b.cols();
  double worst = -1.0;  // excess over the allowed difference
  Eigen::Index wr = 0, wc = 0;
  for (Eigen::Index c = 0; c < a.cols(); ++c)
    for (Eigen::Index r = 0; r < a.rows(); ++r) {
      const double x = static_cast<double>(a(r, c)), y = static_cast<double>(b(r, c));
      if (!std::isfinite(x) || !std::isfinite(y)) {
        if (x == y) continue;  // the same infinity
        return ::testing::AssertionFailure() << "element (" << r << ", " << c << "): " << x << " vs " << y;
      }
      const double allowed = abs_tol + rel_tol * std::max(std::abs(x), std::abs(y));
      const double excess = std::abs(x - y) - allowed;
      if (excess > worst) {
        worst = excess;
        wr = r;
        wc = c;
      }
    }
  if (worst <= 0.0) return ::testing::AssertionSuccess();
  const double x = static_cast<double>(a(wr, wc)), y = static_cast<double>(b(wr, wc));
  std::ostringstream os;
  os.precision(17);
  os << "element (" << wr << ", " << wc << "): " << x << " vs " << y << ", |a - b| = " << std::abs(x - y)
     << " > abs_tol " << abs_tol << " + rel_tol " << rel_tol << " x " << std::max(std::abs(x), std::abs(y));
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace phaselead::testing
