#include "canefollow/control/pid.hpp"

#include <algorithm>
#include <cmath>

#include "canefollow/geometry/expects.hpp"

namespace canefollow {

Pid::Pid(const PidAxisConfig& cfg) : cfg_(cfg) {
  // The parameter table's ranges of control.pid_*.* (validate()).
  CF_EXPECTS(cfg.kp >= 0.0 && cfg.ki >= 0.0 && cfg.kd >= 0.0, "pid gains >= 0");
  CF_EXPECTS(cfg.d_cutoff_hz > 0.0, "pid d_cutoff_hz > 0");
  CF_EXPECTS(cfg.i_limit >= 0.0 && cfg.out_limit > 0.0, "pid i_limit >= 0, out_limit > 0");
}

void Pid::reset() noexcept {
  integral_ = 0.0;
  d_filtered_ = 0.0;
  d_term_ = 0.0;
  prev_measurement_ = 0.0;
  has_prev_ = false;
}

double Pid::update(double setpoint, double measurement, double dt_s) noexcept {
  if (!std::isfinite(setpoint) || !std::isfinite(measurement) || !std::isfinite(dt_s) ||
      dt_s <= 0.0 || !std::isfinite(setpoint - measurement)) {
    has_prev_ = false;
    return 0.0;
  }
  const double error = setpoint - measurement;

  // Derivative on the measurement, first-order filtered.
  if (has_prev_) {
    const double raw = (measurement - prev_measurement_) / dt_s;
    const double alpha = 1.0 - std::exp(-2.0 * kPi * cfg_.d_cutoff_hz * dt_s);
    if (std::isfinite(raw)) d_filtered_ += alpha * (raw - d_filtered_);
  }
  prev_measurement_ = measurement;
  has_prev_ = true;
  d_term_ = -cfg_.kd * d_filtered_;

  // Conditional integration: skip when the output without this tick's increment already
  // saturates in the direction the error would push the integral.
  const double p_term = cfg_.kp * error;
  const double unclamped = p_term + integral_ + d_term_;
  const bool pushing_further =
      (unclamped >= cfg_.out_limit && error > 0.0) || (unclamped <= -cfg_.out_limit && error < 0.0);
  const double increment = cfg_.ki * error * dt_s;
  if (!pushing_further && std::isfinite(increment)) {
    integral_ = std::clamp(integral_ + increment, -cfg_.i_limit, cfg_.i_limit);
  }
  const double u = p_term + integral_ + d_term_;
  if (!std::isfinite(u)) return 0.0;  // overflow of finite but enormous inputs
  return std::clamp(u, -cfg_.out_limit, cfg_.out_limit);
}

}  // namespace canefollow
