#include "canefollow/control/following_controller.hpp"

#include <cmath>

#include "canefollow/geometry/expects.hpp"

namespace canefollow {

FollowingController::FollowingController(const Config& cfg)
    : target_(cfg.target_body()),
      feedforward_(resolve(cfg.control.feedforward, cfg.method)),
      latency_compensation_(resolve(cfg.control.latency_compensation, cfg.method)),
      turn_coupling_(resolve(cfg.control.turn_coupling, cfg.method)),
      latency_s_(cfg.control.latency_s),
      pid_x_(cfg.control.pid_x),
      pid_y_(cfg.control.pid_y),
      pid_theta_(cfg.control.pid_theta) {
  // The parameter table's ranges (validate()): control.latency_s in [0, 1], control.target.*
  // finite and bounded.
  CF_EXPECTS(latency_s_ >= 0.0 && latency_s_ <= 1.0, "control.latency_s in [0, 1]");
  CF_EXPECTS(is_finite(target_), "control.target finite");
}

void FollowingController::reset() noexcept {
  pid_x_.reset();
  pid_y_.reset();
  pid_theta_.reset();
  last_pose_ = {};
}

BodyTwist FollowingController::step(double dt_s, const FollowingInputs& in) noexcept {
  if (!is_finite(in.est_phc) || !std::isfinite(dt_s) || dt_s <= 0.0) return {};
  const bool rate_ok = is_finite(in.phc_rate_body);
  const bool robot_ok = is_finite(in.robot_twist_meas);

  // Latency compensation: P_hc predicted to when the command takes effect.
  Pose2 p = in.est_phc;
  if (latency_compensation_ && rate_ok) {
    p.x += latency_s_ * in.phc_rate_body.vx_mps;
    p.y += latency_s_ * in.phc_rate_body.vy_mps;
    p.theta += latency_s_ * in.phc_rate_body.wz_radps;
  }
  // Theta on the branch nearest the target, so the error is in (-pi, pi].
  p.theta = unwrap_near(p.theta, target_.theta);
  last_pose_ = p;

  // v = -PID(e), e = target - P_hc (the PID's error is setpoint - measurement).
  BodyTwist v{-pid_x_.update(target_.x, p.x, dt_s), -pid_y_.update(target_.y, p.y, dt_s),
              -pid_theta_.update(target_.theta, p.theta, dt_s)};

  // Feedforward of the person's ground velocity in the body frame:
  // u = d/dt p + v_meas + wz_meas x p, w_p = d/dt theta + wz_meas (at the estimate's pose).
  if (feedforward_ && rate_ok && robot_ok) {
    const BodyTwist& r = in.phc_rate_body;
    const BodyTwist& m = in.robot_twist_meas;
    v.vx_mps += r.vx_mps + m.vx_mps - m.wz_radps * in.est_phc.y;
    v.vy_mps += r.vy_mps + m.vy_mps + m.wz_radps * in.est_phc.x;
    v.wz_radps += r.wz_radps + m.wz_radps;
  }
  // Turn coupling: -(wz x p*) = (wz y*, -wz x*), the body origin's velocity when rotating
  // about the target point.
  if (turn_coupling_) {
    v.vx_mps += v.wz_radps * target_.y;
    v.vy_mps -= v.wz_radps * target_.x;
  }
  if (!is_finite(v)) return {};
  return v;
}

}  // namespace canefollow
