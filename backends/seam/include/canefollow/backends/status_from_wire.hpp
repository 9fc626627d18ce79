#pragma once
// The seam's BaseStatus from a decoded STATUS message (spec/protocol.md): shared by the real
// robot's SerialBase and the simulator's SimBase, which both hear the MCU through the protocol.
#include "canefollow/backends/base_backend.hpp"
#include "canefollow/protocol/protocol.hpp"

namespace canefollow {

/// Fills every field a STATUS carries except rx_errors (whose 16-bit counter each backend
/// accumulates its own way), stamping it with the host time it was received.
inline void apply_status(const protocol::Status& s, double t_received_s, BaseStatus& out) {
  out.valid = true;
  out.t_received_s = t_received_s;
  out.mcu_time_us = s.mcu_time_us;
  for (std::size_t i = 0; i < 4; ++i) out.w_meas_radps[i] = s.w_radps[i];
  out.force_n = Vec3(s.force_n[0], s.force_n[1], s.force_n[2]);
  out.estop_active = (s.flags & protocol::kStatusFlagEstop) != 0;
  out.watchdog_tripped = (s.flags & protocol::kStatusFlagWatchdog) != 0;
  out.motor_fault = (s.flags & protocol::kStatusFlagMotorFault) != 0;
  out.remote_stop = (s.flags & protocol::kStatusFlagRemoteStop) != 0;
}

}  // namespace canefollow
