#pragma once
// The improved method's pose solve per leg: one X_body_leg over every visible corner of both
// tags of the leg's attachment and of every camera that sees them (spec/system.md section 5).
#include <array>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

/// One observed tag corner: the corner in the leg frame (X_leg_tag * corner), the camera's
/// X_cam_body, and the corner's undistorted normalised image coordinates.
struct CornerObservation {
  Vec3 p_leg_corner = Vec3::Zero();
  Pose3 X_cam_body = Pose3::Identity();
  Vec2 uv_normalized = Vec2::Zero();
};

/// A fixed-capacity set of corner observations (4 cameras x 2 tags x 4 corners fit twice).
struct CornerSet {
  static constexpr int kCapacity = 64;
  std::array<CornerObservation, kCapacity> corners{};
  int size = 0;
  /// False (and nothing added) when full.
  bool add(const CornerObservation& c);
  void clear() { size = 0; }
};

struct JointSolveResult {
  Pose3 X_body_leg = Pose3::Identity();
  double rms_normalized = 0.0;  // RMS reprojection error, normalised image units
  int iterations = 0;
  bool converged = false;
};

/// d r / d [omega, delta_t] of one corner: 2 residuals (normalised image units) by the step
/// joint_solve_leg takes, omega (rad) and delta_t (m) in the body frame.
using CornerJacobian = Eigen::Matrix<double, 2, 6>;

/// The reprojection residual r of one corner at X_body_leg, in normalised image coordinates:
/// (x / z, y / z) of X_cam_body * X_body_leg * p_leg_corner, minus uv_normalized; and, when J
/// is given, its analytic Jacobian with respect to the step R <- exp(omega) R,
/// t <- t + delta_t. False (r and J not written) when the corner is not in front of the camera
/// (z <= 1e-6 m). What joint_solve_leg's normal equations are built from.
bool corner_residual(const CornerObservation& c, const Pose3& X_body_leg, Vec2& r,
                     CornerJacobian* J = nullptr);

/// Minimises the sum of squared reprojection errors (normalised coordinates) of every corner
/// through X_cam_body * X_body_leg * p_leg_corner over the 6 dof of X_body_leg, by
/// Levenberg-Marquardt on SE(3) (left perturbation in the body frame, analytic Jacobian,
/// fixed-size normal equations: no allocation). Needs at least 3 corners.
JointSolveResult joint_solve_leg(const CornerSet& corners, const Pose3& X_body_leg_init,
                                 int max_iterations = 30);

}  // namespace canefollow
