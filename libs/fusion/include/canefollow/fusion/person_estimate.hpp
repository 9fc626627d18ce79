#pragma once
// The estimate the controller acts on, from one tick's fusion output: the person's pose P_hc
// and its apparent rate in the body frame at the tick time. The paper's method uses the
// fusion's low-passed P_hc (eq. 11 and its Butterworth filter) and the filter's rate; the
// improved method tracks the point-foot pose in the odom frame (PersonTracker, fed at the
// frames' capture time with the feet's evidence) and predicts it to the tick time. Pure: no
// I/O, no allocation or exceptions per tick.
#include <array>

#include "canefollow/config/config.hpp"
#include "canefollow/fusion/leg_fusion.hpp"
#include "canefollow/fusion/person_tracker.hpp"
#include "canefollow/geometry/geometry.hpp"
#include "canefollow/kinematics/mecanum.hpp"

namespace canefollow {

/// The person in the body frame at the tick time (NaN until the tracker has a track).
struct PersonEstimate {
  Pose2 P_body_person = kNanPose2;   // P_hc: position and heading
  Vec3 rate_body{kNan, kNan, kNan};  // d/dt P_hc in the body frame (m/s, m/s, rad/s)
};

/// One tick's view of the robot the estimator needs (wheel odometry and its twist).
struct RobotMotion {
  Pose2 X_odom_body_capture;  // odometry pose at the frames' capture time
  Pose2 X_odom_body;          // odometry pose at the tick time
  BodyTwist twist_body_meas;  // measured body twist (zero while the link is down)
};

class PersonEstimator {
 public:
  /// Resolves fusion.odom_tracker and fusion.heading_from_walking against cfg.method.
  explicit PersonEstimator(const Config& cfg);

  /// One tick at `t_s`: `fused` is the fusion's output at `t_estimate_s` (the capture time);
  /// `has_frames` whether this tick brought frames; `legs_in_odom` the fusion's switch (the
  /// leg filters run in the odom frame, so their velocities are ground speeds).
  PersonEstimate update(double t_s, double t_estimate_s, bool has_frames, const FusionOutput& fused,
                        bool legs_in_odom, const RobotMotion& robot) noexcept;

  bool uses_tracker() const noexcept { return use_tracker_; }
  const PersonTracker& tracker() const noexcept { return tracker_; }

 private:
  bool use_tracker_ = false;
  PersonTracker tracker_;
  // The feet's evidence for the tracker: each leg's ground speed at its last detection.
  static constexpr double kLegEvidenceS = 0.05;  // a leg counts this long after a detection
  std::array<double, 2> leg_speed_mps_{0.0, 0.0};
  std::array<double, 2> leg_detected_s_{-1e9, -1e9};
};

}  // namespace canefollow
