#pragma once
// The microcontroller's core: protocol endpoint, watchdog, e-stop, the four wheel velocity
// loops. Portable C++: no heap, no exceptions, no OS, no threads. The board (or the host
// simulator) calls it from one loop with its own microsecond clock:
//
//   core.receive(rx_bytes, now_us);  // whenever bytes arrive
//   core.step(now_us);               // every control_period_us (500 Hz)
//   n = core.transmit(tx_buffer);    // bytes to send on the UART
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "canefollow/firmware/config.hpp"
#include "canefollow/firmware/motor.hpp"
#include "canefollow/firmware/velocity_pi.hpp"
#include "canefollow/protocol/protocol.hpp"

namespace canefollow::firmware {

class McuCore {
 public:
  /// `motors` indexed by motor index (config.wheels[].motor_index); none may be null. The
  /// configuration must pass validate().
  McuCore(const FirmwareConfig& config, const std::array<MotorInterface*, kNumWheels>& motors);

  /// Feeds received UART bytes (any chunking). WHEEL_CMD and PING act at once.
  void receive(std::span<const std::uint8_t> bytes, std::uint64_t now_us);
  /// One control tick: inputs, watchdog, setpoints, PI, motor currents, STATUS.
  void step(std::uint64_t now_us);
  /// Moves up to out.size() pending bytes into `out`; returns how many.
  std::size_t transmit(std::span<std::uint8_t> out);
  std::size_t tx_pending() const { return tx_size_; }

  // Board inputs.
  void set_remote_stop(bool pressed) { remote_stop_ = pressed; }
  void set_handle_force_n(const std::array<float, 3>& force_n) { force_n_ = force_n; }

  // State, for the board's LEDs, the simulator and tests.
  bool estop_active() const { return estop_latched_; }
  bool watchdog_tripped() const { return watchdog_tripped_; }
  bool motor_fault() const { return motor_fault_; }
  bool remote_stop() const { return remote_stop_; }
  std::uint16_t status_flags() const;
  float wheel_setpoint_radps(Wheel w) const { return setpoint_radps_[index(w)]; }
  float wheel_measured_radps(Wheel w) const { return measured_radps_[index(w)]; }
  const protocol::DecoderStats& rx_stats() const { return decoder_.stats(); }
  /// Frames that could not be used: decoder drops plus commands with non-finite speeds.
  std::uint32_t rx_errors() const { return decoder_.stats().dropped_total() + invalid_commands_; }
  std::uint32_t tx_overflows() const { return tx_overflows_; }
  const FirmwareConfig& config() const { return config_; }

 private:
  void handle(const protocol::Message& m, std::uint64_t now_us);
  void handle_wheel_cmd(const protocol::WheelCmd& cmd, std::uint64_t now_us);
  void send_status(std::uint64_t now_us);
  template <typename Msg>
  void send(const Msg& m);

  FirmwareConfig config_;
  std::array<MotorInterface*, kNumWheels> motors_;
  std::array<VelocityPi, kNumWheels> pi_;
  protocol::StreamDecoder decoder_;

  // Newest valid command.
  bool has_command_ = false;
  std::uint64_t last_command_us_ = 0;
  std::uint32_t timeout_us_ = 1000u * protocol::kDefaultTimeoutMs;
  bool enable_ = false;
  std::array<float, kNumWheels> command_radps_{};

  // Safety state. At power-up the watchdog counts as tripped: nothing commands the wheels.
  bool watchdog_tripped_ = true;
  bool estop_latched_ = false;
  bool remote_stop_ = false;
  bool motor_fault_ = false;
  std::uint32_t invalid_commands_ = 0;

  std::array<float, kNumWheels> setpoint_radps_{};
  std::array<float, kNumWheels> measured_radps_{};
  std::array<float, 3> force_n_{};
  bool stepped_ = false;
  std::uint64_t last_step_us_ = 0;
  std::uint32_t tick_ = 0;

  std::uint8_t tx_seq_ = 0;
  static constexpr std::size_t kTxCapacity = 512;
  std::array<std::uint8_t, kTxCapacity> tx_{};  // ring buffer
  std::size_t tx_head_ = 0;
  std::size_t tx_size_ = 0;
  std::uint32_t tx_overflows_ = 0;
};

}  // namespace canefollow::firmware
