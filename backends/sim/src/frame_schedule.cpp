#include "canefollow/sim/frame_schedule.hpp"

namespace canefollow::sim {

FrameSchedule::FrameSchedule(std::size_t n_cameras, const FrameTiming& timing, std::mt19937& rng)
    : period_s_(1.0 / timing.rate_hz), jitter_s_(timing.frame_jitter_s) {
  std::uniform_real_distribution<double> phase(0.0, period_s_);
  std::uniform_real_distribution<double> spread(-timing.camera_latency_spread_s,
                                                timing.camera_latency_spread_s);
  std::uniform_real_distribution<double> jitter(-jitter_s_, jitter_s_);
  for (std::size_t i = 0; i < n_cameras; ++i) {
    next_capture_s_.push_back(phase(rng));
    camera_latency_s_.push_back(timing.latency_s + spread(rng));
    next_latency_s_.push_back(camera_latency_s_.back() + jitter(rng));
  }
}

bool FrameSchedule::next_due(double t_s, std::mt19937& rng, int& camera, double& t_capture_s) {
  const std::size_t n = next_capture_s_.size();
  std::size_t best = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (next_capture_s_[i] + next_latency_s_[i] <= t_s &&
        (best == n || next_capture_s_[i] < next_capture_s_[best])) {
      best = i;
    }
  }
  if (best == n) return false;
  camera = static_cast<int>(best);
  t_capture_s = next_capture_s_[best];
  next_capture_s_[best] += period_s_;
  std::uniform_real_distribution<double> jitter(-jitter_s_, jitter_s_);
  next_latency_s_[best] = camera_latency_s_[best] + jitter(rng);
  return true;
}

}  // namespace canefollow::sim
