// The improved method's joint pose solve (joint_solve.cpp): its analytic Jacobian against a
// central finite difference, and the solve recovering a known leg pose from synthetic corners.
#include "canefollow/fusion/joint_solve.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "canefollow/fusion/tag_to_leg.hpp"
#include "canefollow/fusion/types.hpp"
#include "canefollow/perception/pose.hpp"
#include "synthetic_tags.hpp"

namespace canefollow {
namespace {

// The step joint_solve_leg takes (joint_solve.hpp): R <- exp(omega) R, t <- t + delta_t.
Pose3 stepped(const Pose3& X, const Eigen::Matrix<double, 6, 1>& delta) {
  Pose3 out = X;
  const Vec3 omega = delta.head<3>();
  if (omega.norm() > 0.0) {
    out.linear() =
        Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix() * X.linear();
  }
  out.translation() += delta.tail<3>();
  return out;
}

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
  return Eigen::AngleAxisd(angle(rng), axis).toRotationMatrix();
}

// Random corners as the solve sees them: a leg-frame corner within 0.15 m of the leg origin
// (a tag on a calf), the leg anywhere within 0.5 m of the body origin, and a camera placed so
// the corner is 0.3-1.0 m in front of it and within 26.6 deg of its axis (|x/z|, |y/z| <= 0.5).
// The observed uv is off the projection by up to 0.05, so the residual is not zero.
//
// Tolerance: along a unit step direction d (|d| = 1 in rad and m) the corner moves at
// |v| <= |R p| + 1 <= 0.26 + 1 m per unit step, and the leading term of the third derivative
// of x / z is 6 |v|^3 (|p_cam| / z) / z^3 <= 6 * 2.0 * 1.22 / 0.027 = 540. The central
// difference's truncation error is h^2 / 6 times that: 9e-9 at h = 1e-5; rounding adds
// about 1e-16 / h = 1e-11. 2e-8 bounds both (measured worst: 8.4e-10); a wrong term in J (a
// sign, a missing term of the projection's derivative, R for R^T) gives errors of the order
// of |J d|, 0.1-10.
TEST(CornerResidual, AnalyticJacobianMatchesACentralDifferenceAtRandomPoses) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(0.3, 1.0);
  constexpr double kStep = 1e-5;
  constexpr double kTolerance = 2e-8;
  double worst = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    CornerObservation c;
    c.p_leg_corner = 0.15 / std::sqrt(3.0) * Vec3(u(rng), u(rng), u(rng));
    Pose3 X_body_leg = Pose3::Identity();
    X_body_leg.linear() = random_rotation(rng);
    X_body_leg.translation() = 0.5 / std::sqrt(3.0) * Vec3(u(rng), u(rng), u(rng));
    const double z = depth(rng);
    const Vec3 p_cam(0.5 * z * u(rng), 0.5 * z * u(rng), z);
    c.X_cam_body.linear() = random_rotation(rng);
    c.X_cam_body.translation() = p_cam - c.X_cam_body.linear() * (X_body_leg * c.p_leg_corner);
    c.uv_normalized = Vec2(p_cam.x() / z, p_cam.y() / z) + 0.05 * Vec2(u(rng), u(rng));

    Vec2 r;
    CornerJacobian J;
    ASSERT_TRUE(corner_residual(c, X_body_leg, r, &J));
    Eigen::Matrix<double, 6, 1> d;
    for (int k = 0; k < 6; ++k) d[k] = u(rng);
    d.normalize();
    Vec2 r_plus, r_minus;
    ASSERT_TRUE(corner_residual(c, stepped(X_body_leg, kStep * d), r_plus));
    ASSERT_TRUE(corner_residual(c, stepped(X_body_leg, -kStep * d), r_minus));
    const Vec2 central = (r_plus - r_minus) / (2.0 * kStep);
    const double err = (J * d - central).cwiseAbs().maxCoeff();
    worst = std::max(worst, err);
    ASSERT_LT(err, kTolerance) << "trial " << trial << ": J d = " << (J * d).transpose()
                               << ", central difference " << central.transpose();
  }
  std::printf("[ measured ] worst |J d - central difference| = %.2e\n", worst);
}

TEST(CornerResidual, CornerBehindTheCameraIsRefused) {
  CornerObservation c;
  c.p_leg_corner = Vec3(0.0, 0.0, -0.5);  // the camera at the body origin looks along +z
  Vec2 r(7.0, 7.0);
  CornerJacobian J = CornerJacobian::Constant(7.0);
  EXPECT_FALSE(corner_residual(c, Pose3::Identity(), r, &J));
  EXPECT_EQ(r, Vec2(7.0, 7.0));
  EXPECT_EQ(J, CornerJacobian::Constant(7.0));
}

