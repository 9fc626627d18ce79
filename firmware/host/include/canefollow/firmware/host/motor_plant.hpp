#pragma once
// A simulated M3508 + C620 + wheel for the host: first-order velocity response to the current
// command, current saturation, the no-load speed limit, the C620's 1 rpm speed resolution, and
// fault injection. Deterministic: time advances only through step(dt_s).
#include "canefollow/firmware/motor.hpp"

namespace canefollow::firmware::host {

struct MotorPlantConfig {
  /// Time constant of the wheel speed (rotor, gearbox, wheel and its share of the robot).
  double tau_s = 0.040;
  /// Steady wheel speed per amp of motor current (viscous and rolling losses): cruising at
  /// 48 rad/s takes 6 A of the C620's 20 A.
  double gain_wheel_radps_per_a = 8.0;
  double gear_ratio = 19.2;
  double max_current_a = 20.0;     // the C620 clips its command here
  double max_wheel_radps = 50.5;   // no-load speed at the output, 482 rpm
  double speed_quantum_rpm = 1.0;  // the C620 reports rotor speed in whole rpm; 0: exact
};

class MotorPlant final : public MotorInterface {
 public:
  explicit MotorPlant(const MotorPlantConfig& config = {}) : config_(config) {}

  void set_current_a(float current_a) override { current_a_ = current_a; }
  float rotor_speed_radps() const override;
  bool fault() const override { return fault_; }

  /// Advances the plant by dt_s with the current command held (zero-order hold). A faulted
  /// motor ignores its command and coasts.
  void step(double dt_s);

  /// Fault injection: the driver reports a fault and stops driving the motor.
  void set_fault(bool fault) { fault_ = fault; }
  /// Forces the state (tests, scenario starts).
  void set_wheel_speed_radps(double w) { wheel_radps_ = w; }

  /// True wheel speed at the gearbox output, in the rotor's positive direction.
  double wheel_speed_radps() const { return wheel_radps_; }
  /// The command after the driver's saturation (what the motor actually gets).
  double applied_current_a() const;

 private:
  MotorPlantConfig config_;
  double wheel_radps_ = 0.0;
  float current_a_ = 0.0f;
  bool fault_ = false;
};

}  // namespace canefollow::firmware::host
