#pragma once
// When each simulated camera captures and delivers its frames: free-running cameras at the
// loop rate, each at its own phase of the frame period, delivered capture + latency later.
// The latency has two parts: one per camera, drawn once (models and USB paths differ: 15-30
// ms), and a small per-frame jitter (the isochronous transfer is locked to the sensor's
// frame clock; what varies from frame to frame is the host's wake-up). One schedule for both
// sensing modes (geometric and image), so their frames reach the loop at the same times.
#include <cstddef>
#include <random>
#include <vector>

namespace canefollow::sim {

struct FrameTiming {
  double rate_hz = 120.0;
  double latency_s = 0.020;                // mean capture-to-delivery latency
  double camera_latency_spread_s = 0.004;  // each camera's own latency: mean +- this, uniform
  double frame_jitter_s = 0.0005;          // each frame's delivery: its camera's +- this, uniform
};

class FrameSchedule {
 public:
  /// Draws each camera's phase in [0, 1/rate) and latency, then its first frame's jitter,
  /// from `rng`. `timing` must have rate_hz > 0 and non-negative spreads.
  FrameSchedule(std::size_t n_cameras, const FrameTiming& timing, std::mt19937& rng);

  /// The earliest-captured frame whose delivery time has come by `t_s`: its camera and
  /// capture time; the camera's next frame is scheduled (its jitter redrawn from `rng`).
  /// Returns false when no frame is due. Call repeatedly to drain a tick's frames.
  bool next_due(double t_s, std::mt19937& rng, int& camera, double& t_capture_s);

  /// Camera `camera`'s own latency (without the per-frame jitter), s.
  double camera_latency_s(std::size_t camera) const { return camera_latency_s_.at(camera); }

 private:
  double period_s_;
  double jitter_s_;
  std::vector<double> camera_latency_s_;
  std::vector<double> next_capture_s_;
  std::vector<double> next_latency_s_;
};

}  // namespace canefollow::sim
