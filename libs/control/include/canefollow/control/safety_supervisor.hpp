#pragma once
// The safety supervisor (spec/system.md section 6): a state machine above the controller that
// decides, each tick, whether the controller's command may pass, the robot must stop or brake,
// or motion must be cut. Pure: the time comes from the caller, no I/O, no allocation or
// exceptions per tick; events go to a fixed-capacity ring and are returned per tick.
//
// States and rules, in priority order each tick (at most one transition per tick; a
// "self-transition" event, from and to the same state, records something seen without a
// change of state):
// 1. e-stop: the operator's command, the STATUS remote-stop flag, or a rising edge of the
//    STATUS e-stop-active flag -> estop at once (action cut: zero wheels, e-stop flag set, no
//    ramp). The e-stop latches (ISO 13850): when the operator command and the remote stop are
//    both clear again, the state stays estop (event "e-stop released (awaiting reset)"; the
//    wheels stay cut and the WHEEL_CMD e-stop flag stays set, so the MCU's latch holds too)
//    until a deliberate reset: a rising edge of operator_reset after the release -> stopped
//    ("e-stop reset"), then following again only by rule 6. A reset while the e-stop is still
//    engaged is not acted on (one event "reset ignored (e-stop engaged)" per press); one in
//    the very tick of the release is dropped (a reset comes after the release). Only the
//    rising edge of e-stop-active counts: the MCU's latched flag is cleared by our enabled
//    zero commands after the reset, per protocol.md.
// 2. fault: a lost link (a STATUS has been seen but link_ok is false) or a STATUS motor fault
//    -> fault (action cut, enable cleared). Left for stopped when both clear ("fault
//    cleared").
// 3. loop stall or MCU watchdog trip: the loop's tick came later than the MCU's command
//    timeout after the previous one (loop_stalled), or the STATUS watchdog flag rose (or is
//    set while following): the MCU has stopped taking our commands and ramped the wheels
//    down on its own. From following or stopping -> stopping ("loop stall" or "mcu watchdog
//    tripped"); in idle or stopped a self-transition event. The watchdog flag is set at
//    start-up until our first enabled command, so only a rise after it has cleared counts.
// On leaving estop or fault, and on rule 3, the decision asks for a resync (the limiter
// restarts from the measured motion, so the next command is a ramp from what the wheels do)
// and the steady run of rule 6 starts afresh: one that ran through the fault, the e-stop or
// the stall does not count.
// 4. handle load: the magnitude of the 3-axis force |(fx, fy, fz)| (leaning on the cane
//    pushes down, so fz counts as much as fx and fy) > handle_force_limit_n (or a non-finite
//    force: fail safe) while following -> stopping with action brake (deceleration
//    max_accel, faster than a normal stop), then stopped; held there while the load stays at
//    or above handle_force_release_n and for reacquire_s after it falls below, then following
//    again by rule 6.
// 5. person lost: no detection of either leg for lost_timeout_s (t - t_last >= timeout), or a
//    non-finite estimate, while following -> stopping (action stop at stop_decel_mps2) ->
//    stopped once the commanded motion is at rest.
// 6. reacquire: from idle, stopping or stopped, following resumes when the person is seen
//    steadily: a run of detections with no gap longer than safety.reacquire_max_gap_s, lasting
//    at least reacquire_s, in which EACH leg was detected at least once (one leg may be hidden
//    behind the other on some ticks, as when walking, but both must be tracked), with a finite
//    estimate, a STATUS seen (the base is there) without the watchdog flag (the MCU takes our
//    commands) and no handle hold.
// idle is the start state, until the person is first seen steadily.
#include <array>
#include <cstddef>
#include <cstdint>

#include "canefollow/config/config.hpp"

