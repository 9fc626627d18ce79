#include "canefollow/fusion/person_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace canefollow {

PersonEstimator::PersonEstimator(const Config& cfg)
    : use_tracker_(resolve(cfg.fusion.odom_tracker, cfg.method)),
      tracker_(cfg.fusion.tracker, resolve(cfg.fusion.heading_from_walking, cfg.method)) {}

PersonEstimate PersonEstimator::update(double t_s, double t_estimate_s, bool has_frames,
                                       const FusionOutput& fused, bool legs_in_odom,
                                       const RobotMotion& robot) noexcept {
  PersonEstimate out;
  if (!use_tracker_) {
    out.P_body_person = fused.P_hc_filtered;
    out.rate_body =
        Vec3(fused.person_velocity.x(), fused.person_velocity.y(), fused.person_velocity.z());
    return out;
  }
  if (has_frames && is_finite(fused.P_ankles_raw) &&
      (fused.leg(Leg::kLeft).n_used > 0 || fused.leg(Leg::kRight).n_used > 0)) {
    // The heading follows only fixes that constrain it once it has had one (a single tag's
    // ambiguous yaw drifts with the robot's own turn in the opposite sense).
    tracker_.update(t_estimate_s, compose(robot.X_odom_body_capture, fused.P_ankles_raw),
                    fused.yaw_observed);
  }
  // The feet's evidence (fusion.tracker.feet_window_s): the faster leg's ground speed, from
  // the leg filters in the odom frame; a leg counts while it was detected within
  // kLegEvidenceS (at its last detected speed), else there is no evidence this tick.
  if (has_frames && legs_in_odom) {
    double faster_mps = 0.0;
    for (std::size_t k = 0; k < 2; ++k) {
      const LegEstimate& leg = fused.legs[k];
      if (leg.source == LegSource::kDetected && leg.velocity.allFinite()) {
        leg_speed_mps_[k] = leg.velocity.head<2>().norm();
        leg_detected_s_[k] = t_estimate_s;
      }
      faster_mps = t_estimate_s - leg_detected_s_[k] <= kLegEvidenceS
                       ? std::max(faster_mps, leg_speed_mps_[k])
                       : std::numeric_limits<double>::infinity();
    }
    tracker_.observe_feet(t_estimate_s, faster_mps);
    // Both feet planted (fusion.tracker.plant_window_s): the detected legs' ankle points in
    // the odom frame (the leg filter's point plus the calf's lean down to the ankle).
    std::array<Vec2, 2> p_odom_ankle{};
    for (std::size_t k = 0; k < 2; ++k) {
      const LegEstimate& leg = fused.legs[k];
      p_odom_ankle[k] = Vec2(kNan, kNan);
      if (leg.source != LegSource::kDetected || leg.n_used == 0) continue;
      const Vec2 p_body(leg.z.x + leg.p_ankle_offset.x(), leg.z.y + leg.p_ankle_offset.y());
      p_odom_ankle[k] = transform_point(robot.X_odom_body_capture, p_body);
    }
    tracker_.observe_stance(t_estimate_s, p_odom_ankle[0], p_odom_ankle[1]);
  }
  if (tracker_.valid()) {
    const Pose2 X_body_odom = inverse(robot.X_odom_body);
    const Pose2 est = compose(X_body_odom, tracker_.pose_at(t_s));
    out.P_body_person = est;
    // The person's ground velocity in the body frame, minus the robot's own motion: the
    // apparent rate d/dt p = u - v - wz x p the controller expects.
    const BodyTwist& v = robot.twist_body_meas;
    const Vec2 u = rotation_z(X_body_odom.theta).topLeftCorner<2, 2>() * tracker_.velocity_at(t_s);
    out.rate_body =
        Vec3(u.x() - v.vx_mps + v.wz_radps * est.y, u.y() - v.vy_mps - v.wz_radps * est.x,
             tracker_.heading_rate_radps() - v.wz_radps);
  }
  return out;
}

}  // namespace canefollow
