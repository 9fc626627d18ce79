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
  const double rate_hz = 120.0, latency_s = 0.020, jitter_s = 0.004;
  FrameSchedule schedule(4, rate_hz, latency_s, jitter_s, rng);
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
      // Delivered no earlier than capture + latency - jitter, and in capture order per tick.
      EXPECT_LE(t_capture + latency_s - jitter_s, t + 1e-12);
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
  // The four phases differ (independent cameras).
  EXPECT_NE(captures[0].front(), captures[1].front());
}

TEST(FrameSchedule, SameSeedSameSchedule) {
  std::mt19937 a(11), b(11);
  FrameSchedule sa(2, 120.0, 0.02, 0.004, a), sb(2, 120.0, 0.02, 0.004, b);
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
