#include "canefollow/control/safety_supervisor.hpp"

#include <cmath>
#include <string>

#include "canefollow/geometry/expects.hpp"

namespace canefollow {

const char* to_string(SafetyState s) noexcept {
  switch (s) {
    case SafetyState::kIdle:
      return "idle";
    case SafetyState::kFollowing:
      return "following";
    case SafetyState::kStopping:
      return "stopping";
    case SafetyState::kStopped:
      return "stopped";
    case SafetyState::kEstop:
      return "estop";
    case SafetyState::kFault:
      return "fault";
  }
  return "unknown";
}

SafetySupervisor::SafetySupervisor(const SafetyConfig& safety, const LimitsConfig& limits)
    : cfg_(safety), lim_(limits) {
  // The parameter table's ranges of safety.* and limits.* (validate()).
  CF_EXPECTS(safety.lost_timeout_s > 0.0, "safety.lost_timeout_s > 0");
  CF_EXPECTS(safety.reacquire_s > 0.0 && safety.reacquire_max_gap_s > 0.0,
             "safety.reacquire_s, safety.reacquire_max_gap_s > 0");
  CF_EXPECTS(safety.handle_force_release_n > 0.0 &&
                 safety.handle_force_release_n < safety.handle_force_limit_n,
             "safety.handle_force_release_n in (0, safety.handle_force_limit_n)");
  CF_EXPECTS(limits.stop_decel_mps2 > 0.0 && limits.max_accel_mps2 > 0.0,
             "limits.stop_decel_mps2, limits.max_accel_mps2 > 0");
}

std::size_t SafetySupervisor::retained_events() const {
  return total_events_ < kEventCapacity ? total_events_ : kEventCapacity;
}

const SafetyEvent& SafetySupervisor::event(std::size_t i) const {
  const std::size_t oldest = total_events_ - retained_events();
  return ring_[(oldest + i) % kEventCapacity];
}

SafetyDecision SafetySupervisor::decide(SafetyDecision d) const noexcept {
  d.state = state_;
  d.enable = true;
  d.estop = false;
  switch (state_) {
    case SafetyState::kFollowing:
      d.action = SafetyAction::kFollow;
      d.decel_mps2 = lim_.max_accel_mps2;
      break;
    case SafetyState::kIdle:
    case SafetyState::kStopping:
    case SafetyState::kStopped:
      d.action = braking_ ? SafetyAction::kBrake : SafetyAction::kStop;
      d.decel_mps2 = braking_ ? lim_.max_accel_mps2 : lim_.stop_decel_mps2;
      break;
    case SafetyState::kEstop:
    case SafetyState::kFault:
      d.action = SafetyAction::kCut;
      d.decel_mps2 = lim_.max_accel_mps2;
      d.enable = false;
      d.estop = state_ == SafetyState::kEstop;
      break;
  }
  return d;
}

SafetyDecision SafetySupervisor::transition(double t_s, SafetyState to,
                                            const char* cause) noexcept {
  SafetyDecision d;
  d.has_event = true;
  d.event = {t_s, state_, to, cause};
  ring_[total_events_ % kEventCapacity] = d.event;
  ++total_events_;
  state_ = to;
  return decide(d);
}

SafetyDecision SafetySupervisor::restart(double t_s, SafetyState to, const char* cause) noexcept {
  run_active_ = false;
  SafetyDecision d = transition(t_s, to, cause);
  d.resync = true;
  return d;
}

SafetyDecision SafetySupervisor::enter_estop(double t_s, const char* cause) noexcept {
  estop_released_ = false;
  return transition(t_s, SafetyState::kEstop, cause);
}

SafetyDecision SafetySupervisor::step(double t_s, const SafetyInputs& in) noexcept {
  // Detections: the time of the last one, and the current "steady" run.
  const bool any = in.left_seen || in.right_seen;
  if (any) {
    if (!run_active_ || !seen_any_ || t_s - t_last_any_ > cfg_.reacquire_max_gap_s) {
      run_active_ = true;
      t_run_start_ = t_s;
      run_left_ = false;
      run_right_ = false;
    }
    run_left_ = run_left_ || in.left_seen;
    run_right_ = run_right_ || in.right_seen;
    seen_any_ = true;
    t_last_any_ = t_s;
  } else if (run_active_ && t_s - t_last_any_ > cfg_.reacquire_max_gap_s) {
    run_active_ = false;
  }
  const bool lost = !seen_any_ || !(t_s - t_last_any_ < cfg_.lost_timeout_s);

  // Handle load (rule 4): the magnitude of the 3-axis force, so that leaning on the cane
  // (mostly vertical) and falling onto it (vertical and horizontal) both count; a non-finite
  // force is treated as an overload.
  const double force_n = std::sqrt(in.force_x_n * in.force_x_n + in.force_y_n * in.force_y_n +
                                   in.force_z_n * in.force_z_n);
  const bool overload = !std::isfinite(force_n) || force_n > cfg_.handle_force_limit_n;
  if (overload) {
    force_hold_ = true;
  } else if (force_hold_ && force_n < cfg_.handle_force_release_n) {
    force_hold_ = false;
    t_release_ = t_s;
  }
  const bool hold = force_hold_ || t_s - t_release_ < cfg_.reacquire_s;

  const bool steady = run_active_ && run_left_ && run_right_ &&
                      t_s - t_run_start_ >= cfg_.reacquire_s && in.estimate_valid;
  const bool can_follow = steady && !hold && in.status_valid && !in.watchdog_tripped;

  const bool estop_rising = in.estop_active && !prev_estop_active_;
  prev_estop_active_ = in.estop_active;
  const bool reset_rising = in.operator_reset && !prev_reset_;
  prev_reset_ = in.operator_reset;
  const bool watchdog = in.status_valid && in.watchdog_tripped;
  const bool watchdog_rising = watchdog && !prev_watchdog_;
  if (in.status_valid) prev_watchdog_ = in.watchdog_tripped;
  const bool fault_link = in.status_valid && !in.link_ok;

  // 1. E-stop, latched until a reset after the release.
  const bool estop_engaged = in.operator_estop || in.remote_stop;
  if (state_ != SafetyState::kEstop) {
    if (in.operator_estop) return enter_estop(t_s, "operator e-stop");
    if (in.remote_stop) return enter_estop(t_s, "remote stop");
    if (estop_rising) return enter_estop(t_s, "mcu e-stop active");
  } else {
    if (estop_engaged) {
      estop_released_ = false;
      if (reset_rising) {
        return transition(t_s, SafetyState::kEstop, "reset ignored (e-stop engaged)");
      }
      return decide({});
    }
    if (!estop_released_) {
      estop_released_ = true;
      return transition(t_s, SafetyState::kEstop, "e-stop released (awaiting reset)");
    }
    if (!reset_rising) return decide({});
    braking_ = false;
    return restart(t_s, SafetyState::kStopped, "e-stop reset");
  }
  // 2. Fault.
  if (state_ != SafetyState::kFault) {
    if (fault_link) return transition(t_s, SafetyState::kFault, "link lost");
    if (in.motor_fault) return transition(t_s, SafetyState::kFault, "motor fault");
  } else {
    if (fault_link || in.motor_fault) return decide({});
    braking_ = false;
    return restart(t_s, SafetyState::kStopped, "fault cleared");
  }
  // 3. Loop stall, MCU watchdog trip: stop from the measured motion, reacquire afresh.
  const bool watchdog_trip = watchdog_rising || (watchdog && state_ == SafetyState::kFollowing);
  if (in.loop_stalled || watchdog_trip) {
    const char* cause = in.loop_stalled ? "loop stall" : "mcu watchdog tripped";
    const bool moving = state_ == SafetyState::kFollowing || state_ == SafetyState::kStopping;
    return restart(t_s, moving ? SafetyState::kStopping : state_, cause);
  }
  // 4.-6. Following, stopping, stopped, idle.
  switch (state_) {
    case SafetyState::kFollowing:
      if (overload) {
        braking_ = true;
        return transition(t_s, SafetyState::kStopping, "handle overload");
      }
      if (lost) return transition(t_s, SafetyState::kStopping, "person lost");
      if (!in.estimate_valid) return transition(t_s, SafetyState::kStopping, "estimate invalid");
      break;
    case SafetyState::kStopping:
      if (overload) braking_ = true;
      if (can_follow) {
        braking_ = false;
        return transition(t_s, SafetyState::kFollowing, "person reacquired");
      }
      if (in.at_rest) return transition(t_s, SafetyState::kStopped, "at rest");
      break;
    case SafetyState::kStopped:
      if (can_follow) {
        braking_ = false;
        return transition(t_s, SafetyState::kFollowing, "person reacquired");
      }
      break;
    case SafetyState::kIdle:
      if (can_follow) return transition(t_s, SafetyState::kFollowing, "person acquired");
      break;
    case SafetyState::kEstop:
    case SafetyState::kFault:
      break;
  }
  return decide({});
}

}  // namespace canefollow
