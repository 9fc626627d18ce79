#include "canefollow/control/command_pipeline.hpp"

namespace canefollow {

namespace {
// The commanded motion counts as at rest below this (m/s, rad/s, and their rates).
constexpr double kAtRestTol = 1e-4;
}  // namespace

CommandPipeline::CommandPipeline(const Config& cfg)
    : controller_(cfg),
      supervisor_(cfg.safety, cfg.limits),
      limiter_(cfg.limits, cfg.base),
      kinematics_(cfg.base),
      max_wheel_radps_(cfg.base.max_wheel_radps) {}

TickCommand CommandPipeline::step(double t_s, double dt_s, const ControlInputs& in) noexcept {
  TickCommand out;

  SafetyInputs si;
  si.left_seen = in.left_seen;
  si.right_seen = in.right_seen;
  si.estimate_valid = is_finite(in.est_phc);
  si.operator_estop = in.operator_estop;
  si.status_valid = in.base.valid;
  si.link_ok = in.base.link_ok;
  si.estop_active = in.base.estop_active;
  si.remote_stop = in.base.remote_stop;
  si.motor_fault = in.base.motor_fault;
  si.force_x_n = in.base.force_x_n;
  si.force_y_n = in.base.force_y_n;
  si.force_z_n = in.base.force_z_n;
  si.at_rest = limiter_.at_rest(kAtRestTol);
  const SafetyDecision d = supervisor_.step(t_s, si);
  out.state = d.state;
  out.action = d.action;
  out.has_event = d.has_event;
  out.event = d.event;
  out.enable = d.enable;
  out.estop = d.estop;

  // A fresh controller (integrators, derivative history) each time following starts.
  if (d.has_event && d.event.to == SafetyState::kFollowing) controller_.reset();

  BodyTwist limited{};
  switch (d.action) {
    case SafetyAction::kFollow: {
      FollowingInputs fi;
      fi.est_phc = in.est_phc;
      fi.phc_rate_body = in.phc_rate_body;
      fi.robot_twist_meas = in.robot_twist_meas;
      if (!is_finite(fi.robot_twist_meas) && in.base.valid) {
        fi.robot_twist_meas = kinematics_.forward(in.base.w_meas_radps);
      }
      out.controller_body = controller_.step(dt_s, fi);
      limited = limiter_.step(out.controller_body, dt_s);
      break;
    }
    case SafetyAction::kStop:
    case SafetyAction::kBrake:
      limited = limiter_.stop(d.decel_mps2, dt_s);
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
