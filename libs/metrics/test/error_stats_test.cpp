#include "canefollow/metrics/error_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace canefollow {
namespace {

TEST(ErrorAccumulator, MeansAndRmsOfHandPickedErrors) {
  ErrorAccumulator acc;
  acc.add(0.03, -0.04, deg_to_rad(10.0));   // |e_xy| = 0.05 (3-4-5 triangle)
  acc.add(-0.06, 0.08, deg_to_rad(-20.0));  // |e_xy| = 0.10
  const ErrorStats s = acc.stats();
  EXPECT_EQ(s.samples, 2u);
  EXPECT_NEAR(s.x_mean_abs_m, 0.045, 1e-12);      // (0.03 + 0.06) / 2
  EXPECT_NEAR(s.y_mean_abs_m, 0.06, 1e-12);       // (0.04 + 0.08) / 2
  EXPECT_NEAR(s.theta_mean_abs_deg, 15.0, 1e-9);  // (10 + 20) / 2
  EXPECT_NEAR(s.xy_mean_m, 0.075, 1e-12);         // (0.05 + 0.10) / 2
  EXPECT_NEAR(s.x_rms_m, std::sqrt((0.0009 + 0.0036) / 2.0), 1e-12);
  EXPECT_NEAR(s.theta_rms_deg, std::sqrt((100.0 + 400.0) / 2.0), 1e-9);
}

TEST(ErrorAccumulator, SkipsNonFiniteSamplesAndReportsNanWhenEmpty) {
  ErrorAccumulator acc;
  acc.add(std::nan(""), 0.0, 0.0);
  EXPECT_EQ(acc.skipped(), 1u);
  EXPECT_TRUE(std::isnan(acc.stats().xy_mean_m));
}

TEST(FollowingError, IsTargetMinusPoseWithWrappedAngle) {
  const Pose2 e = following_error({0.35, 0.45, 0.0}, {0.40, 0.40, deg_to_rad(350.0)});
  EXPECT_NEAR(e.x, -0.05, 1e-12);  // person 5 cm further ahead than the target: e_x < 0
  EXPECT_NEAR(e.y, 0.05, 1e-12);
  EXPECT_NEAR(e.theta, deg_to_rad(10.0), 1e-12);  // 0 - 350 deg wraps to +10 deg
}

}  // namespace
}  // namespace canefollow