namespace canefollow {

enum class SafetyState : std::uint8_t { kIdle, kFollowing, kStopping, kStopped, kEstop, kFault };
/// "idle", "following", "stopping", "stopped", "estop", "fault" (the log's safety_state).
const char* to_string(SafetyState s) noexcept;

/// What to do with the controller's command this tick.
enum class SafetyAction : std::uint8_t {
  kFollow,  // pass the controller's command (through the limiter)
  kStop,    // decelerate to rest at decel_mps2 (through the limiter)
  kBrake,   // decelerate to rest at the maximum deceleration (through the limiter)
  kCut,     // zero wheels at once, no ramp (enable cleared; e-stop flag in estop)
};

/// One transition. `cause` points to a string literal (static storage, never freed).
struct SafetyEvent {
  double t_s = 0.0;
  SafetyState from = SafetyState::kIdle;
  SafetyState to = SafetyState::kIdle;
  const char* cause = "";
};

/// What the supervisor reads each tick.
struct SafetyInputs {
  bool left_seen = false;       // at least one (camera, tag) detection of the left leg
  bool right_seen = false;      // ... of the right leg
  bool estimate_valid = false;  // est_phc finite
  bool operator_estop = false;  // the operator's e-stop command (host side), engaged while true
  bool operator_reset = false;  // the operator's e-stop reset (host side): a rising edge counts
  bool loop_stalled = false;    // this tick came later than the MCU's command timeout
  // From the base (BaseStatus).
  bool status_valid = false;  // at least one STATUS since start
  bool link_ok = false;
  bool estop_active = false;
  bool remote_stop = false;
  bool motor_fault = false;
  bool watchdog_tripped = false;  // the MCU's watchdog flag (no valid command for timeout_ms)
  double force_x_n = 0.0;         // handle force in the body frame
  double force_y_n = 0.0;
  double force_z_n = 0.0;  // vertical: leaning on the cane pushes down (negative)
  // From the limiter: the commanded motion has come to rest.
  bool at_rest = true;
};

struct SafetyDecision {
  SafetyState state = SafetyState::kIdle;
  SafetyAction action = SafetyAction::kStop;
  double decel_mps2 = 0.0;  // for kStop and kBrake
  bool enable = true;       // false for kCut
  bool estop = false;       // the WHEEL_CMD e-stop flag
  bool resync = false;      // restart the limiter from the measured motion (rule 3, after a cut)
  bool has_event = false;
  SafetyEvent event;  // this tick's transition when has_event
};

class SafetySupervisor {
 public:
  static constexpr std::size_t kEventCapacity = 256;

  /// `safety` and `limits` as validate() (libs/config) allows them (asserted in debug builds):
  /// times and forces > 0, the release force below the limit.
  SafetySupervisor(const SafetyConfig& safety, const LimitsConfig& limits);

  SafetyDecision step(double t_s, const SafetyInputs& in) noexcept;

  SafetyState state() const { return state_; }
  /// Events recorded since start (may exceed the ring's capacity).
  std::size_t total_events() const { return total_events_; }
  /// Events still in the ring (the newest min(total, capacity)).
  std::size_t retained_events() const;
  /// The i-th retained event, oldest first (i < retained_events()).
  const SafetyEvent& event(std::size_t i) const;

 private:
  SafetyDecision transition(double t_s, SafetyState to, const char* cause) noexcept;
  SafetyDecision decide(SafetyDecision d) const noexcept;
  // A transition after which the limiter restarts from the measured motion and the steady
  // run of rule 6 starts afresh.
  SafetyDecision restart(double t_s, SafetyState to, const char* cause) noexcept;
  SafetyDecision enter_estop(double t_s, const char* cause) noexcept;

  SafetyConfig cfg_;
  LimitsConfig lim_;
  SafetyState state_ = SafetyState::kIdle;
  bool braking_ = false;       // the current stop is a brake (handle overload)
  bool force_hold_ = false;    // load above the limit, not yet below the release force
  double t_release_ = -1e300;  // when the load fell below the release force
  bool seen_any_ = false;
  double t_last_any_ = 0.0;
  bool run_active_ = false;
  double t_run_start_ = 0.0;
  bool run_left_ = false;
  bool run_right_ = false;
  bool prev_estop_active_ = false;
  bool estop_released_ = false;  // in estop: the e-stop inputs are clear, awaiting a reset
  bool prev_reset_ = false;
  bool prev_watchdog_ = true;  // the MCU starts with the flag set until our first command
  std::array<SafetyEvent, kEventCapacity> ring_{};
  std::size_t total_events_ = 0;
};

}  // namespace canefollow
