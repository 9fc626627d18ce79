#pragma once
// The one seam between the following loop and the world (spec/simulation.md, "One loop, two
// backends"): camera sources and the base. The real robot (V4L2 cameras, serial
// microcontroller) and the simulator (renderer or geometric cameras, simulated base running
// the firmware core) implement the same interfaces; the loop sees nothing else.
#include <array>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "canefollow/geometry/geometry.hpp"
#include "canefollow/perception/types.hpp"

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
  std::array<double, 4> w_meas_radps{};
  Vec3 force_n = Vec3::Zero();  // handle force (x, y, z) in the body frame
  bool estop_active = false;
  bool watchdog_tripped = false;
  bool motor_fault = false;
  bool remote_stop = false;
  bool link_ok = false;                // STATUS within the link timeout
  std::uint32_t rx_errors = 0;         // frames the MCU could not use (its counter)
  std::uint32_t host_rx_errors = 0;    // frames the host could not use
  std::uint32_t host_lost_frames = 0;  // gaps in the MCU's seq seen by the host
  std::uint64_t commands_sent = 0;
};

/// The base: wheel commands out, status in. `t_s` is the injected clock's time.
class BaseBackend {
 public:
  virtual ~BaseBackend() = default;
  /// Sends one command (called once per loop tick).
  virtual void write(double t_s, const WheelCommand& cmd) = 0;
  /// Returns the newest status (non-blocking).
  virtual BaseStatus read(double t_s) = 0;
};

/// One camera's output for one tick: an image (real cameras, the image-mode renderer), or
/// detections already in pixels (geometric simulation, replay). Pixels are raw (distorted).
struct CameraFrame {
  int camera = -1;
  double t_capture_s = 0.0;
  bool has_image = false;
  cv::Mat image;                         // 8-bit grayscale when has_image
  std::vector<TagDetection> detections;  // when !has_image
};

/// The cameras: all frames captured since the last call.
class CameraSource {
 public:
  virtual ~CameraSource() = default;
  /// Fills `frames` with the frames available at `t_s` (clears it first). Returns false
  /// when the source has ended (recordings) or failed.
  virtual bool read(double t_s, std::vector<CameraFrame>& frames) = 0;
};

}  // namespace canefollow
