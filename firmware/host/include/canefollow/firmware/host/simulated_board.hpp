#pragma once
// The firmware core wired to four simulated motors: what runs on the STM32, on the host.
// The simulator and canefollow-mcu step it with simulated or steady-clock time:
//
//   board.receive(bytes, now_us); board.step(now_us); n = board.transmit(buffer);
#include <array>
#include <cstdint>
#include <span>

#include "canefollow/firmware/config.hpp"
#include "canefollow/firmware/core.hpp"
#include "canefollow/firmware/host/motor_plant.hpp"

namespace canefollow::firmware::host {

class SimulatedBoard {
 public:
  explicit SimulatedBoard(const FirmwareConfig& firmware = {}, const MotorPlantConfig& plant = {});
  SimulatedBoard(const SimulatedBoard&) = delete;  // the core points into motors_
  SimulatedBoard& operator=(const SimulatedBoard&) = delete;

  void receive(std::span<const std::uint8_t> bytes, std::uint64_t now_us) {
    core_.receive(bytes, now_us);
  }
  /// Advances the plants to now_us, then runs one control tick of the core (none while
  /// `core_running` is false: the microcontroller held in reset or booting).
  void step(std::uint64_t now_us, bool core_running = true);
  /// A reset of the microcontroller: the core re-created in its power-up state (commands,
  /// watchdog, e-stop latch, integrators and pending bytes lost) and the motor currents
  /// zeroed (the drivers lose their commands and let the wheels coast).
  void power_cycle();
  std::size_t transmit(std::span<std::uint8_t> out) { return core_.transmit(out); }

  /// True wheel speed in eq. 12 order and sign (rad/s, + rolls forward): for the simulated
  /// robot's kinematics.
  double wheel_speed_radps(Wheel w) const;
  MotorPlant& motor_of(Wheel w) { return motors_[core_.config().wheels[index(w)].motor_index]; }
  MotorPlant& motor(std::size_t motor_index) { return motors_[motor_index]; }
  McuCore& core() { return core_; }
  const McuCore& core() const { return core_; }

 private:
  std::array<MotorPlant, kNumWheels> motors_;
  McuCore core_;
  bool stepped_ = false;
  std::uint64_t last_us_ = 0;
};

}  // namespace canefollow::firmware::host
