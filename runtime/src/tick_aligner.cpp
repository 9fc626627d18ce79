#include "canefollow/runtime/tick_aligner.hpp"

#include <algorithm>
#include <cmath>

namespace canefollow {

namespace {
constexpr double kShiftPeriods = 0.3;
}  // namespace

TickAligner::TickAligner(double period_s, int window_ticks, double min_share)
    : period_s_(period_s),
      window_ticks_(std::max(1, window_ticks)),
      min_ticks_(std::max(1, static_cast<int>(std::ceil(min_share * window_ticks_)))) {}

double TickAligner::observe(const std::vector<CameraFrame>& frames) {
  seen_.fill(0);
  for (const CameraFrame& f : frames) {
    if (f.camera < 0 || f.camera >= kMaxCameras) continue;
    ++seen_[static_cast<std::size_t>(f.camera)];
  }
  for (std::size_t c = 0; c < seen_.size(); ++c) {
    if (seen_[c] > 0) active_[c] = true;
    if (!active_[c]) continue;  // not started (first frames in flight) or not there
    if (seen_[c] == 0) ++empty_[c];
    if (seen_[c] >= 2) ++double_[c];
  }
  if (++ticks_ < window_ticks_) return 0.0;
  bool straddling = false;
  for (std::size_t c = 0; c < seen_.size(); ++c) {
    // A failed or dropping camera has empty ticks but no double ones: not straddling.
    straddling = straddling || (empty_[c] >= min_ticks_ && double_[c] >= min_ticks_);
  }
  ticks_ = 0;
  empty_.fill(0);
  double_.fill(0);
  if (!straddling) return 0.0;
  ++shifts_;
  return kShiftPeriods * period_s_;
}

}  // namespace canefollow
