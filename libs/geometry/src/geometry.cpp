#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

double wrap_angle(double angle_rad) {
  if (!std::isfinite(angle_rad)) return angle_rad;
  double a = std::remainder(angle_rad, 2.0 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

Mat3 rotation_z(double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix();
}

Mat3 rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Vec3::UnitX()))
      .toRotationMatrix();
}

Pose3 pose_from_xyz_rpy(const Vec3& xyz_m, const Vec3& rpy_rad) {
  Pose3 X = Pose3::Identity();
  X.linear() = rotation_from_rpy(rpy_rad.x(), rpy_rad.y(), rpy_rad.z());
  X.translation() = xyz_m;
  return X;
}

double yaw_zyx(const Mat3& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

Pose2 compose(const Pose2& X_AB, const Pose2& X_BC) {
  const double c = std::cos(X_AB.theta), s = std::sin(X_AB.theta);
  return {X_AB.x + c * X_BC.x - s * X_BC.y, X_AB.y + s * X_BC.x + c * X_BC.y,
          wrap_angle(X_AB.theta + X_BC.theta)};
}

Pose2 inverse(const Pose2& X_AB) {
  const double c = std::cos(X_AB.theta), s = std::sin(X_AB.theta);
  return {-c * X_AB.x - s * X_AB.y, s * X_AB.x - c * X_AB.y, wrap_angle(-X_AB.theta)};
}

Vec2 transform_point(const Pose2& X_AB, const Vec2& p_B) {
  const double c = std::cos(X_AB.theta), s = std::sin(X_AB.theta);
  return {X_AB.x + c * p_B.x() - s * p_B.y(), X_AB.y + s * p_B.x() + c * p_B.y()};
}

double circular_mean(std::span<const double> angles_rad) {
  double sum_sin = 0.0, sum_cos = 0.0;
  for (double a : angles_rad) {
    sum_sin += std::sin(a);
    sum_cos += std::cos(a);
  }
  if (angles_rad.empty() ||
      std::hypot(sum_sin, sum_cos) < 1e-12 * static_cast<double>(angles_rad.size()))
    return kNan;
  return std::atan2(sum_sin, sum_cos);
}

double unwrap_near(double angle_rad, double reference_rad) {
  return reference_rad + wrap_angle(angle_rad - reference_rad);
}

}  // namespace canefollow
