// The test helpers themselves: CompareMatrices (absolute + relative tolerance) and
// EXPECT_THROW_MESSAGE fail when they should and pass when they should.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "compare.hpp"
#include "expect_throw_message.hpp"

using phaselead::testing::CompareMatrices;

TEST(TestHelpers, CompareMatricesAbsoluteAndRelative) {
  Eigen::Vector3d a(1.0, 1000.0, -2.0), b(1.0 + 1e-10, 1000.0 + 1e-7, -2.0);
  EXPECT_TRUE(CompareMatrices(a, b, 2e-7));
  EXPECT_FALSE(CompareMatrices(a, b, 1e-9));
  EXPECT_TRUE(CompareMatrices(a, b, 1e-9, 1e-9));  // 1e-7 on 1000 is 1e-10 relative
  const auto r = CompareMatrices(a, b, 1e-12);
  EXPECT_NE(std::string(r.message()).find("element (1, 0)"), std::string::npos) << r.message();
  EXPECT_FALSE(CompareMatrices(a, Eigen::Vector2d(1, 2), 1.0));
  Eigen::Vector2d n(1.0, std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(CompareMatrices(n, n, 1.0)) << "NaN never compares equal";
  Eigen::Vector2d inf(1.0, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(CompareMatrices(inf, inf, 0.0));
}

namespace {
void throws(const char* what) { throw std::invalid_argument(what); }
void silent() {}
}  // namespace

TEST(TestHelpers, ExpectThrowMessage) {
  EXPECT_THROW_MESSAGE(throws("bad value 3"), std::invalid_argument, "value 3");
  EXPECT_THROW_MESSAGE(throws("bad value 3"), std::exception, "bad");  // a base class catches too
  EXPECT_NONFATAL_FAILURE(EXPECT_THROW_MESSAGE(throws("bad value 3"), std::invalid_argument, "value 4"), "lacks");
  EXPECT_NONFATAL_FAILURE(EXPECT_THROW_MESSAGE(silent(), std::invalid_argument, "x"), "did not throw");
  EXPECT_NONFATAL_FAILURE(EXPECT_THROW_MESSAGE(throws("two\nlines"), std::invalid_argument, "two"), "multi-line");
}
