#pragma once
// The end of a run whose cameras have all ended (docs/capture.md, "Faulty recordings"): every
// device unplugged, or the recording of --frames played out. Ending the run there would cut
// the wheels at whatever speed the robot was following; instead the loop goes on without
// frames, the safety supervisor loses the person after safety.lost_timeout_s and brakes at
// limits.stop_decel_mps2 (`following -> stopping -> stopped`), and the run ends at the first
// tick at rest (a state other than following and stopping). run_following's last command then
// disables wheels that are already commanded to zero. A bound (stop_bound_s) ends it anyway
// should the robot not come to rest.
#include <fmt/format.h>

#include <cstdio>
#include <vector>

#include "canefollow/backends/seam.hpp"
#include "canefollow/config/config.hpp"
#include "canefollow/runtime/following_loop.hpp"

namespace canefollow {

/// The longest the run waits for the controlled stop after its cameras ended: the person's
/// loss (safety.lost_timeout_s), a brake from the speed limit at the stop's deceleration, and
/// 1 s for the wheels to settle at rest.
inline double stop_bound_s(const Config& cfg) {
  return cfg.safety.lost_timeout_s + cfg.limits.max_speed_mps / cfg.limits.stop_decel_mps2 + 1.0;
}

/// Both the loop's CameraSource (in front of the cameras) and its TickObserver (in front of
/// the program's observer, to see each tick's safety state).
class EndAtRestWhenCamerasEnd final : public CameraSource, public TickObserver {
 public:
  EndAtRestWhenCamerasEnd(CameraSource& cameras, TickObserver& observer, double bound_s, bool quiet)
      : cameras_(cameras), observer_(observer), bound_s_(bound_s), quiet_(quiet) {}

  bool read(double t_s, std::vector<CameraFrame>& frames) override {
    if (!ended_) {
      if (cameras_.read(t_s, frames)) return true;
      ended_ = true;
      ended_at_s_ = t_s;
      if (!quiet_ && moving())
        fmt::print(stderr,
                   "t = {:.2f} s: every camera has ended: the run ends once the robot is at rest\n",
                   t_s);
    }
    frames.clear();
    return moving() && t_s - ended_at_s_ <= bound_s_;
  }

  void on_tick(const TickRecord& rec) override {
    state_ = rec.command->state;
    observer_.on_tick(rec);
  }

  bool cameras_ended() const { return ended_; }

 private:
  bool moving() const {
    return state_ == SafetyState::kFollowing || state_ == SafetyState::kStopping;
  }
  CameraSource& cameras_;
  TickObserver& observer_;
  double bound_s_;
  bool quiet_;
  bool ended_ = false;
  double ended_at_s_ = 0.0;
  SafetyState state_ = SafetyState::kIdle;
};

}  // namespace canefollow
