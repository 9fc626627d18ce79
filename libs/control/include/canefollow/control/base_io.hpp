#pragma once
// What the control path sends to the base and reads back from it: the wheel command and the
// base's status (protocol.md WHEEL_CMD and STATUS, plus the host's view of the link). Plain
// data without OpenCV, shared by the command pipeline and the base half of the seam
// (backends/seam/base_backend.hpp), as ros2_control's hardware_component_interface types are.
#include <array>
#include <cstdint>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

/// A wheel command in eq. 12's order and sign (rad/s of the wheel, positive rolls forward).
struct WheelCommand {
  std::array<double, 4> w_radps{};
  bool enable = false;  // clear: wheels actively held at zero
  bool estop = false;
  std::uint16_t timeout_ms = 100;
};

/// What the base reports (protocol.md STATUS), plus the host's view of the link.
struct BaseStatus {
  bool valid = false;         // at least one STATUS since start
  double t_received_s = 0.0;  // host time of the newest STATUS
  std::uint32_t mcu_time_us = 0;
  std::array<double, 4> w_meas_radps{};  // eq. 12 order
  Vec3 force_n = Vec3::Zero();           // handle force (x, y, z) in the body frame
  bool estop_active = false;
  bool watchdog_tripped = false;  // the MCU's watchdog flag
  bool motor_fault = false;
  bool remote_stop = false;
  bool link_ok = false;                // STATUS within the link timeout
  std::uint32_t rx_errors = 0;         // frames the MCU could not use (its counter)
  std::uint32_t host_rx_errors = 0;    // frames the host could not use
  std::uint32_t host_lost_frames = 0;  // gaps in the MCU's seq seen by the host
  std::uint64_t commands_sent = 0;
};

}  // namespace canefollow
