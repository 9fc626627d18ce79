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
  // A camera runs at the tick period P; its arrivals sit at a fixed offset phi from the
  // ticks (uniform over the 800 cameras), each moved by its own jitter, uniform in +-J. A
  // frame is delivered at the first tick at or after its arrival, so when phi is within J of a
  // boundary (a share 2J / P of the cameras, for 2J <= P) each frame independently falls after
  // it with a probability p that runs from 0 to 1 across that window, and a tick gets no frame
  // when the frame before it fell early and its own fell late: p (1 - p), 1/6 on average. The
  // share of (camera, tick) pairs without a frame is then 2J / P / 6 = J / (3P).
  // Sampling: over 800 cameras the share's standard deviation is sqrt((w / 30 - (w / 6)^2)
  // / 800) for w = 2J / P, the spread of p (1 - p) across cameras (the ticks add little);
  // the bounds are 3 of those. A jitter half or twice as large falls outside them.
  // J = 0.5 ms: J / (3P) = 0.0200 (measured 0.01985), sd 0.0022.
  const double modelled = share_of_ticks_without_a_frame(FrameTiming{120.0, 0.020, 0.004, 0.0005});
  EXPECT_NEAR(modelled, 0.0005 * 120.0 / 3.0, 0.0065);
  // J = 4 ms, 2J / P = 0.96: J / (3P) = 0.160 (measured 0.1629), sd 0.0030.
  const double wide = share_of_ticks_without_a_frame(FrameTiming{120.0, 0.020, 0.0, 0.004});
  EXPECT_NEAR(wide, 0.004 * 120.0 / 3.0, 0.009);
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
