#pragma once
// The following controller (spec/system.md section 4): from the person's estimated pose in
// the body frame to the body velocity command (vx, vy, wz). Pure: dt from the caller, no I/O,
// no allocation or exceptions per tick (the configuration comes validated: libs/config).
//
// Kinematics used throughout. Let p = (x, y) be the person's point-foot position in the body
// frame, theta their heading in the body frame, v = (vx, vy) and wz the robot's body twist,
// u = (ux, uy) the person's velocity over the ground expressed in the body frame and w_p
// their yaw rate. With p_body = R^T (P_world - O_world),
//   d/dt p = R^T (U - V) + (d/dt R^T)(P - O) = u - v - wz x p,   wz x p = (-wz y, wz x)
//   d/dt theta = w_p - wz
// so a robot turning counter-clockwise at wz sees a standing person move by (wz y, -wz x)
// (about (0.45 wz, -0.35 wz) at the target), as the spec says.
//
// Paper method: v = -PID(e) per axis, e = target - P_hc (positive gains; a person further
// ahead than the target, e_x < 0, gives vx > 0). Improved method, each part switchable
// (control.feedforward, control.latency_compensation, control.turn_coupling):
// * feedforward: with the closed-loop goal d/dt (p - p*) = -PID, solving the kinematics for
//   v gives v = u - wz x p* + PID(p - p*), wz = w_p + PID_theta. The person's ground velocity
//   is not measured directly: the estimator gives the apparent rate d/dt p in the body frame,
//   and u = d/dt p + v_meas + wz_meas x p, w_p = d/dt theta + wz_meas (odometry twist).
// * latency compensation: the estimate describes the person latency_s ago, and the command
//   acts a little later still; predict P_hc forward by latency_s with the apparent rate:
//   p_pred = p + latency_s * d/dt p (first order; the rate already contains the robot's own
//   motion, so no separate robot term is needed).
// * turn coupling: add -(wz_cmd x p*) = (wz_cmd y*, -wz_cmd x*) to (vx, vy), the velocity of
//   the body origin when the body rotates about the target point p*, so a pure rotation
//   command does not drag the person off target. The residual wz x (p - p*) only rotates
//   the error vector (e . (wz x e) = 0), it cannot grow it.
#include "canefollow/config/config.hpp"
#include "canefollow/control/pid.hpp"
#include "canefollow/kinematics/mecanum.hpp"

namespace canefollow {

/// What the controller reads each tick. Unknown values are NaN (the defaults).
struct FollowingInputs {
  Pose2 est_phc = kNanPose2;               // P_hc in the body frame (eq. 11, filtered)
  BodyTwist phc_rate_body = kNanTwist;     // d/dt of est_phc in the body frame (x, y, theta)
  BodyTwist robot_twist_meas = kNanTwist;  // the robot's measured body twist (wheel odometry)
};

class FollowingController {
 public:
  /// Uses cfg.control (gains, switches resolved against cfg.method, latency_s) and
  /// cfg.target_body(), as validate() allows them (asserted in debug builds).
  explicit FollowingController(const Config& cfg);

  /// One tick. A non-finite est_phc gives a zero command; a non-finite rate disables the
  /// feedforward and the prediction for this tick; a non-finite robot twist disables the
  /// feedforward. The output is always finite (limits are the CommandLimiter's job).
  BodyTwist step(double dt_s, const FollowingInputs& in) noexcept;
  void reset() noexcept;

  const Pose2& target() const { return target_; }
  bool feedforward() const { return feedforward_; }
  bool latency_compensation() const { return latency_compensation_; }
  bool turn_coupling() const { return turn_coupling_; }
  /// The pose the PID acted on last tick (P_hc, predicted when latency compensation is on).
  const Pose2& last_controlled_pose() const { return last_pose_; }

 private:
  Pose2 target_;
  bool feedforward_;
  bool latency_compensation_;
  bool turn_coupling_;
  double latency_s_;
  Pid pid_x_;
  Pid pid_y_;
  Pid pid_theta_;
  Pose2 last_pose_{};
};

}  // namespace canefollow
