#include "canefollow/fusion/person_estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace canefollow {
namespace {

// A fusion output in which the right leg was fixed at P_hc (the tracker needs one used leg).
FusionOutput output_at(const Pose2& P_body_hc) {
  FusionOutput out;
  out.P_hc_raw = out.P_ankles_raw = out.P_hc_filtered = P_body_hc;
  out.person_velocity = Vec3(0.25, -0.5, 0.125);
  out.legs[1].n_used = 1;
  out.legs[1].source = LegSource::kDetected;
  out.legs[1].z = P_body_hc;
  out.legs[1].velocity = Vec3(kNan, kNan, kNan);
  out.yaw_observed = true;
  return out;
}

TEST(PersonEstimator, ThePapersMethodActsOnTheLowPassedMidpointAndItsRate) {
  Config cfg;
  cfg.method = Method::kPaper;
  PersonEstimator est(cfg);
  EXPECT_FALSE(est.uses_tracker());
  const FusionOutput fused = output_at({0.35, 0.45, 0.1});
  const PersonEstimate e = est.update(1.0, 0.98, true, fused, false, RobotMotion{});
  EXPECT_EQ(e.P_body_person.x, 0.35);
  EXPECT_EQ(e.P_body_person.y, 0.45);
  EXPECT_EQ(e.P_body_person.theta, 0.1);
  EXPECT_EQ(e.rate_body, Vec3(0.25, -0.5, 0.125));
}

TEST(PersonEstimator, UnknownUntilTheTrackerHasAFix) {
  Config cfg;
  cfg.method = Method::kImproved;
  PersonEstimator est(cfg);
  ASSERT_TRUE(est.uses_tracker());
  FusionOutput fused = output_at({0.35, 0.45, 0.0});
  fused.legs[1].n_used = 0;  // no leg entered this tick's fix: no track yet
  const PersonEstimate e = est.update(1.0, 1.0, true, fused, false, RobotMotion{});
  EXPECT_TRUE(std::isnan(e.P_body_person.x));
  EXPECT_TRUE(std::isnan(e.rate_body.x()));
}

// A person walking along odom x at 1 m/s, 0.45 m to the left of a robot that stands at the
// odom origin but turns at wz = 0.5 rad/s (its measured twist; its pose held at identity so
// the body and odom frames agree at each fix). The tracker's velocity converges to (1, 0);
// the apparent rate in the body frame is d/dt p = u - v - wz x p, with v = 0 and
// wz x p = (-wz p_y, wz p_x): (1 + 0.5 * 0.45, 0 - 0.5 * p_x, 0 - 0.5) at the last fix.
TEST(PersonEstimator, TheApparentRateIsTheGroundVelocityMinusTheRobotsOwnMotion) {
  Config cfg;
  cfg.method = Method::kImproved;
  PersonEstimator est(cfg);
  RobotMotion robot;
  robot.twist_body_meas = {0.0, 0.0, 0.5};
  PersonEstimate e;
  double x_m = 0.0;
  for (int k = 0; k <= 600; ++k) {  // 5 s at 120 Hz
    const double t_s = k / 120.0;
    x_m = -2.0 + t_s;
    e = est.update(t_s, t_s, true, output_at({x_m, 0.45, 0.0}), false, robot);
  }
  ASSERT_TRUE(std::isfinite(e.P_body_person.x));
  EXPECT_NEAR(e.P_body_person.x, x_m, 0.01);
  EXPECT_NEAR(e.P_body_person.y, 0.45, 0.01);
  EXPECT_NEAR(est.tracker().velocity().x(), 1.0, 0.01);
  EXPECT_NEAR(e.rate_body.x(), 1.0 + 0.5 * 0.45, 0.01);
  EXPECT_NEAR(e.rate_body.y(), -0.5 * x_m, 0.01);
  EXPECT_NEAR(e.rate_body.z(), est.tracker().heading_rate_radps() - 0.5, 1e-12);
}

}  // namespace
}  // namespace canefollow
