#pragma once
// One wheel's velocity PI (spec/system.md section 4, inner loop at 500 Hz), with current
// saturation and conditional-integration anti-windup.

namespace canefollow::firmware {

struct VelocityPiGains {
  float kp = 0.0f;          // A per rad/s
  float ki = 0.0f;          // A per rad
  float max_output = 0.0f;  // |output| cap, A
};

class VelocityPi {
 public:
  explicit VelocityPi(const VelocityPiGains& gains) : gains_(gains) {}
  /// One step: setpoint and measurement in rad/s, dt in s; returns the current in A.
  float update(float setpoint, float measured, float dt_s);
  void reset() { integral_ = 0.0f; }
  float integral() const { return integral_; }

 private:
  VelocityPiGains gains_;
  float integral_ = 0.0f;  // A
};

}  // namespace canefollow::firmware
