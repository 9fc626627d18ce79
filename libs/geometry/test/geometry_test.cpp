#include "canefollow/geometry/geometry.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace canefollow {
namespace {

TEST(WrapAngle, MapsIntoHalfOpenPiInterval) {
  EXPECT_NEAR(wrap_angle(3.0 * kPi / 2.0), -kPi / 2.0, 1e-12);  // 270 deg is -90 deg
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);                    // -pi maps to +pi
  EXPECT_NEAR(wrap_angle(kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.1 + 4.0 * kPi), 0.1, 1e-12);
}

TEST(RotationFromRpy, IsRzRyRxInThatOrder) {
  // Yaw 90 deg then nothing else maps body x to body y.
  const Mat3 R = rotation_from_rpy(0.0, 0.0, deg_to_rad(90.0));
  EXPECT_TRUE((R * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
  // Roll -90, yaw -90 is a camera looking forward in OpenCV convention: camera z (optical
  // axis) = body x, camera x (right) = body -y, camera y (down) = body -z.
  const Mat3 R_body_cam = rotation_from_rpy(deg_to_rad(-90.0), 0.0, deg_to_rad(-90.0));
  EXPECT_TRUE(R_body_cam.col(2).isApprox(Vec3::UnitX(), 1e-12));
  EXPECT_TRUE(R_body_cam.col(0).isApprox(-Vec3::UnitY(), 1e-12));
  EXPECT_TRUE(R_body_cam.col(1).isApprox(-Vec3::UnitZ(), 1e-12));
}

TEST(YawZyx, RecoversYawOfRzRyRx) {
  const Mat3 R = rotation_from_rpy(0.2, -0.3, 2.5);
  EXPECT_NEAR(yaw_zyx(R), 2.5, 1e-12);
}

TEST(Pose2, ComposeWithInverseIsIdentity) {
  const Pose2 X_AB{1.0, -2.0, 0.7};
  const Pose2 I = compose(X_AB, inverse(X_AB));
  EXPECT_NEAR(I.x, 0.0, 1e-12);
  EXPECT_NEAR(I.y, 0.0, 1e-12);
  EXPECT_NEAR(I.theta, 0.0, 1e-12);
  // A point 1 m ahead of a frame turned 90 deg at (1, 0) is at (1, 1).
  const Vec2 p = transform_point(Pose2{1.0, 0.0, kPi / 2.0}, Vec2{1.0, 0.0});
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 1.0, 1e-12);
}

TEST(CircularMean, IsRightAcrossPlusMinusPi) {
  // 179 deg and -179 deg average to 180 deg; the arithmetic mean would give 0.
  const std::vector<double> a{deg_to_rad(179.0), deg_to_rad(-179.0)};
  EXPECT_NEAR(std::abs(circular_mean(a)), kPi, 1e-9);
  EXPECT_TRUE(std::isnan(circular_mean(std::vector<double>{})));
  EXPECT_TRUE(std::isnan(circular_mean(std::vector<double>{0.0, kPi})));
}

TEST(UnwrapNear, PicksTheClosestBranch) {
  EXPECT_NEAR(unwrap_near(deg_to_rad(-179.0), deg_to_rad(179.0)), deg_to_rad(181.0), 1e-12);
}

}  // namespace
}  // namespace canefollow
