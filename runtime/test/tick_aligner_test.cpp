// The loop's tick phase alignment against free-running cameras (runtime/tick_aligner.hpp).
#include "canefollow/runtime/tick_aligner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

namespace canefollow {
namespace {

constexpr double kPeriod = 1.0 / 120.0;

// Frames of cameras that each deliver a frame every period, arriving at `arrival_phase[c]`
// (s after the period's start) +- `jitter_s`, read on ticks at k * kPeriod + tick_phase_s: a
// tick takes the frames that arrived since the previous one.
struct Cameras {
  explicit Cameras(std::vector<double> phases)
      : arrival_phase(std::move(phases)),
        index(arrival_phase.size(), 1),
        jitter(arrival_phase.size(), 0.0) {}

  std::vector<CameraFrame> read(double t_s) {
    std::uniform_real_distribution<double> draw(-kJitterS, kJitterS);
    std::vector<CameraFrame> frames;
    for (std::size_t c = 0; c < arrival_phase.size(); ++c) {
      while (arrival_phase[c] + static_cast<double>(index[c]) * kPeriod + jitter[c] <= t_s) {
        CameraFrame f;
        f.camera = static_cast<int>(c);
        if (with_arrivals)
          f.t_arrival_s = arrival_phase[c] + static_cast<double>(index[c]) * kPeriod + jitter[c];
        frames.push_back(f);
        ++index[c];
        jitter[c] = draw(rng);
      }
    }
    return frames;
  }

