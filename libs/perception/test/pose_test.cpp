// Tests of the per-tag pose (spec/system.md section 3, item 1; section 2 tag frame).
#include "canefollow/perception/pose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace canefollow {
namespace {

CameraConfig pinhole() {
  CameraConfig c;  // defaults: 640x480, fx = fy = 420, cx = 319.5, cy = 239.5, no distortion
  return c;
}

CameraConfig distorted() {
  CameraConfig c = pinhole();
  c.distortion = {-0.28, 0.09, 0.0012, -0.0008, -0.012};  // a typical wide-angle lens
  return c;
}

TagDetection detection_from_pose(const Pose3& X_cam_tag, const CameraConfig& camera,
                                 double size_m) {
  std::vector<Vec3> p_cam;
  for (const Vec3& p : tag_object_corners(size_m)) p_cam.push_back(X_cam_tag * p);
  const std::vector<Vec2> px = project_to_pixels(p_cam, camera);
  TagDetection d;
  d.camera = 0;
  d.tag_id = 7;
  for (size_t i = 0; i < 4; ++i) d.corners_px[i] = px[i];
  return d;
}

double rotation_angle_between(const Mat3& a, const Mat3& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(TagObjectCorners, AreInTheAprilTagLibraryOrder) {
  // apriltag_pose.c: (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2), z = 0.
  const auto c = tag_object_corners(0.04);
  EXPECT_EQ(c[0], Vec3(-0.02, 0.02, 0.0));
  EXPECT_EQ(c[1], Vec3(0.02, 0.02, 0.0));
  EXPECT_EQ(c[2], Vec3(0.02, -0.02, 0.0));
  EXPECT_EQ(c[3], Vec3(-0.02, -0.02, 0.0));
}

TEST(ProjectToPixels, MatchesThePinholeModelByHand) {
  // u = fx x / z + cx = 420 * 0.1 + 319.5 = 361.5; v = 420 * 0.05 + 239.5 = 260.5.
  const auto px = project_to_pixels({Vec3(0.1, 0.05, 1.0)}, pinhole());
  ASSERT_EQ(px.size(), 1u);
  EXPECT_NEAR(px[0].x(), 361.5, 1e-9);
  EXPECT_NEAR(px[0].y(), 260.5, 1e-9);
}

TEST(ProjectToPixels, PointsBehindTheCameraAreNaN) {
  const auto px = project_to_pixels(
      {Vec3(0.1, 0.0, -1.0), Vec3(0.0, 0.0, 0.0), Vec3(0.0, 0.0, 2.0)}, pinhole());
  EXPECT_TRUE(std::isnan(px[0].x()));
  EXPECT_TRUE(std::isnan(px[1].y()));
  EXPECT_NEAR(px[2].x(), 319.5, 1e-12);
}

TEST(UndistortToNormalized, InvertsTheDistortedProjection) {
  const CameraConfig cam = distorted();
  std::vector<Vec3> p_cam{Vec3(0.3, -0.2, 1.0), Vec3(-0.5, 0.35, 1.0), Vec3(0.0, 0.0, 1.0)};
  const auto px = project_to_pixels(p_cam, cam);
  // With k1 = -0.28 the corner point moves by tens of pixels, so this is not trivial.
  EXPECT_GT(std::abs(px[1].x() - (cam.fx * -0.5 + cam.cx)), 10.0);
  const auto n = undistort_to_normalized(px, cam);
  for (size_t i = 0; i < p_cam.size(); ++i) {
    EXPECT_NEAR(n[i].x(), p_cam[i].x(), 1e-9);
    EXPECT_NEAR(n[i].y(), p_cam[i].y(), 1e-9);
  }
}

TEST(SolveTagPose, FrontalTagGivesIdentityRotationAndPositiveDepth) {
  // A tag squarely facing the camera, 0.5 m ahead on the optical axis: by the tag frame of
  // spec/system.md section 2 (x right, y down, z into the tag) R_cam_tag = I.
  Pose3 X = Pose3::Identity();
  X.translation() = Vec3(0.0, 0.0, 0.5);
  const CameraConfig cam = pinhole();
  const TagDetection d = detection_from_pose(X, cam, 0.04);
  // Corner 0 is bottom-left as printed: left of and below the centre in the image
  // (u = 319.5 - 420 * 0.02 / 0.5 = 302.7, v = 239.5 + 16.8 = 256.3).
  EXPECT_NEAR(d.corners_px[0].x(), 302.7, 1e-9);
  EXPECT_NEAR(d.corners_px[0].y(), 256.3, 1e-9);
  const TagPose pose = solve_tag_pose(d, cam, 0.04);
  ASSERT_GE(pose.n_solutions, 1);
  const Pose3& best = pose.solutions[0].X_cam_tag;
  EXPECT_LT(rotation_angle_between(best.linear(), Mat3::Identity()), 1e-6);
  EXPECT_NEAR(best.translation().x(), 0.0, 1e-9);
  EXPECT_NEAR(best.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(best.translation().z(), 0.5, 1e-9);
  EXPECT_GT(best.translation().z(), 0.0);
  EXPECT_LT(pose.solutions[0].reproj_err_px, 1e-6);
}

TEST(SolveTagPose, ReturnsBothPlanarSolutionsBestFirstWithTheirErrors) {
  // Tilted 35 deg about the camera's y axis, off-axis: the two IPPE solutions differ, the
  // true one reprojects exactly and the mirrored one does not.
  Pose3 X = Pose3::Identity();
  X.linear() = Eigen::AngleAxisd(35.0 * M_PI / 180.0, Vec3::UnitY()).toRotationMatrix();
  X.translation() = Vec3(0.05, -0.03, 0.6);
  const CameraConfig cam = pinhole();
  const TagPose pose = solve_tag_pose(detection_from_pose(X, cam, 0.04), cam, 0.04);
  ASSERT_EQ(pose.n_solutions, 2);
  EXPECT_LT(pose.solutions[0].reproj_err_px, 1e-6);
  EXPECT_GT(pose.solutions[1].reproj_err_px, pose.solutions[0].reproj_err_px);
  EXPECT_GT(pose.solutions[1].reproj_err_px, 1e-4);
  EXPECT_LT(rotation_angle_between(pose.solutions[0].X_cam_tag.linear(), X.linear()), 1e-6);
  // The other solution is the flip: a clearly different rotation.
  EXPECT_GT(rotation_angle_between(pose.solutions[1].X_cam_tag.linear(), X.linear()), 0.1);
  EXPECT_EQ(pose.detection.tag_id, 7);
}

void expect_round_trip(const CameraConfig& cam, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-0.9, 0.9);
  std::uniform_real_distribution<double> lateral(-0.15, 0.15);
  std::uniform_real_distribution<double> depth(0.25, 1.2);
  for (int trial = 0; trial < 50; ++trial) {
    Pose3 X = Pose3::Identity();
    const double roll = angle(rng);
    const double pitch = angle(rng);
    const double yaw = angle(rng);
    X.linear() = rotation_from_rpy(roll, pitch, yaw);
    const double x = lateral(rng);
    const double y = lateral(rng);
    X.translation() = Vec3(x, y, depth(rng));
    const TagPose pose = solve_tag_pose(detection_from_pose(X, cam, 0.04), cam, 0.04);
    ASSERT_GE(pose.n_solutions, 1) << "trial " << trial;
    const Pose3& best = pose.solutions[0].X_cam_tag;
    EXPECT_LT(rotation_angle_between(best.linear(), X.linear()), 1e-6) << "trial " << trial;
    EXPECT_LT((best.translation() - X.translation()).norm(), 1e-6) << "trial " << trial;
    EXPECT_LT(pose.solutions[0].reproj_err_px, 1e-6) << "trial " << trial;
  }
}

TEST(SolveTagPose, SyntheticProjectionRoundTripsWithin1e6) {
  expect_round_trip(pinhole(), 11);
}

TEST(SolveTagPose, DistortedCornersAreUndistortedBeforeSolving) {
  expect_round_trip(distorted(), 12);
}

TEST(SolveTagPose, ReprojectionErrorIsInRawPixels) {
  // Shift only corner 0 of an exact frontal detection by 2 px: no pose explains it, and the
  // RMS error in raw pixels is of the order of a pixel (at most 2 / sqrt(4) = 1 px, the error
  // of the true pose; well above 0.1 px). In normalised units it would be ~0.005.
  Pose3 X = Pose3::Identity();
  X.translation() = Vec3(0.0, 0.0, 0.5);
  const CameraConfig cam = distorted();
  TagDetection d = detection_from_pose(X, cam, 0.04);
  d.corners_px[0].x() += 2.0;
  const TagPose pose = solve_tag_pose(d, cam, 0.04);
  ASSERT_GE(pose.n_solutions, 1);
  EXPECT_GT(pose.solutions[0].reproj_err_px, 0.1);
  EXPECT_LE(pose.solutions[0].reproj_err_px, 1.0 + 1e-9);
}

TEST(SolveTagPose, NonFiniteCornersGiveNoSolution) {
  TagDetection d;
  d.corners_px[2] = Vec2(std::nan(""), 1.0);
  EXPECT_EQ(solve_tag_pose(d, pinhole(), 0.04).n_solutions, 0);
}

}  // namespace
}  // namespace canefollow
