#pragma once
// Keeps the loop's ticks away from the cameras' frame arrivals. Free-running cameras at the
// loop rate deliver one frame per tick, unless a camera's frames arrive within their jitter
// of a tick: it then brings no frame on some ticks and two on the next (every frame still
// arrives, a tick late), and the leg that camera sees goes "undetected" on the empty ticks.
// The aligner counts, per camera, the ticks without a frame and the ticks with two or more;
// when one camera shows both on a share of a window's ticks, it shifts the loop's tick
// schedule by a fixed fraction of the period (once per window), which moves that camera's
// arrivals away from the tick. Successive shifts by 0.3 periods visit every tenth of the
// period, so with four cameras (arrival gaps of at least a quarter period between some two)
// a phase clear of all of them is found within a few windows.
//
// Frames that carry their arrival time (real cameras, recordings) also say how long they
// waited for the tick that took them. When no camera straddles the tick, the aligner moves
// the ticks earlier (by adding a period less the move) to just after some camera's arrivals,
// a margin of a tenth of a period plus that camera's spread of waits clear of them, when that
// lowers the summed wait of the cameras by more than a tenth of a period per camera. With
// cameras that arrive together (synchronised, or a recording of the simulator's) every frame
// then waits about the margin instead of up to a period.
#include <array>
#include <limits>
#include <vector>

#include "canefollow/backends/seam.hpp"

namespace canefollow {

class TickAligner {
 public:
  static constexpr int kMaxCameras = 16;  // cameras with a higher index are not watched

  /// `period_s` the loop's tick period; `window_ticks` how many ticks are counted before a
  /// decision; `min_share` the share of the window's ticks that must be empty, and also have
  /// two or more frames, for a camera to count as straddling the tick.
  explicit TickAligner(double period_s, int window_ticks = 120, double min_share = 0.05);

  /// Counts one tick's frames. Returns the shift (s, >= 0) to add to every later tick time:
  /// 0 except at the end of a window in which some camera straddled the tick.
  /// `t_s`: the tick's time, for the frames' waits (t_s - CameraFrame::t_arrival_s); frames
  /// without an arrival time (the simulator's), or a NaN `t_s`, leave the waits out.
  double observe(const std::vector<CameraFrame>& frames,
                 double t_s = std::numeric_limits<double>::quiet_NaN());

  int shifts() const { return shifts_; }
  int latency_shifts() const { return latency_shifts_; }  // of shifts(): to shorten the waits

 private:
  double period_s_;
  int window_ticks_;
  int min_ticks_;
  int ticks_ = 0;
  int shifts_ = 0;
  int latency_shifts_ = 0;
  /// The move earlier (s, in (0, period)) that shortens the window's waits, or 0.
  double latency_move_s() const;
  std::array<int, kMaxCameras> seen_{};     // frames from each camera on this tick
  std::array<bool, kMaxCameras> active_{};  // the camera has delivered a frame at all
  std::array<int, kMaxCameras> empty_{};    // ticks of the window without its frame
  std::array<int, kMaxCameras> double_{};   // ticks of the window with two or more
  // The window's waits of each camera's frames (arrival to tick), s.
  std::array<int, kMaxCameras> waits_{};
  std::array<double, kMaxCameras> wait_sum_s_{};
  std::array<double, kMaxCameras> wait_min_s_{};
  std::array<double, kMaxCameras> wait_max_s_{};
};

}  // namespace canefollow
