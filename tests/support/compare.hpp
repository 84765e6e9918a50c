#pragma once
// CompareMatrices-style helper (cf. Drake): max-abs difference with a readable failure message.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>

namespace phaselead::testing {

template <typename A, typename B>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "size mismatch: " << a.rows() << "x" << a.cols() << " vs " << b.rows()
                                         << "x" << b.cols();
  const double err = (a.template cast<double>() - b.template cast<double>()).cwiseAbs().maxCoeff();
  if (err <= tol) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os << "max |a - b| = " << err << " > tol " << tol;
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace phaselead::testing
