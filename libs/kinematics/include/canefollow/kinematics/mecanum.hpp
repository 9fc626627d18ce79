#pragma once
// Mecanum-base kinematics (spec/system.md section 4, paper eq. 12): body twist to wheel
// speeds, the least-squares inverse, and wheel-speed saturation that keeps the direction of
// motion. Pure, no I/O; nothing here allocates or throws after construction.
#include <Eigen/Core>
#include <array>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

struct BaseConfig;

/// A planar velocity in the body frame: x forward, y left, z up (counter-clockwise positive).
struct BodyTwist {
  double vx_mps = 0.0;
  double vy_mps = 0.0;
  double wz_radps = 0.0;
};
/// An unknown twist.
inline constexpr BodyTwist kNanTwist{kNan, kNan, kNan};

/// True when every component is finite.
bool is_finite(const BodyTwist& v);

/// The wheels in eq. 12's row order. With the usual roller arrangement (the one of
/// ros2_controllers' mecanum_drive_controller) the rows are these wheels.
enum class Wheel : int { kRearRight = 0, kRearLeft = 1, kFrontLeft = 2, kFrontRight = 3 };
inline constexpr int kNumWheels = 4;
inline constexpr int index(Wheel w) {
  return static_cast<int>(w);
}

/// Wheel angular velocities in eq. 12's order (rad/s of the wheel, positive rolls forward).
using WheelSpeeds = std::array<double, kNumWheels>;

/// A body command after wheel saturation: `wheels` = IK(`twist`) exactly (up to rounding,
/// then clamped to the wheel limit), and `twist` = `scale` * requested twist.
struct SaturatedCommand {
  BodyTwist twist;
  WheelSpeeds wheels{};
  double scale = 1.0;  // in [0, 1]; 1 when no wheel exceeded the limit
};

class MecanumKinematics {
 public:
  /// Throws std::invalid_argument naming the field when a value is not finite and positive.
  MecanumKinematics(double wheel_radius_m, double a_plus_b_m);
  explicit MecanumKinematics(const BaseConfig& base);

  /// Eq. 12: w = 1/r * M * [vx, vy, wz]. A non-finite twist gives all-zero wheels.
  WheelSpeeds inverse(const BodyTwist& v) const noexcept;
  /// The least-squares inverse of eq. 12 (the pseudo-inverse of M / r). A non-finite wheel
  /// speed gives a NaN twist (the caller decides what an unknown measurement means).
  BodyTwist forward(const WheelSpeeds& w) const noexcept;
  /// Scales the whole twist by the one factor that brings the fastest wheel to
  /// `max_wheel_radps` (direction of motion kept) and returns the twist and its wheels.
  /// A non-finite twist, or a non-finite or non-positive limit, gives zero.
  SaturatedCommand saturate(const BodyTwist& v, double max_wheel_radps) const noexcept;

  /// The 4x3 matrix 1/r * M of eq. 12.
  const Eigen::Matrix<double, 4, 3>& ik_matrix() const { return ik_; }
  /// The 3x4 matrix of forward(): r * (M^T M)^-1 M^T.
  const Eigen::Matrix<double, 3, 4>& fk_matrix() const { return fk_; }

  double wheel_radius_m() const { return r_m_; }
  double a_plus_b_m() const { return k_m_; }

 private:
  double r_m_;
  double k_m_;  // a + b
  Eigen::Matrix<double, 4, 3> ik_;
  Eigen::Matrix<double, 3, 4> fk_;
};

}  // namespace canefollow