  static constexpr double kJitterS = 0.0005;
  bool with_arrivals = false;  // frames carry their arrival time (real cameras, recordings)
  std::vector<double> arrival_phase;
  std::vector<long> index;
  std::vector<double> jitter;
  std::mt19937 rng{5};
};

// Runs `seconds` of ticks; returns the share of (camera, tick) pairs without a frame over
// the last second, and the aligner's shift count.
std::pair<double, int> run(Cameras& cams, bool align, double seconds) {
  TickAligner aligner(kPeriod);
  double phase = 0.0;
  const int n = static_cast<int>(seconds * 120.0);
  int empty = 0, pairs = 0;
  for (int k = 1; k <= n; ++k) {
    const std::vector<CameraFrame> frames = cams.read(k * kPeriod + phase);
    if (k > n - 120) {
      std::vector<int> count(cams.arrival_phase.size(), 0);
      for (const CameraFrame& f : frames) ++count[static_cast<std::size_t>(f.camera)];
      for (int c : count) {
        ++pairs;
        if (c == 0) ++empty;
      }
    }
    if (align) phase += aligner.observe(frames);
  }
  return {static_cast<double>(empty) / pairs, aligner.shifts()};
}

TEST(TickAligner, ACameraArrivingOnTheTickIsMovedOffIt) {
  // Camera 0 arrives on the tick (+-0.5 ms); the others 2, 4 and 6 ms after it. Without
  // alignment camera 0 brings no frame on about a quarter of the ticks (measured 26 %: its
  // jitter puts the frame before or after the tick at random, and a tick after one that got
  // two frames is empty).
  Cameras a({0.0, 0.002, 0.004, 0.006});
  const auto [empty_unaligned, no_shifts] = run(a, false, 5.0);
  EXPECT_GT(4.0 * empty_unaligned, 0.15);  // camera 0's share, the others have none
  EXPECT_EQ(no_shifts, 0);
  // Aligned: one shift of 0.3 periods (2.5 ms, measured: 1 shift) puts camera 0's arrivals
  // 2.5 ms before the tick and camera 1's 0.5 ms before it, at the edge of its jitter (a
  // rare straddle, below the 5 % that shifts again). Every tick of the last second then has
  // every camera's frame.
  Cameras b({0.0, 0.002, 0.004, 0.006});
  const auto [empty_aligned, shifts] = run(b, true, 5.0);
  EXPECT_GE(shifts, 1);
  EXPECT_LE(shifts, 3);
  EXPECT_EQ(empty_aligned, 0.0);
}

TEST(TickAligner, CamerasClearOfTheTickAreLeftAlone) {
  Cameras a({0.001, 0.003, 0.005, 0.007});
  const auto [empty, shifts] = run(a, true, 5.0);
  EXPECT_EQ(shifts, 0);
  EXPECT_EQ(empty, 0.0);
}

TEST(TickAligner, AFailedCameraIsNotStraddling) {
  // Camera 1 stops after its first frames (a failed camera): many empty ticks, no double
  // ones: no shift.
  TickAligner aligner(kPeriod);
  double shift = 0.0;
  for (int k = 1; k <= 600; ++k) {
    std::vector<CameraFrame> frames(k < 10 ? 2 : 1);
    frames[0].camera = 0;
    if (k < 10) frames[1].camera = 1;
    shift += aligner.observe(frames);
  }
  EXPECT_EQ(shift, 0.0);
  EXPECT_EQ(aligner.shifts(), 0);
}

// Runs `seconds` of ticks with aligned phase, the frames carrying their arrival times;
// returns the mean wait (arrival to tick) over the last second, the share of (camera, tick)
// pairs without a frame over it, and the aligner's latency shifts.
struct Waits {
  double mean_wait_s = 0.0;
  double empty_share = 0.0;
  int latency_shifts = 0;
};
Waits run_waits(Cameras& cams, double seconds) {
  cams.with_arrivals = true;
  TickAligner aligner(kPeriod);
  double phase = 0.0, wait_sum = 0.0;
  int waits = 0, empty = 0, pairs = 0;
  const int n = static_cast<int>(seconds * 120.0);
  for (int k = 1; k <= n; ++k) {
    const double t = k * kPeriod + phase;
    const std::vector<CameraFrame> frames = cams.read(t);
    if (k > n - 120) {
      std::vector<int> count(cams.arrival_phase.size(), 0);
      for (const CameraFrame& f : frames) {
        ++count[static_cast<std::size_t>(f.camera)];
        wait_sum += t - f.t_arrival_s;
        ++waits;
      }
      for (int c : count) {
        ++pairs;
        if (c == 0) ++empty;
      }
    }
    phase += aligner.observe(frames, t);
  }
  return {wait_sum / waits, static_cast<double>(empty) / pairs, aligner.latency_shifts()};
}

// Four cameras arriving together 2 ms after each period's start (+-0.5 ms), ticks at the
// period's start: each frame waits 8.33 - 2 = 6.33 ms for its tick. The aligner moves the
// ticks earlier to the margin after the arrivals: a tenth of a period (0.83 ms) plus the
// spread of the waits (up to the jitter's 1 ms), so about 1.8 ms (measured 1.86 ms, one
// shift); every tick still has every camera's frame.
TEST(TickAligner, CamerasArrivingTogetherAreTakenJustAfterTheirArrival) {
  Cameras cams({0.002, 0.002, 0.002, 0.002});
  const Waits w = run_waits(cams, 5.0);
  EXPECT_GE(w.latency_shifts, 1);
  EXPECT_LE(w.latency_shifts, 2);
  EXPECT_LT(w.mean_wait_s, 0.0025);
  EXPECT_GT(w.mean_wait_s, 0.1 * kPeriod);
  EXPECT_EQ(w.empty_share, 0.0);
}

// Cameras spread over the period (1, 3, 5, 7 ms) wait 7.33, 5.33, 3.33 and 1.33 ms: 17.3 ms
// in all. Ticking just after any one of them makes the others wait longer (19.7-20.3 ms in
// all, counted by hand with the 1.8 ms margins): the phase is left alone.
TEST(TickAligner, CamerasSpreadOverThePeriodAreLeftAlone) {
  Cameras cams({0.001, 0.003, 0.005, 0.007});
  const Waits w = run_waits(cams, 5.0);
  EXPECT_EQ(w.latency_shifts, 0);
  EXPECT_NEAR(w.mean_wait_s, (0.00733 + 0.00533 + 0.00333 + 0.00133) / 4.0, 3e-4);
  EXPECT_EQ(w.empty_share, 0.0);
}

}  // namespace
}  // namespace canefollow
