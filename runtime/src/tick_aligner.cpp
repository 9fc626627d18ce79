#include "canefollow/runtime/tick_aligner.hpp"

#include <algorithm>
#include <cmath>

namespace canefollow {

namespace {
constexpr double kShiftPeriods = 0.3;
constexpr double kWaitMarginPeriods = 0.1;  // how far after a camera's arrivals ticks go
constexpr double kMinGainPeriods = 0.1;     // per camera: smaller gains are left alone
}  // namespace

TickAligner::TickAligner(double period_s, int window_ticks, double min_share)
    : period_s_(period_s),
      window_ticks_(std::max(1, window_ticks)),
      min_ticks_(std::max(1, static_cast<int>(std::ceil(min_share * window_ticks_)))) {}

double TickAligner::observe(const std::vector<CameraFrame>& frames, double t_s) {
  seen_.fill(0);
  for (const CameraFrame& f : frames) {
    if (f.camera < 0 || f.camera >= kMaxCameras) continue;
    const auto c = static_cast<std::size_t>(f.camera);
    ++seen_[c];
    const double wait_s = t_s - f.t_arrival_s;
    if (!std::isfinite(wait_s) || wait_s < 0.0) continue;
    wait_min_s_[c] = waits_[c] == 0 ? wait_s : std::min(wait_min_s_[c], wait_s);
    wait_max_s_[c] = waits_[c] == 0 ? wait_s : std::max(wait_max_s_[c], wait_s);
    wait_sum_s_[c] += wait_s;
    ++waits_[c];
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
  const double move_s = straddling ? 0.0 : latency_move_s();
  ticks_ = 0;
  empty_.fill(0);
  double_.fill(0);
  waits_.fill(0);
  wait_sum_s_.fill(0.0);
  if (straddling) {
    ++shifts_;
    return kShiftPeriods * period_s_;
  }
  if (move_s <= 0.0) return 0.0;
  ++shifts_;
  ++latency_shifts_;
  return period_s_ - move_s;  // a period less the move: the ticks come move_s earlier
}

double TickAligner::latency_move_s() const {
  // Cameras with waits on at least half of the window's ticks, each with its mean wait and
  // the margin its arrivals need: kWaitMarginPeriods plus the spread of its waits.
  std::array<double, kMaxCameras> mean_s{}, margin_s{};
  std::size_t n = 0;
  for (std::size_t c = 0; c < waits_.size(); ++c) {
    if (2 * waits_[c] < window_ticks_) continue;
    // Waits that wrap (some just after the tick, some a period later) are no steady phase.
    if (wait_max_s_[c] - wait_min_s_[c] > 0.5 * period_s_) return 0.0;
    mean_s[n] = wait_sum_s_[c] / waits_[c];
    margin_s[n] = kWaitMarginPeriods * period_s_ + (wait_max_s_[c] - wait_min_s_[c]);
    ++n;
  }
  if (n == 0) return 0.0;
  // The summed wait after moving the ticks earlier by d > 0: a camera left fewer than its
  // margin after its arrivals would arrive just after the tick and wait a period more.
  auto cost = [&](double d) {
    double sum = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double w = mean_s[k] - d;
      sum += w < margin_s[k] ? w + period_s_ : w;
    }
    return sum;
  };
  double now = 0.0;  // the waits as they are
  for (std::size_t k = 0; k < n; ++k) now += mean_s[k];
  double best_d = 0.0, best = now;
  for (std::size_t k = 0; k < n; ++k) {
    const double d = mean_s[k] - margin_s[k];
    if (d <= 0.0 || d >= period_s_) continue;
    const double c = cost(d);
    if (c < best) {
      best = c;
      best_d = d;
    }
  }
  return now - best > kMinGainPeriods * period_s_ * static_cast<double>(n) ? best_d : 0.0;
}

}  // namespace canefollow
