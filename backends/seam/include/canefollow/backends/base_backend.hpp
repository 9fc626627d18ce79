#pragma once
// The base half of the seam (spec/simulation.md, "One loop, two backends"): wheel commands
// out, status in. The serial microcontroller and the simulated base (running the firmware
// core) implement it. No OpenCV: a base alone (a bench, a consumer of the protocol) needs
// none of the camera half.
#include "canefollow/control/base_io.hpp"

namespace canefollow {

/// The base: wheel commands out, status in. `t_s` is the injected clock's time.
class BaseBackend {
 public:
  virtual ~BaseBackend() = default;
  /// Sends one command (called once per loop tick).
  virtual void write(double t_s, const WheelCommand& cmd) = 0;
  /// Returns the newest status (non-blocking).
  virtual BaseStatus read(double t_s) = 0;
};

}  // namespace canefollow
