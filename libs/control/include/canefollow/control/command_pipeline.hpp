#pragma once
// The control path of one tick, from the person's estimate to the wheel speeds:
//   FollowingController -> SafetySupervisor -> CommandLimiter -> eq. 12 + wheel saturation.
// This is what the runtime loop calls each tick. Pure: time and dt from the caller, no I/O, no
// allocation or exceptions per tick; nothing non-finite reaches the wheels.
//
// It reads the base's status as the seam delivers it (control/base_io.hpp, no OpenCV).
//
// Beyond the supervisor's rules: when its decision asks for a resync (after a cut, a watchdog
// trip or a loop stall), the limiter restarts from the measured body twist (eq. 12's
// least-squares inverse of the STATUS wheel speeds), so every start is a ramp from what the
// wheels do. After following resumes from stopping or stopped, the translational request is
// capped at the person's estimated ground speed (low-passed, 1 s) plus
// safety.catchup_margin_mps for at least safety.resume_window_s and then until the request
// first fits within the cap (caught up): no sprint to close a gap that opened during the stop.
#include <limits>

#include "canefollow/config/config.hpp"
#include "canefollow/control/base_io.hpp"
#include "canefollow/control/command_limiter.hpp"
#include "canefollow/control/following_controller.hpp"
#include "canefollow/control/safety_supervisor.hpp"
#include "canefollow/kinematics/mecanum.hpp"

namespace canefollow {

struct ControlInputs {
  Pose2 est_phc = kNanPose2;               // P_hc in the body frame
  BodyTwist phc_rate_body = kNanTwist;     // d/dt est_phc in the body frame
  BodyTwist robot_twist_meas = kNanTwist;  // when not finite: FK of base.w_meas_radps
  bool left_seen = false;       // this tick had a (camera, tag) detection of the left leg
  bool right_seen = false;      // ... of the right leg
  bool operator_estop = false;  // engaged while true
  bool operator_reset = false;  // the e-stop reset (a rising edge counts once)
  bool loop_stalled = false;    // this tick came later than the MCU's command timeout
  BaseStatus base;  // the newest STATUS (valid, link, flags, wheel speeds, handle force)
};

struct TickCommand {
  BodyTwist cmd_body;         // the body command to log: w_radps = IK(cmd_body)
  BodyTwist controller_body;  // the controller's output before safety and limits (0 unless
                              // following)
  WheelSpeeds w_radps{};      // eq. 12 order, within base.max_wheel_radps
  bool enable = false;        // WHEEL_CMD enable
  bool estop = false;         // WHEEL_CMD e-stop
  SafetyState state = SafetyState::kIdle;
  SafetyAction action = SafetyAction::kStop;
  bool has_event = false;
  SafetyEvent event;         // this tick's safety transition when has_event
  double wheel_scale = 1.0;  // the saturation's factor (1 = none)
  // This tick the limiter restarted from the measured motion (a watchdog trip, a loop stall,
  // the end of a cut), from resync_body: a command step from the last one is not a commanded
  // acceleration, the wheels were already at resync_body.
  bool resynced = false;
  BodyTwist resync_body{};
  // The catch-up cap on |(vx, vy)| of the request this tick (m/s; infinite outside the
  // resume window).
  double speed_cap_mps = std::numeric_limits<double>::infinity();
  bool envelope_capped = false;  // the motion envelope capped the request this tick
};

class CommandPipeline {
 public:
  /// `cfg` as validate() (libs/config) allows it; the parts' constructors assert, in debug
  /// builds, the ranges they rely on.
  explicit CommandPipeline(const Config& cfg);

  TickCommand step(double t_s, double dt_s, const ControlInputs& in) noexcept;

  const FollowingController& controller() const { return controller_; }
  const SafetySupervisor& supervisor() const { return supervisor_; }
  const CommandLimiter& limiter() const { return limiter_; }
  const MecanumKinematics& kinematics() const { return kinematics_; }

 private:
  FollowingController controller_;
  SafetySupervisor supervisor_;
  CommandLimiter limiter_;
  MecanumKinematics kinematics_;
  double max_wheel_radps_;
  double period_s_;  // the loop's tick period, 1 / rate_hz
  double resume_window_s_;
  double catchup_margin_mps_;
  bool catching_up_ = false;          // the catch-up cap is on
  double catchup_min_until_s_ = 0.0;  // it stays on at least until then
  double person_speed_lp_mps_ = 0.0;  // the person's estimated ground speed, low-passed
  bool have_person_speed_ = false;
  // The motion envelope (control.envelope): the request capped to what the person's estimated
  // motion explains.
  bool envelope_ = false;
  double envelope_speed_margin_mps_ = 0.0;
  double envelope_wz_margin_radps_ = 0.0;
  double target_radius_m_ = 0.0;  // |p*|, the target point's distance from the body origin
};

/// The motion envelope relative to the person. From the estimate p (body frame), its apparent
/// rate and the robot's measured twist, the person's ground velocity u = d/dt p + v + wz x p
/// and turn rate w_p = d/dt theta + wz (following_controller.hpp). Holding the target pose p*
/// needs v = u - wz x p*, so |v| <= |u| + |wz| |p*|; the request is capped to
/// |wz| <= |w_p| + wz_margin, then |(vx, vy)| <= |u| + |wz| |p*| + speed_margin (scaled,
/// direction kept). Unknown person motion (a non-finite estimate, rate or twist) leaves the
/// request as it is. Returns true when it capped anything.
bool apply_motion_envelope(BodyTwist& request, const Pose2& est, const BodyTwist& rate,
                           const BodyTwist& robot, double target_radius_m, double speed_margin_mps,
                           double wz_margin_radps) noexcept;

}  // namespace canefollow
