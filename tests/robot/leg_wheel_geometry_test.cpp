#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include <wheg/robot/leg_wheel_geometry.hpp>

namespace wheg::kin {
namespace {

// Table II as printed, n = 3..8, in units of r. The third row is h_max - h_min.
constexpr std::array<double, 6> kStep{4.73, 3.41, 2.56, 2.00, 1.62, 1.35};
constexpr std::array<double, 6> kHmin{1.37, 1.71, 1.76, 1.74, 1.68, 1.63};
constexpr std::array<double, 6> kSpan{1.37, 0.71, 0.42, 0.27, 0.18, 0.13};

// A printed 2-decimal value is matched when it is the rounding of ours.
constexpr double kPrinted = 0.005 + 1e-9;

TEST(Geometry, ReproducesTableTwo) {
  int matched = 0;
  for (int i = 0; i < 6; ++i) {
    const int n = 3 + i;
    const auto g = leg_wheel_geometry(n, 1.0);
    SCOPED_TRACE(n);
    EXPECT_NEAR(g.step_length, kStep[i], kPrinted);
    EXPECT_NEAR(g.h_max - g.h_min, kSpan[i], kPrinted);
    matched += std::fabs(g.step_length - kStep[i]) <= kPrinted;
    matched += std::fabs(g.h_max - g.h_min - kSpan[i]) <= kPrinted;
    if (n == 6) {
      // facts.md 3.1: the table's 1.74 is a misprint; the formula gives 2 cos 30 deg.
      EXPECT_NEAR(g.h_min, std::sqrt(3.0), 1e-12);
      EXPECT_GT(std::fabs(g.h_min - kHmin[i]), kPrinted);
    } else {
      EXPECT_NEAR(g.h_min, kHmin[i], kPrinted);
      matched += std::fabs(g.h_min - kHmin[i]) <= kPrinted;
    }
  }
  EXPECT_EQ(matched, 17);
}

TEST(Geometry, ClosedFormsForSquareAndHexagon) {
  // n = 4: the chord of a quarter circle is sqrt(2) r; n = 6: the chord equals r.
  const auto sq = leg_wheel_geometry(4, 1.0);
  EXPECT_NEAR(sq.arc_length, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(sq.h_max, 1.0 + std::sqrt(2.0), 1e-12);
  const auto hex = leg_wheel_geometry(6, 1.0);
  EXPECT_NEAR(hex.arc_length, 1.0, 1e-12);
  EXPECT_NEAR(hex.step_length, 2.0, 1e-12);
}

TEST(Geometry, ScalesWithTheRadius) {
  for (int n = 2; n <= 12; ++n) {
    const auto unit = leg_wheel_geometry(n, 1.0);
    const auto big = leg_wheel_geometry(n, 0.065);
    EXPECT_NEAR(big.arc_length, 0.065 * unit.arc_length, 1e-15);
    EXPECT_NEAR(big.step_length, 0.065 * unit.step_length, 1e-15);
    EXPECT_NEAR(big.h_min, 0.065 * unit.h_min, 1e-15);
    EXPECT_NEAR(big.h_max, 0.065 * unit.h_max, 1e-15);
    EXPECT_LE(unit.h_min, unit.h_max);
  }
}

TEST(Geometry, FiveArcsMaximiseTheMinimumCentreHeight) {
  // The paper's reason for n = 5.
  const double five = leg_wheel_geometry(5, 1.0).h_min;
  for (int n = 3; n <= 12; ++n) {
    if (n != 5) {
      EXPECT_LT(leg_wheel_geometry(n, 1.0).h_min, five) << n;
    }
  }
}

}  // namespace
}  // namespace wheg::kin
