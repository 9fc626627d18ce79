#pragma once
// Frames, poses and angles shared by every library.
//
// Naming (Drake's monogram notation, spec/system.md section 2): X_AB is the pose of frame B
// in frame A, so p_A = X_AB * p_B and X_AC = X_AB * X_BC; R_AB a rotation, p_AB a position.
// SI units everywhere: metres, seconds, radians.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

namespace canefollow {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Pose3 = Eigen::Isometry3d;  // X_AB

inline constexpr double kPi = std::numbers::pi;
/// The one NaN of the project: an unknown value (an estimate before the first fix, a rate
/// that cannot be formed).
inline constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
inline constexpr double deg_to_rad(double deg) {
  return deg * kPi / 180.0;
}
inline constexpr double rad_to_deg(double rad) {
  return rad * 180.0 / kPi;
}

/// Wraps an angle to (-pi, pi].
double wrap_angle(double angle_rad);

/// R = Rz(yaw) * Ry(pitch) * Rx(roll), the convention of the config's `rpy_deg`.
Mat3 rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad);

/// A pose from a position and roll, pitch, yaw (R = Rz Ry Rx).
Pose3 pose_from_xyz_rpy(const Vec3& xyz_m, const Vec3& rpy_rad);

/// Rz(yaw) alone.
Mat3 rotation_z(double yaw_rad);

/// J_Theta of the paper (eqs. 7): the yaw of the ZYX Euler angles, atan2(R[1][0], R[0][0]).
double yaw_zyx(const Mat3& R);

/// A planar pose in some frame: position (m) and heading (rad). The leg state z = [x, y, theta]
/// of eqs. 5-11 is one, in the body frame.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};
/// An unknown planar pose.
inline constexpr Pose2 kNanPose2{kNan, kNan, kNan};

/// Composition of planar poses: X_AC = X_AB * X_BC.
Pose2 compose(const Pose2& X_AB, const Pose2& X_BC);
/// Inverse: X_BA from X_AB.
Pose2 inverse(const Pose2& X_AB);
/// p_A = X_AB * p_B.
Vec2 transform_point(const Pose2& X_AB, const Vec2& p_B);

/// Circular mean of angles, atan2(sum sin, sum cos); NaN for an empty span or when the
/// resultant vanishes (opposite angles).
double circular_mean(std::span<const double> angles_rad);

/// Unwraps `angle_rad` to the branch closest to `reference_rad` (for filtering angles).
double unwrap_near(double angle_rad, double reference_rad);

/// True when every component is finite.
inline bool is_finite(const Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

}  // namespace canefollow
