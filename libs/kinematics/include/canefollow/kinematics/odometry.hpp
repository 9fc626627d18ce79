#pragma once
// Planar wheel odometry: the robot's pose in the `odom` frame (where it started), integrated
// from the measured body twist, with a short history so that a measurement taken at an
// earlier time (a camera frame's capture time) can be expressed in the odom frame.
#include <array>
#include <cstddef>

#include "canefollow/geometry/geometry.hpp"
#include "canefollow/kinematics/mecanum.hpp"

namespace canefollow {

class Odometry {
 public:
  /// Integrates the body twist over [t_prev, t_s] (exact for a constant twist: an arc).
  void integrate(double t_s, const BodyTwist& twist) noexcept;
  /// X_odom_body now.
  const Pose2& pose() const noexcept { return pose_; }
  /// X_odom_body at t_s, interpolated in the history (the oldest / newest pose outside it).
  Pose2 pose_at(double t_s) const noexcept;
  void reset() noexcept;

 private:
  static constexpr std::size_t kHistory = 128;  // about 1 s at 120 Hz
  struct Stamped {
    double t_s = 0.0;
    Pose2 pose;
  };
  Pose2 pose_;
  double t_s_ = 0.0;
  bool started_ = false;
  std::array<Stamped, kHistory> ring_{};
  std::size_t head_ = 0, size_ = 0;
};

}  // namespace canefollow
