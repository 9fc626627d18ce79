#include "canefollow/firmware/velocity_pi.hpp"

#include <algorithm>

namespace canefollow::firmware {

float VelocityPi::update(float setpoint, float measured, float dt_s) {
  const float error = setpoint - measured;
  const float proportional = gains_.kp * error;
  const float integral_next =
      std::clamp(integral_ + gains_.ki * error * dt_s, -gains_.max_output, gains_.max_output);
  const float unclamped = proportional + integral_next;
  const float output = std::clamp(unclamped, -gains_.max_output, gains_.max_output);
  // Conditional integration: while saturated, only let the integral move back from the limit.
  const bool saturated = output != unclamped;
  if (!saturated || (unclamped > 0.0f) != (error > 0.0f)) integral_ = integral_next;
  return output;
}

}  // namespace canefollow::firmware
