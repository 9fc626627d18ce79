#include "canefollow/metrics/transient_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace canefollow {

const char* to_string(TransientKind k) noexcept {
  return k == TransientKind::kStop ? "stop" : "stumble";
}

TransientTracker::TransientTracker(const TransientParams& params, std::vector<double> stumble_t_s,
                                   std::size_t expected_events)
    : p_(params), stumbles_(std::move(stumble_t_s)) {
  std::sort(stumbles_.begin(), stumbles_.end());
  events_.reserve(expected_events + stumbles_.size());
  run_start_s_.reserve(expected_events + stumbles_.size());
}

void TransientTracker::open(TransientKind kind, const TransientTick& tick) {
  TransientEvent e;
  e.kind = kind;
  e.t_s = tick.t_s;
  e.heading_rad = have_heading_ ? walk_heading_rad_ : tick.X_world_pelvis.theta;
  e.window_start_s = tick.t_s;
  e.t_overshoot_s = tick.t_s;
  e.window_end_s = tick.t_s;
  e.recovery_s = kNan;
  if (kind == TransientKind::kStop) {
    // The person slowing down before the stop: the ticks of the last lookback_s.
    for (std::size_t k = ring_size_; k > 0; --k) {
      const TransientTick& old = ring_[(ring_next_ + kRing - k) % kRing];
      if (old.t_s < tick.t_s - p_.lookback_s - 1e-9) continue;
      e.window_start_s = std::min(e.window_start_s, old.t_s);
      overshoot(e, old);
    }
  }
  events_.push_back(e);
  run_start_s_.push_back(kNan);
}

void TransientTracker::overshoot(TransientEvent& e, const TransientTick& tick) const {
  if (!std::isfinite(tick.p_world_target.x()) || !std::isfinite(tick.p_world_target.y())) return;
  const Vec2 d = tick.p_world_target - Vec2(tick.X_world_pelvis.x, tick.X_world_pelvis.y);
  const double along = d.x() * std::cos(e.heading_rad) + d.y() * std::sin(e.heading_rad);
  if (along > e.overshoot_m) {
    e.overshoot_m = along;
    e.t_overshoot_s = tick.t_s;
  }
}

void TransientTracker::add(const TransientTick& tick) {
  // Onsets: a stumble at its start time; a stop on the first tick below the stop speed after a
  // walk. The walking direction is that of the tick before (the heading while walking).
  while (next_stumble_ < stumbles_.size() && stumbles_[next_stumble_] <= tick.t_s) {
    open(TransientKind::kStumble, tick);
    ++next_stumble_;
  }
  if (walked_ && tick.person_speed_mps < p_.stop_speed_mps) {
    open(TransientKind::kStop, tick);
    walked_ = false;
  }
  if (tick.person_speed_mps >= p_.walk_speed_mps) {
    walked_ = true;
    walk_heading_rad_ = tick.X_world_pelvis.theta;
    have_heading_ = true;
  }

  const bool under = std::isfinite(tick.err_xy_m) && tick.err_xy_m < p_.recovered_xy_m;
  bool all_closed_so_far = true;
  for (std::size_t i = first_open_; i < events_.size(); ++i) {
    TransientEvent& e = events_[i];
    if (e.window_open) {
      if (tick.t_s - e.t_s >= p_.window_s && tick.person_speed_mps >= p_.stop_speed_mps) {
        e.window_open = false;  // the window's time is up and the person is moving again
      } else {
        e.window_end_s = tick.t_s;
        overshoot(e, tick);
      }
    }
    if (e.recovery_open) {
      double& run = run_start_s_[i];
      if (!under) {
        run = kNan;
      } else {
        if (std::isnan(run)) run = tick.t_s;
        if (tick.t_s - run >= p_.recovered_hold_s - 1e-9) {
          e.recovery_s = run - e.t_s;
          e.recovery_open = false;
        }
      }
    }
    if (all_closed_so_far && !e.window_open && !e.recovery_open) {
      first_open_ = i + 1;
    } else {
      all_closed_so_far = false;
    }
  }
  ring_[ring_next_] = tick;
  ring_next_ = (ring_next_ + 1) % kRing;
  ring_size_ = std::min(ring_size_ + 1, kRing);
}

TransientSummary summarize(const std::vector<TransientEvent>& events) {
  TransientSummary s;
  s.events = events.size();
  s.max_overshoot_m = events.empty() ? kNan : 0.0;
  s.max_recovery_s = kNan;
  for (const TransientEvent& e : events) {
    (e.kind == TransientKind::kStop ? s.stops : s.stumbles) += 1;
    s.max_overshoot_m = std::max(s.max_overshoot_m, e.overshoot_m);
    if (std::isnan(e.recovery_s)) {
      ++s.not_recovered;
    } else {
      s.max_recovery_s =
          std::isnan(s.max_recovery_s) ? e.recovery_s : std::max(s.max_recovery_s, e.recovery_s);
    }
  }
  return s;
}

}  // namespace canefollow
