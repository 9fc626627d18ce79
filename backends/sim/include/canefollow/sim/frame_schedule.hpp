#pragma once
// When each simulated camera captures and delivers its frames: free-running cameras at the
// loop rate, each at its own phase of the frame period, delivered capture + latency (with
// jitter) later. One schedule for both sensing modes (geometric and image), so their frames
// reach the loop at the same times.
#include <cstddef>
#include <random>
#include <vector>

namespace canefollow::sim {

class FrameSchedule {
 public:
  /// Draws each camera's phase in [0, 1/rate) and first latency from `rng`.
  FrameSchedule(std::size_t n_cameras, double rate_hz, double latency_s, double latency_jitter_s,
                std::mt19937& rng);

  /// The earliest-captured frame whose delivery time has come by `t_s`: its camera and
  /// capture time; the camera's next frame is scheduled (latency redrawn from `rng`).
  /// Returns false when no frame is due. Call repeatedly to drain a tick's frames.
  bool next_due(double t_s, std::mt19937& rng, int& camera, double& t_capture_s);

 private:
  double period_s_;
  double latency_s_;
  double jitter_s_;
  std::vector<double> next_capture_s_;
  std::vector<double> next_latency_s_;
};

}  // namespace canefollow::sim
