#pragma once
// One axis of the outer-loop PID (spec/system.md section 4, "Cascade control").
//
//   u = kp e + I + D,   e = setpoint - measurement
//   I += ki e dt, clamped to |I| <= i_limit (output units), and not integrated at all on a
//        tick whose unclamped output already saturates in the direction e pushes it
//        (conditional integration: the integrator cannot wind up against the limit)
//   D  = -kd * LPF(d measurement / dt): derivative ON THE MEASUREMENT, so a step of the
//        setpoint gives no derivative kick; the raw derivative goes through a first-order
//        low-pass at d_cutoff_hz, discretised exactly: y += (1 - exp(-2 pi fc dt)) (x - y),
//        which is stable for any dt.
//   output = clamp(u, -out_limit, out_limit)
//
// dt comes from the caller. A non-finite setpoint, measurement or dt, or dt <= 0, changes no
// state and returns 0 (no information, no command); the next valid sample restarts the
// derivative (no derivative across a gap). No allocation, no exceptions after construction.
#include "canefollow/config/config.hpp"

namespace canefollow {

class Pid {
 public:
  /// `cfg` within the parameter table's ranges of control.pid_*.* (validate(); asserted in
  /// debug builds): gains and i_limit >= 0, d_cutoff_hz and out_limit > 0.
  explicit Pid(const PidAxisConfig& cfg);

  /// One tick; returns the clamped output.
  double update(double setpoint, double measurement, double dt_s) noexcept;
  void reset() noexcept;

  double integral() const { return integral_; }
  double derivative_term() const { return d_term_; }
  const PidAxisConfig& config() const { return cfg_; }

 private:
  PidAxisConfig cfg_;
  double integral_ = 0.0;    // I, in output units
  double d_filtered_ = 0.0;  // LPF(d measurement / dt)
  double d_term_ = 0.0;      // -kd * d_filtered_
  double prev_measurement_ = 0.0;
  bool has_prev_ = false;
};

}  // namespace canefollow
