// The cameras' frame schedule shared by both sensing modes.
#include "canefollow/sim/frame_schedule.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

namespace canefollow::sim {
namespace {

TEST(FrameSchedule, EachCameraDeliversEveryFrameOnceInCaptureOrderAfterItsLatency) {
  std::mt19937 rng(3);
  const double rate_hz = 120.0, latency_s = 0.020, spread_s = 0.004, jitter_s = 0.0005;
  FrameSchedule schedule(4, FrameTiming{rate_hz, latency_s, spread_s, jitter_s}, rng);
  std::array<std::vector<double>, 4> captures;
  double last_capture = -1.0;
  for (int tick = 1; tick <= 1200; ++tick) {  // 10 s of 120 Hz ticks
    const double t = tick / rate_hz;
    int cam = -1;
    double t_capture = 0.0;
    double tick_first = -1.0;
    while (schedule.next_due(t, rng, cam, t_capture)) {
      ASSERT_GE(cam, 0);
      ASSERT_LT(cam, 4);
      // Delivered no earlier than capture + the camera's latency - jitter, no later than the
      // first tick after capture + latency + jitter, and in capture order per tick.
      const double L = schedule.camera_latency_s(static_cast<std::size_t>(cam));
      EXPECT_LE(t_capture + L - jitter_s, t + 1e-12);
      EXPECT_GT(t_capture + L + jitter_s + 1.0 / rate_hz, t);
      if (tick_first >= 0.0) {
        EXPECT_GE(t_capture, last_capture);
      }
      tick_first = t_capture;
      last_capture = t_capture;
      captures[static_cast<std::size_t>(cam)].push_back(t_capture);
    }
  }
  for (const auto& c : captures) {
    // 10 s at 120 Hz, less the frames still in flight at the end: 1196-1200 frames.
    EXPECT_GE(c.size(), 1196u);
    EXPECT_LE(c.size(), 1200u);
    // Free-running at exactly the frame period from the camera's own phase in [0, 1/120).
    EXPECT_GE(c.front(), 0.0);
    EXPECT_LT(c.front(), 1.0 / rate_hz);
    for (std::size_t k = 1; k < c.size(); ++k) EXPECT_NEAR(c[k] - c[k - 1], 1.0 / rate_hz, 1e-9);
  }
  // The four phases differ (independent cameras), and so do their latencies, each within
  // latency_s +- spread_s.
  EXPECT_NE(captures[0].front(), captures[1].front());
  EXPECT_NE(schedule.camera_latency_s(0), schedule.camera_latency_s(1));
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(schedule.camera_latency_s(i), latency_s, spread_s);
  }
}

// The share of (camera, tick) pairs on which a camera delivers no frame, over 200 seeds of
// 2 s each.
double share_of_ticks_without_a_frame(const FrameTiming& timing) {
  int ticks_without = 0, ticks_total = 0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    std::mt19937 rng(seed);
    FrameSchedule schedule(4, timing, rng);
    for (int tick = 1; tick <= 240; ++tick) {
      std::array<int, 4> n{};
      int cam = -1;
      double t_capture = 0.0;
      while (schedule.next_due(tick / timing.rate_hz, rng, cam, t_capture)) {
        ++n[static_cast<std::size_t>(cam)];
      }
      if (tick <= 4) continue;  // the first frames are still in flight
      for (int k : n) {
        ++ticks_total;
        if (k == 0) ++ticks_without;
      }
    }
  }
  return static_cast<double>(ticks_without) / ticks_total;
}

TEST(FrameSchedule, ACameraMissesATickOnlyWhenItsArrivalsSitOnATickBoundary) {
  // A camera misses a tick only when its arrivals lie within the jitter of a tick boundary:
  // for jitter +-j and period P, a fraction 2j / P of the phases, missing about every other
  // tick there, so about j / P of all (camera, tick) pairs: 0.5 / 8.33 = 6 % at most, and
  // less because a camera at the boundary misses fewer than half (measured 2.0 %).
  const double modelled = share_of_ticks_without_a_frame(FrameTiming{120.0, 0.020, 0.004, 0.0005});
  EXPECT_GT(modelled, 0.005);
  EXPECT_LT(modelled, 0.0005 * 120.0);
  // The model before 2026-12 drew the whole +-4 ms per frame: every camera straddled ticks,
  // and 16 % of the pairs had no frame (measured), the next tick bringing two.
  const double per_frame = share_of_ticks_without_a_frame(FrameTiming{120.0, 0.020, 0.0, 0.004});
  EXPECT_GT(per_frame, 0.12);
  EXPECT_LT(per_frame, 0.20);
}

TEST(FrameSchedule, SameSeedSameSchedule) {
  std::mt19937 a(11), b(11);
  const FrameTiming timing{120.0, 0.02, 0.004, 0.0005};
  FrameSchedule sa(2, timing, a), sb(2, timing, b);
  for (int tick = 1; tick < 240; ++tick) {
    int ca = 0, cb = 0;
    double ta = 0.0, tb = 0.0;
    bool ha = sa.next_due(tick / 120.0, a, ca, ta);
    bool hb = sb.next_due(tick / 120.0, b, cb, tb);
    ASSERT_EQ(ha, hb);
    if (ha) {
      EXPECT_EQ(ca, cb);
      EXPECT_EQ(ta, tb);
    }
  }
}

}  // namespace
}  // namespace canefollow::sim
