#include "canefollow/control/command_pipeline.hpp"

#include <cmath>
#include <limits>

#include "canefollow/geometry/expects.hpp"

namespace canefollow {

namespace {
// The commanded motion counts as at rest below this (m/s, rad/s, and their rates).
constexpr double kAtRestTol = 1e-4;

// The person's ground speed |u| from the apparent rate of P_hc in the body frame and the
// robot's own twist: u = d/dt p + v + wz x p, wz x p = (-wz y, wz x) (following_controller.hpp).
// NaN when unknown.
double person_speed_mps(const Pose2& p, const BodyTwist& rate, const BodyTwist& robot) {
  const double ux = rate.vx_mps + robot.vx_mps - robot.wz_radps * p.y;
  const double uy = rate.vy_mps + robot.vy_mps + robot.wz_radps * p.x;
  return std::hypot(ux, uy);
}

// Time constant of the low-pass on the person's estimated speed the catch-up cap uses: the
// estimate swings with the gait and overshoots while the robot accelerates (a few tenths of
// m/s for a fraction of a second); 1 s averages that out and still follows a change of pace.
constexpr double kPersonSpeedTauS = 1.0;
}  // namespace

bool apply_motion_envelope(BodyTwist& request, const Pose2& est, const BodyTwist& rate,
                           const BodyTwist& robot, double target_radius_m, double speed_margin_mps,
                           double wz_margin_radps) noexcept {
  if (!is_finite(est) || !is_finite(rate) || !is_finite(robot)) return false;
  const double ux = rate.vx_mps + robot.vx_mps - robot.wz_radps * est.y;
  const double uy = rate.vy_mps + robot.vy_mps + robot.wz_radps * est.x;
  const double w_p = rate.wz_radps + robot.wz_radps;
  bool capped = false;
  const double wz_cap = std::abs(w_p) + wz_margin_radps;
  if (std::abs(request.wz_radps) > wz_cap) {
    request.wz_radps = std::copysign(wz_cap, request.wz_radps);
    capped = true;
  }
  const double v_cap =
      std::hypot(ux, uy) + std::abs(request.wz_radps) * target_radius_m + speed_margin_mps;
  const double v = std::hypot(request.vx_mps, request.vy_mps);
  if (v > v_cap) {
    const double s = v_cap / v;
    request.vx_mps *= s;
    request.vy_mps *= s;
    capped = true;
  }
  return capped;
}

CommandPipeline::CommandPipeline(const Config& cfg)
    : controller_(cfg),
      supervisor_(cfg.safety, cfg.limits),
      limiter_(cfg.limits, cfg.base),
      kinematics_(cfg.base),
      max_wheel_radps_(cfg.base.max_wheel_radps),
      period_s_(cfg.dt_s()),
      resume_window_s_(cfg.safety.resume_window_s),
      catchup_margin_mps_(cfg.safety.catchup_margin_mps),
      envelope_(resolve(cfg.control.envelope, cfg.method)),
      envelope_speed_margin_mps_(cfg.control.envelope_speed_margin_mps),
      envelope_wz_margin_radps_(cfg.control.envelope_wz_margin_radps),
      target_radius_m_(std::hypot(cfg.target_body().x, cfg.target_body().y)) {
  // The parameter table's ranges (validate()).
  CF_EXPECTS(resume_window_s_ >= 0.0, "safety.resume_window_s >= 0");
  CF_EXPECTS(catchup_margin_mps_ > 0.0, "safety.catchup_margin_mps > 0");
  CF_EXPECTS(envelope_speed_margin_mps_ > 0.0 && envelope_wz_margin_radps_ > 0.0,
             "control.envelope_*_margin > 0");
}

TickCommand CommandPipeline::step(double t_s, double dt_s, const ControlInputs& in) noexcept {
  TickCommand out;

  SafetyInputs si;
  si.left_seen = in.left_seen;
  si.right_seen = in.right_seen;
  si.estimate_valid = is_finite(in.est_phc);
  si.operator_estop = in.operator_estop;
  si.operator_reset = in.operator_reset;
  si.loop_stalled = in.loop_stalled;
  si.status_valid = in.base.valid;
  si.link_ok = in.base.link_ok;
  si.estop_active = in.base.estop_active;
  si.remote_stop = in.base.remote_stop;
  si.motor_fault = in.base.motor_fault;
  si.watchdog_tripped = in.base.watchdog_tripped;
  si.force_x_n = in.base.force_n.x();
  si.force_y_n = in.base.force_n.y();
  si.force_z_n = in.base.force_n.z();
  si.at_rest = limiter_.at_rest(kAtRestTol);
  const SafetyDecision d = supervisor_.step(t_s, si);
  out.state = d.state;
  out.action = d.action;
  out.has_event = d.has_event;
  out.event = d.event;
  out.enable = d.enable;
  out.estop = d.estop;

  // A fresh controller (integrators, derivative history) each time following starts; after
  // a stop, the catch-up cap for the resume window.
  if (d.has_event && d.event.to == SafetyState::kFollowing) {
    controller_.reset();
    if (d.event.from == SafetyState::kStopped || d.event.from == SafetyState::kStopping) {
      catching_up_ = true;
      catchup_min_until_s_ = t_s + resume_window_s_;
    }
  }
  // The commanded motion no longer describes the wheels: restart from the measured twist.
  const BodyTwist measured =
      in.base.valid ? kinematics_.forward(in.base.w_meas_radps) : BodyTwist{};
  // The person's speed, low-passed on every tick with a usable estimate (kept while unknown).
  const BodyTwist robot = is_finite(in.robot_twist_meas) ? in.robot_twist_meas : measured;
  const double u_mps = person_speed_mps(in.est_phc, in.phc_rate_body, robot);
  if (std::isfinite(u_mps) && std::isfinite(dt_s) && dt_s > 0.0) {
    person_speed_lp_mps_ = have_person_speed_
                               ? person_speed_lp_mps_ + dt_s / (kPersonSpeedTauS + dt_s) *
                                                            (u_mps - person_speed_lp_mps_)
                               : u_mps;
    have_person_speed_ = true;
  }
  // After a resync the ramp starts now, from the measured motion: its first step is one
  // period's, not the time since the last tick (a stall's, a clock jump's), which would be a
  // step of up to 0.1 s of acceleration to wheels that are at the measured speed.
  double dt_limiter_s = dt_s;
  if (d.resync) {
    limiter_.resync(measured);
    out.resynced = true;
    out.resync_body = limiter_.velocity();
    if (dt_limiter_s > period_s_) dt_limiter_s = period_s_;
  }

  BodyTwist limited{};
  switch (d.action) {
    case SafetyAction::kFollow: {
      FollowingInputs fi;
      fi.est_phc = in.est_phc;
      fi.phc_rate_body = in.phc_rate_body;
      fi.robot_twist_meas = in.robot_twist_meas;
      if (!is_finite(fi.robot_twist_meas) && in.base.valid) fi.robot_twist_meas = measured;
      out.controller_body = controller_.step(dt_s, fi);
      BodyTwist request = out.controller_body;
      if (catching_up_) {
        out.speed_cap_mps = person_speed_lp_mps_ + catchup_margin_mps_;
        const double v = std::hypot(request.vx_mps, request.vy_mps);
        if (v > out.speed_cap_mps) {
          const double s = out.speed_cap_mps / v;
          request.vx_mps *= s;
          request.vy_mps *= s;
        } else if (t_s >= catchup_min_until_s_) {
          // Caught up: past the window, the controller no longer asks for more than the cap.
          // A cap lifted on time alone let the controller sprint to close what was left.
          catching_up_ = false;
        }
      }
      if (envelope_) {
        out.envelope_capped =
            apply_motion_envelope(request, in.est_phc, in.phc_rate_body, robot, target_radius_m_,
                                  envelope_speed_margin_mps_, envelope_wz_margin_radps_);
      }
      limited = limiter_.step(request, dt_limiter_s);
      break;
    }
    case SafetyAction::kStop:
    case SafetyAction::kBrake:
      limited = limiter_.stop(d.decel_mps2, dt_limiter_s);
      break;
    case SafetyAction::kCut:
      limiter_.reset();  // zero at once, no ramp
      break;
  }

  // The limiter already keeps every wheel within its limit; the saturation only removes
  // rounding, and the logged command is the one whose eq. 12 image is sent.
  const SaturatedCommand sat = kinematics_.saturate(limited, max_wheel_radps_);
  out.cmd_body = sat.twist;
  out.w_radps = sat.wheels;
  out.wheel_scale = sat.scale;
  if (!out.enable) {
    out.cmd_body = {};
    out.w_radps = {};
  }
  return out;
}

}  // namespace canefollow