// The corners of the leg's tags as LegFusion feeds them to the solve: the leg's detections in
// every camera of cfg (test::synthetic_leg_detections, noiseless pixels through the cameras'
// distortion), undistorted back to normalised coordinates.
CornerSet synthetic_corners(const Config& cfg, Leg leg, const Pose3& X_body_leg) {
  CornerSet set;
  const std::array<Vec3, 4> p_tag = tag_object_corners(cfg.tags.size_m);
  for (const TagDetection& d : test::synthetic_leg_detections(cfg, leg, X_body_leg)) {
    const TagAssignment a = assign_tag(d.tag_id, cfg.tags);
    const Pose3 X_leg_tag = X_tag_leg(a.slot, cfg.side == Side::kLeft, cfg.person.calf_radius_m,
                                      cfg.attachment.l_t_m, cfg.attachment.d_t_m)
                                .inverse();
    const CameraConfig& cam = cfg.cameras[static_cast<std::size_t>(d.camera)];
    const std::vector<Vec2> uv =
        undistort_to_normalized({d.corners_px.begin(), d.corners_px.end()}, cam);
    for (std::size_t i = 0; i < 4; ++i) {
      set.add({X_leg_tag * p_tag[i], cam.X_body_cam().inverse(), uv[i]});
    }
  }
  return set;
}

double rotation_error_rad(const Pose3& a, const Pose3& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// Leg poses around the user's usual place (spec section 4: target (0.35, 0.45)), the start
// off the truth by up to 3 cm and 10 deg about a random axis (worse than a per-tag IPPE
// solution, the solve's usual start). The pixels are noiseless, so the solve must end at the
// floor set by double rounding through projection, distortion and OpenCV's undistortion: the
// solve stops when a step gains less than 1e-12 of the cost, so there is nothing else left.
// Measured: worst position 1.0e-12 m, rotation 5.4e-10 deg, reprojection RMS 1.5e-13. The
// bounds, 1e-8 m, 1e-6 deg and RMS 1e-9, are about 10^4 times that floor (room for another
// compiler, optimisation level or OpenCV build) and 10^6 below the start's error; a wrong
// Jacobian term leaves the solve short of the truth by far more than the bounds.
TEST(JointSolve, RecoversAKnownLegPoseFromSyntheticCorners) {
  Config cfg = default_config();
  cfg.method = Method::kImproved;
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_p = 0.0, worst_r = 0.0, worst_rms = 0.0;
  int solved = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Leg leg = trial % 2 == 0 ? Leg::kLeft : Leg::kRight;
    const Pose3 truth = pose_from_xyz_rpy(
        Vec3(0.35 + 0.10 * u(rng), 0.45 + 0.12 * u(rng), 0.30),
        Vec3(deg_to_rad(3.0) * u(rng), deg_to_rad(10.0) * u(rng), deg_to_rad(20.0) * u(rng)));
    const CornerSet corners = synthetic_corners(cfg, leg, truth);
    if (corners.size < 4) continue;  // no camera sees a whole tag
    ++solved;
    Eigen::Matrix<double, 6, 1> off;
    const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
    off.head<3>() = deg_to_rad(10.0) * std::abs(u(rng)) * axis;
    off.tail<3>() = 0.03 / std::sqrt(3.0) * Vec3(u(rng), u(rng), u(rng));
    const JointSolveResult res = joint_solve_leg(corners, stepped(truth, off));
    ASSERT_TRUE(res.converged) << "trial " << trial;
    const double dp = (res.X_body_leg.translation() - truth.translation()).norm();
    const double dr = rotation_error_rad(res.X_body_leg, truth);
    worst_p = std::max(worst_p, dp);
    worst_r = std::max(worst_r, dr);
    worst_rms = std::max(worst_rms, res.rms_normalized);
    EXPECT_LT(res.rms_normalized, 1e-9) << "trial " << trial;
    EXPECT_LT(dp, 1e-8) << "trial " << trial << ", " << corners.size << " corners";
    EXPECT_LT(dr, deg_to_rad(1e-6)) << "trial " << trial << ", " << corners.size << " corners";
  }
  // Most of these poses are in view of a camera; a change to the scene that hides them all
  // would leave nothing tested.
  EXPECT_GE(solved, 30);
  std::printf("[ measured ] %d solves: worst position %.2e m, rotation %.2e deg, rms %.2e\n",
              solved, worst_p, rad_to_deg(worst_r), worst_rms);
}

TEST(JointSolve, FewerThanThreeCornersLeaveTheStartUnchanged) {
  CornerSet set;
  set.add({Vec3::Zero(), Pose3(Eigen::Translation3d(0.0, 0.0, 1.0)), Vec2(0.1, 0.0)});
  set.add({Vec3(0.1, 0.0, 0.0), Pose3(Eigen::Translation3d(0.0, 0.0, 1.0)), Vec2(0.2, 0.0)});
  const Pose3 start(Eigen::Translation3d(0.05, 0.0, 0.0));
  const JointSolveResult res = joint_solve_leg(set, start);
  EXPECT_FALSE(res.converged);
  EXPECT_EQ(res.X_body_leg.matrix(), start.matrix());
  // Both corners project to x = 0.05 and 0.15 against 0.1 and 0.2: rms = 0.05 over 4 values
  // of which two are 0, so sqrt((0.05^2 + 0.05^2) / 4) = 0.0354.
  EXPECT_NEAR(res.rms_normalized, std::sqrt(0.005 / 4.0), 1e-12);
}

}  // namespace
}  // namespace canefollow
