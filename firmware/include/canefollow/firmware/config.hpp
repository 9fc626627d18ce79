#pragma once
// The firmware's configuration: which physical motor drives which wheel, its sign, the
// gearbox, the velocity loop and the safety timings. The wire carries wheel speeds in
// eq. 12's order and sign (spec/protocol.md); everything physical is here.
#include <array>
#include <cstdint>

namespace canefollow::firmware {

/// The wheels in the wire's order (eq. 12 rows, spec/system.md section 4): w1..w4.
enum class Wheel : std::uint8_t { kRearRight = 0, kRearLeft = 1, kFrontLeft = 2, kFrontRight = 3 };
inline constexpr std::size_t kNumWheels = 4;

/// The longest watchdog timeout the firmware honours, ms: a WHEEL_CMD's `timeout_ms` above it
/// (the wire allows up to 65535) counts as this, so one command can never keep the wheels
/// turning for longer. The host's `base.command_timeout_ms` refuses values above it.
inline constexpr std::uint16_t kMaxCommandTimeoutMs = 500;
constexpr std::size_t index(Wheel w) {
  return static_cast<std::size_t>(w);
}

/// Where a wheel's motor is: its index among the board's motors (C620 CAN ID - 1) and the
/// sign that turns "positive rotor speed" into "the wheel rolls the robot forward".
struct WheelMapping {
  std::uint8_t motor_index = 0;  // 0..3
  std::int8_t sign = 1;          // +1 or -1
};

struct FirmwareConfig {
  /// Indexed by Wheel. Default board: motor 0 front-left, 1 front-right, 2 rear-left,
  /// 3 rear-right; the right-side motors are mounted mirrored, so they turn negative to roll
  /// forward. Check on the robot (a positive w must roll each wheel forward).
  std::array<WheelMapping, kNumWheels> wheels{{
      {3, -1},  // kRearRight
      {2, +1},  // kRearLeft
      {0, +1},  // kFrontLeft
      {1, -1},  // kFrontRight
  }};
  float gear_ratio = 19.2f;  // M3508: rotor turns per wheel turn

  std::uint32_t control_period_us = 2000;  // 500 Hz wheel velocity loop
  std::uint32_t status_divider = 2;        // one STATUS every 2 loop ticks: 250 Hz (>= 120 Hz)

  // Velocity PI per wheel, wheel rad/s in, motor current (A) out. On the default plant
  // (host/motor_plant.hpp: tau 40 ms, K 8 rad/s per A) these give a critically damped loop,
  // (1 + K kp)^2 = 4 tau K ki, both poles at -112 /s (9 ms), and stay stable with one tick of
  // feedback delay (CAN). A pole-cancelling PI (ki = kp / tau) would leave a 40 ms tail after
  // every saturation or push; a stiffer one (kp 2) oscillates with that delay. kp 1 A per
  // wheel rad/s is 4.4 C620 counts per rotor rpm.
  float kp_a_per_radps = 1.0f;
  float ki_a_per_rad = 60.0f;
  float max_current_a = 20.0f;    // C620 command range (+-20 A, 16384 counts)
  float max_wheel_radps = 48.0f;  // commands are clamped to this

  /// Watchdog ramp: 48 rad/s to rest in 0.12 s, inside the 200 ms of protocol.md.
  float watchdog_decel_radps2 = 400.0f;
};

/// nullptr when the configuration is usable, else a message naming the field and the allowed
/// range (the firmware has no exceptions).
const char* validate(const FirmwareConfig& config);

}  // namespace canefollow::firmware
