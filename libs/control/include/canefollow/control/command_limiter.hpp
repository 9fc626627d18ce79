#pragma once
// Limits applied after the controller (spec/system.md sections 4 and 6): speed, acceleration
// and jerk of the body command, per tick with dt from the caller, whatever the request.
//
// Limits (translation as the norm of the (x, y) vector, rotation as |wz|):
//   |v_xy| <= max_speed_mps, |wz| <= max_wz_radps, and every wheel of eq. 12 within
//   base.max_wheel_radps (so the later wheel saturation has nothing left to do);
//   |a_xy| <= max_accel_mps2, |alpha| <= max_alpha_radps2, with a = (v_k - v_{k-1}) / dt;
//   |j_xy| <= max_jerk_mps3, |j_z| <= max_angular_jerk_radps3, j = (a_k - a_{k-1}) / dt.
//
// How: each tick picks an acceleration inside the jerk window |a - a_prev| <= J dt and the
// acceleration bound. It aims at the request with the jerk-limited "sqrt" profile
// |a| <= J (-dt + sqrt(dt^2 + 2 |r - v| / J)) (the acceleration that can still be ramped to
// zero before reaching r), so it approaches without overshoot. Feasibility is kept by an
// invariant: ramping the acceleration down at the jerk limit moves the velocity by
// a |a| / (2 J) per group; the four "corners" v, v + d_xy, v + d_z, v + d_xy + d_z must all
// satisfy the velocity limits (a convex set). Shrinking every group's acceleration by J dt
// keeps the invariant for any dt (the new corners lie in the box of the old ones), so the
// candidate is blended towards that always-feasible choice (bisection) when it would break
// the invariant. The result stays within every limit on every tick, for any request.
//
// A non-finite request is treated as a zero request (decelerate within the limits); a stop
// request decelerates at a given rate (<= max_accel, rotation in proportion); a non-finite or
// non-positive dt leaves the state and output unchanged. No allocation, no exceptions per tick.
#include "canefollow/config/config.hpp"
#include "canefollow/kinematics/mecanum.hpp"

namespace canefollow {

class CommandLimiter {
 public:
  /// `limits` and `base` as validate() (libs/config) allows them (asserted in debug builds):
  /// every limit > 0, stop_decel_mps2 <= max_accel_mps2.
  CommandLimiter(const LimitsConfig& limits, const BaseConfig& base);

  /// Tracks `request` within the limits.
  BodyTwist step(const BodyTwist& request, double dt_s) noexcept;
  /// Decelerates to rest at `decel_mps2` (clamped to (0, max_accel]; angular deceleration
  /// max_alpha * decel / max_accel), still within the jerk limits.
  BodyTwist stop(double decel_mps2, double dt_s) noexcept;
  /// Forgets the motion (after a cut: e-stop or fault, where the wheels are stopped at once).
  void reset() noexcept;
  /// Restarts from the measured motion `measured` at zero acceleration, so that the next
  /// command is a jerk- and acceleration-limited ramp from what the wheels really do (after a
  /// cut, a watchdog trip or a loop stall, when the commanded and the real motion differ).
  /// The twist is first brought inside the velocity limits (wheels included), so the
  /// feasibility invariant holds; a non-finite one resyncs to rest.
  void resync(const BodyTwist& measured) noexcept;

  const BodyTwist& velocity() const { return v_; }
  const BodyTwist& acceleration() const { return a_; }
  bool at_rest(double tol = 1e-6) const noexcept;
  const LimitsConfig& limits() const { return lim_; }

 private:
  BodyTwist advance(const BodyTwist& request, double accel_xy, double alpha, double dt_s) noexcept;
  bool feasible(const BodyTwist& v_new, const BodyTwist& a_new) const noexcept;

  LimitsConfig lim_;
  MecanumKinematics kin_;
  double max_wheel_radps_;
  BodyTwist v_{};
  BodyTwist a_{};
};

}  // namespace canefollow
