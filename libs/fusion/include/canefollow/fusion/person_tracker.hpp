#pragma once
// The improved method's person tracker (spec/system.md section 5: "wheel odometry from the
// microcontroller, so the user's track and heading are estimated in the odom frame while the
// robot moves"; "heading from the walking direction rather than from calf yaw").
//
// The point-foot midpoint P_hc (eq. 11) is measured in the body frame, which moves and turns
// with the robot; expressed in the odom frame (integrated wheel odometry) it is the person's
// track over the ground. A constant-velocity Kalman filter on that track (state x, y, vx, vy)
// gives a smooth position that does not lag at constant speed (the model extrapolates), the
// walking velocity for the controller's feedforward, and the walking direction as heading.
// The midpoint's swing about the body with every step is the measurement noise.
#include <Eigen/Core>
#include <array>

#include "canefollow/config/config.hpp"
#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

class PersonTracker {
 public:
  PersonTracker(const TrackerConfig& cfg, bool heading_from_walking);

  /// A fix of the point-foot pose in the odom frame at t_s (theta: the legs' mean yaw, may be
  /// NaN). Returns false when the fix was rejected by the gate. Timestamps must not decrease.
  /// `yaw_observed` false: theta comes from fixes that do not constrain it (one tag seen by one
  /// camera, FusionOutput::yaw_observed); it is used only until the first observed one, after
  /// which the calf yaw follows observed fixes alone.
  bool update(double t_s, const Pose2& phc_odom, bool yaw_observed = true) noexcept;
  /// The estimate predicted to t_s (no state change): position, heading.
  Pose2 pose_at(double t_s) const noexcept;
  /// Ground velocity in the odom frame (m/s) and the heading's rate (rad/s).
  Vec2 velocity() const noexcept { return x_.tail<2>(); }
  double heading_rate_radps() const noexcept { return heading_rate_radps_; }
  bool valid() const noexcept { return initialised_; }
  /// True while the recent fixes say the person stands (see TrackerConfig::stand_*).
  bool standing() const noexcept { return standing_; }
  /// True while the innovations say the pace changes (TrackerConfig::maneuver_*).
  bool maneuvering() const noexcept { return maneuver_; }
  double last_fix_s() const noexcept { return t_s_; }
  void reset() noexcept;

 private:
  void predict_to(double t_s, double q_gain = 1.0) noexcept;
  bool recent_fixes_still(double t_s, const Eigen::Vector2d& z) const noexcept;
  double heading() const noexcept;

  TrackerConfig cfg_;
  bool heading_from_walking_;
  bool initialised_ = false;
  double t_s_ = 0.0;
  Eigen::Vector4d x_ = Eigen::Vector4d::Zero();  // x, y, vx, vy in the odom frame
  Eigen::Matrix4d P_ = Eigen::Matrix4d::Identity();
  int gated_in_a_row_ = 0;
  bool have_yaw_ = false;
  bool yaw_from_observed_ = false;  // yaw_lp_rad_ has had an observed fix
  double yaw_lp_rad_ = 0.0;         // low-passed calf yaw
  double heading_prev_rad_ = 0.0;
  double heading_rate_radps_ = 0.0;  // low-passed
  bool standing_ = false;
  Eigen::Vector2d innovation_mean_ = Eigen::Vector2d::Zero();
  bool maneuver_ = false;
  struct Fix {
    double t_s = 0.0;
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
  };
  static constexpr std::size_t kFixes = 128;  // > 1 s of fixes at 120 Hz
  std::array<Fix, kFixes> fixes_{};
  std::size_t fix_head_ = 0, fix_count_ = 0;
};

}  // namespace canefollow
