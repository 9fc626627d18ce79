#include "canefollow/firmware/host/motor_plant.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "canefollow/firmware/host/simulated_board.hpp"

namespace canefollow::firmware::host {

double MotorPlant::applied_current_a() const {
  if (fault_ || !std::isfinite(current_a_)) return 0.0;
  return std::clamp(static_cast<double>(current_a_), -config_.max_current_a, config_.max_current_a);
}

void MotorPlant::step(double dt_s) {
  if (!(dt_s > 0.0)) return;
  // tau * dw/dt = K * i - w, exact over the step for a held current.
  const double target = config_.gain_wheel_radps_per_a * applied_current_a();
  wheel_radps_ += (target - wheel_radps_) * (1.0 - std::exp(-dt_s / config_.tau_s));
  wheel_radps_ = std::clamp(wheel_radps_, -config_.max_wheel_radps, config_.max_wheel_radps);
}

float MotorPlant::rotor_speed_radps() const {
  double rotor_radps = wheel_radps_ * config_.gear_ratio;
  if (config_.speed_quantum_rpm > 0.0) {
    const double quantum_radps = config_.speed_quantum_rpm * 2.0 * std::numbers::pi / 60.0;
    rotor_radps = std::round(rotor_radps / quantum_radps) * quantum_radps;
  }
  return static_cast<float>(rotor_radps);
}

SimulatedBoard::SimulatedBoard(const FirmwareConfig& firmware, const MotorPlantConfig& plant)
    : motors_{MotorPlant(plant), MotorPlant(plant), MotorPlant(plant), MotorPlant(plant)},
      core_(firmware, {&motors_[0], &motors_[1], &motors_[2], &motors_[3]}) {}

void SimulatedBoard::step(std::uint64_t now_us, bool core_running) {
  if (stepped_ && now_us > last_us_) {
    const double dt_s = static_cast<double>(now_us - last_us_) * 1e-6;
    for (MotorPlant& m : motors_) m.step(dt_s);
  }
  stepped_ = true;
  last_us_ = now_us;
  if (core_running) core_.step(now_us);
}

void SimulatedBoard::power_cycle() {
  const FirmwareConfig firmware = core_.config();
  core_ = McuCore(firmware, {&motors_[0], &motors_[1], &motors_[2], &motors_[3]});
  for (MotorPlant& m : motors_) m.set_current_a(0.0f);
}

double SimulatedBoard::wheel_speed_radps(Wheel w) const {
  const WheelMapping& map = core_.config().wheels[index(w)];
  return static_cast<double>(map.sign) * motors_[map.motor_index].wheel_speed_radps();
}

}  // namespace canefollow::firmware::host
