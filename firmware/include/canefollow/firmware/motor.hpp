#pragma once
// The seam between the firmware core and a motor driver. On the robot, a C620 on the CAN bus
// (current command out, rotor speed in); on the host, the simulated plant (host/).

namespace canefollow::firmware {

class MotorInterface {
 public:
  virtual ~MotorInterface() = default;
  /// Motor current (torque) command in A, positive along the rotor's positive direction.
  virtual void set_current_a(float current_a) = 0;
  /// Measured rotor speed in rad/s (before the gearbox), in the rotor's positive direction.
  virtual float rotor_speed_radps() const = 0;
  /// True while the driver reports a fault (over-temperature, lost CAN, stall...).
  virtual bool fault() const = 0;
};

}  // namespace canefollow::firmware
