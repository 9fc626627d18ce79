// Tests of the tracking-detection planner: where its windows go and when it searches whole
// frames (libs/perception tracking_detector.hpp).
#include "canefollow/perception/tracking_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace canefollow {
namespace {

/// A camera 0.3 m above the body origin looking along body x (camera z = body x, camera x =
/// -body y, camera y = -body z), without distortion.
CameraConfig forward_camera() {
  CameraConfig c;  // 640x480, fx = fy = 420, cx = 319.5, cy = 239.5
  c.xyz_m = Vec3(0.0, 0.0, 0.3);
  c.rpy_deg = Vec3(-90.0, 0.0, -90.0);
  return c;
}

LegTarget leg_at(const Vec3& p_body_m, double radius_m, double half_height_m, double t_seen_s) {
  LegTarget t;
  t.p_body_m = p_body_m;
  t.radius_m = radius_m;
  t.half_height_m = half_height_m;
  t.t_seen_s = t_seen_s;
  return t;
}

// A leg 0.6 m ahead and 0.1 m right of the camera at its height: in the camera frame
// (0.1, 0, 0.6), so it projects to u = 319.5 + 420 x 0.1 / 0.6 = 389.5, v = 239.5. With a
// 1 mm cylinder (its image is +-0.7 px) the window is window_px = 160 about that pixel:
// x from floor(389.5 - 80) = 309, rounded down to the 4 px tile grid, 308, to ceil(469.5) + 1
// = 471 (exclusive); y from floor(159.5) = 159 -> 156 to ceil(319.5) + 1 = 321.
TEST(TrackingPlanner, WindowIsCentredOnTheLegsProjection) {
  const std::vector<CameraConfig> cams{forward_camera()};
  const TrackingPlanner planner(cams, TrackingSettings{});
  const std::vector<LegTarget> legs{leg_at(Vec3(0.6, -0.1, 0.3), 0.001, 0.001, 0.0)};
  const CameraDetectionPlan plan = planner.windows_for(0, legs);
  ASSERT_EQ(plan.n_windows, 1);
  EXPECT_EQ(plan.windows[0], cv::Rect(308, 156, 471 - 308, 321 - 156));
}

// A leg whose cylinder's image is larger than window_px gets a window holding all of it:
// 0.1 m of radius at 0.6 m is 420 x 0.1 / 0.5 = 84 px to either side at the rim's nearest
// point (0.5 m away), so the window is wider than 2 x 70 = 140 px and than window_px.
TEST(TrackingPlanner, WindowHoldsALargeLegsWholeImage) {
  const std::vector<CameraConfig> cams{forward_camera()};
  TrackingSettings s;
  s.window_px = 64;
  const TrackingPlanner planner(cams, s);
  const std::vector<LegTarget> legs{leg_at(Vec3(0.6, 0.0, 0.3), 0.1, 0.02, 0.0)};
  const CameraDetectionPlan plan = planner.windows_for(0, legs);
  ASSERT_EQ(plan.n_windows, 1);
  // The rim's widest points: y_body = +-0.1 at x_body = 0.6 -> u = 319.5 -+ 70.
  EXPECT_LE(plan.windows[0].x, 319.5 - 70.0);
  EXPECT_GE(plan.windows[0].x + plan.windows[0].width, 319.5 + 70.0);
  EXPECT_LT(plan.windows[0].width, 2 * 84 + 8);
  // Vertically the window is window_px (the rims +-0.02 m are +-17 px at 0.5 m).
  EXPECT_LE(plan.windows[0].height, 64 + 8);
}

TEST(TrackingPlanner, LegsOutOfViewGetNoWindowAndOverlappingWindowsMerge) {
  const std::vector<CameraConfig> cams{forward_camera()};
  const TrackingPlanner planner(cams, TrackingSettings{});
  // Behind the camera, and beside it (90 deg off its axis): no window.
  const std::vector<LegTarget> hidden{leg_at(Vec3(-0.5, 0.0, 0.3), 0.05, 0.05, 0.0),
                                      leg_at(Vec3(0.0, 0.8, 0.3), 0.05, 0.05, 0.0)};
  EXPECT_EQ(planner.windows_for(0, hidden).n_windows, 0);
  // No prediction: no window.
  const std::vector<LegTarget> none{LegTarget{}};
  EXPECT_EQ(planner.windows_for(0, none).n_windows, 0);
  // Two legs 0.1 m apart at 0.6 m (70 px) have overlapping 160 px windows: one window, their
  // union.
  const std::vector<LegTarget> close{leg_at(Vec3(0.6, -0.05, 0.3), 0.001, 0.001, 0.0),
                                     leg_at(Vec3(0.6, 0.05, 0.3), 0.001, 0.001, 0.0)};
  const CameraDetectionPlan merged = planner.windows_for(0, close);
  ASSERT_EQ(merged.n_windows, 1);
  EXPECT_GE(merged.windows[0].width, 160 + 70);
  // 0.4 m apart (280 px): two windows.
  const std::vector<LegTarget> apart{leg_at(Vec3(0.6, -0.2, 0.3), 0.001, 0.001, 0.0),
                                     leg_at(Vec3(0.6, 0.2, 0.3), 0.001, 0.001, 0.0)};
  EXPECT_EQ(planner.windows_for(0, apart).n_windows, 2);
  // A leg at the image's edge: the window is clamped to the image.
  const std::vector<LegTarget> edge{leg_at(Vec3(0.6, -0.45, 0.3), 0.001, 0.001, 0.0)};
  const CameraDetectionPlan clamped = planner.windows_for(0, edge);
  ASSERT_EQ(clamped.n_windows, 1);
  EXPECT_EQ(clamped.windows[0].x + clamped.windows[0].width, 640);
}

struct ScheduleRun {
  std::vector<std::vector<double>> full_s;  // per camera, the ticks' times of its full searches
  int max_per_tick = 0;
};

/// Four cameras with a frame every tick at 120 Hz from t0_s to t1_s; `t_seen_s(t)` the legs'
/// newest detection at t.
template <class Seen>
ScheduleRun run_schedule(TrackingPlanner& planner, double t0_s, double t1_s, Seen t_seen_s) {
  ScheduleRun run;
  run.full_s.resize(4);
  const std::vector<int> frame_cameras{0, 1, 2, 3};
  for (int k = 0;; ++k) {
    const double t_s = t0_s + k / 120.0;
    if (t_s > t1_s) break;
    const std::vector<LegTarget> legs{leg_at(Vec3(0.6, 0.0, 0.3), 0.1, 0.05, t_seen_s(t_s)),
                                      leg_at(Vec3(0.6, 0.1, 0.3), 0.1, 0.05, t_seen_s(t_s))};
    planner.begin_tick(t_s, legs, frame_cameras);
    int n = 0;
    for (int c = 0; c < 4; ++c) {
      if (planner.frame_plan(c).full) {
        ++n;
        run.full_s[static_cast<std::size_t>(c)].push_back(t_s);
      }
    }
    run.max_per_tick = std::max(run.max_per_tick, n);
  }
  return run;
}

// Legs tracked: at most one full search per tick, and each camera's full searches 1 /
// full_search_hz apart (1 s, within the 4 ticks the first round takes: the cameras start
// due together and are served one per tick).
TEST(TrackingPlanner, FullSearchesVisitEachCameraOncePerPeriod) {
  const std::vector<CameraConfig> cams(4, forward_camera());
  TrackingPlanner planner(cams, TrackingSettings{});
  const ScheduleRun run = run_schedule(planner, 0.0, 9.9, [](double t) { return t; });
  EXPECT_EQ(run.max_per_tick, 1);
  for (int c = 0; c < 4; ++c) {
    const std::vector<double>& f = run.full_s[static_cast<std::size_t>(c)];
    // 9.9 s at 1 Hz: 10 searches (at t = c / 120 + 0, 1, ..., 9 s, rounded up to a tick).
    EXPECT_EQ(f.size(), 10u) << "camera " << c;
    for (std::size_t i = 1; i < f.size(); ++i) {
      EXPECT_GE(f[i] - f[i - 1], 1.0 - 1e-9) << "camera " << c;
      EXPECT_LE(f[i] - f[i - 1], 1.0 + 1.5 / 120.0) << "camera " << c;
    }
  }
  // A second frame of the camera searched in full this tick is not searched in full again.
  const std::vector<int> twice{0, 0};
  const std::vector<LegTarget> lost{LegTarget{}};
  planner.begin_tick(20.0, lost, twice);
  EXPECT_TRUE(planner.frame_plan(0).full);
  EXPECT_FALSE(planner.frame_plan(0).full);
}

// A leg lost (unseen for more than lost_after_s = 0.4 s): a full search every tick, the
// cameras in turn (each one every 4 ticks), still at most one per tick; the first comes on
// the first tick after the leg is lost, not up to a period later.
TEST(TrackingPlanner, ALostLegBringsAFullSearchEveryTick) {
  const std::vector<CameraConfig> cams(4, forward_camera());
  TrackingPlanner planner(cams, TrackingSettings{});
  // Seen until t = 2.003 s, then never again: lost after 2.403 s (between two ticks).
  const ScheduleRun run =
      run_schedule(planner, 0.0, 4.0, [](double t) { return std::min(t, 2.003); });
  EXPECT_EQ(run.max_per_tick, 1);
  int lost_ticks = 0;
  int lost_full = 0;
  for (int c = 0; c < 4; ++c) {
    const std::vector<double>& f = run.full_s[static_cast<std::size_t>(c)];
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f[i] <= 2.403) continue;
      ++lost_full;
      if (i > 0 && f[i - 1] > 2.403) {
        EXPECT_NEAR(f[i] - f[i - 1], 4.0 / 120.0, 1e-9);
      }
    }
  }
  for (int k = 0; k / 120.0 <= 4.0; ++k) lost_ticks += k / 120.0 > 2.403 ? 1 : 0;
  EXPECT_EQ(lost_full, lost_ticks);  // one full search on every lost tick
  // Tracked before: no full search between the rounds at about 1 s and 2 s.
  for (int c = 0; c < 4; ++c) {
    int n = 0;
    for (double t : run.full_s[static_cast<std::size_t>(c)]) n += (t > 1.1 && t <= 1.9) ? 1 : 0;
    EXPECT_EQ(n, 0) << "camera " << c;
  }
}

TEST(TrackingPlanner, RefusesSettingsOutOfRange) {
  const std::vector<CameraConfig> cams{forward_camera()};
  TrackingSettings s;
  s.full_search_hz = 0.0;
  EXPECT_THROW(TrackingPlanner(cams, s), std::invalid_argument);
  s = TrackingSettings{};
  s.window_px = 8;
  EXPECT_THROW(TrackingPlanner(cams, s), std::invalid_argument);
}

}  // namespace
}  // namespace canefollow
