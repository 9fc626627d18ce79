// Tracking detection on rendered frames: the tags found in the planner's windows, with their
// corners moved back to frame pixels, are the full frame's (libs/perception
// tracking_detector.hpp), within 0.2 px and most within 0.1 px.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "canefollow/perception/detector.hpp"
#include "canefollow/perception/tracking_detector.hpp"
#include "canefollow/sim/render.hpp"

namespace canefollow::sim {
namespace {

CameraConfig distorted_camera() {
  CameraConfig c;  // 640x480, fx = fy = 420; body frame = camera frame
  c.distortion = {-0.28, 0.09, 0.0012, -0.0008, -0.012};
  return c;
}

RenderTag tag_at(const Vec3& p_cam_m, double yaw_about_y_rad, int id) {
  RenderTag t;
  t.id = id;
  t.size_m = 0.04;
  t.X_world_tag.linear() = Eigen::AngleAxisd(yaw_about_y_rad, Vec3::UnitY()).toRotationMatrix();
  t.X_world_tag.translation() = p_cam_m;
  return t;
}

// Two "legs" of two tags each, 0.5 m and 0.7 m from the camera, the tags turned +-25 deg as
// on a calf attachment; the default clutter and noise (2 grey levels).
TEST(TrackingWindows, WindowDetectionsAreTheFullFramesWithin0p2Px) {
  const CameraConfig cam = distorted_camera();
  const Renderer renderer(cam);
  const Vec3 leg_a(-0.08, 0.02, 0.5);
  const Vec3 leg_b(0.12, -0.03, 0.7);
  const std::vector<RenderTag> tags{tag_at(leg_a + Vec3(-0.03, 0.0, 0.0), 0.44, 0),
                                    tag_at(leg_a + Vec3(0.03, 0.0, 0.0), -0.44, 1),
                                    tag_at(leg_b + Vec3(-0.03, 0.0, 0.0), 0.44, 2),
                                    tag_at(leg_b + Vec3(0.03, 0.0, 0.0), -0.44, 3)};
  // The same thresholds for both, so the window is the only difference.
  DetectorConfig config;
  config.decimate = 1.0;
  Detector full("tag36h11", config);
  Detector windowed("tag36h11", window_detector_config(config));
  const std::vector<CameraConfig> cams{cam};
  const TrackingPlanner planner(cams, TrackingSettings{});
  std::vector<LegTarget> legs(2);
  legs[0].p_body_m = leg_a;
  legs[1].p_body_m = leg_b;
  for (LegTarget& l : legs) {
    l.radius_m = 0.09;  // the tags' outer corners are 0.03 + 0.02 m from the leg point
    l.half_height_m = 0.05;
  }
  const CameraDetectionPlan plan = planner.windows_for(0, legs);
  ASSERT_GE(plan.n_windows, 1);
  int window_area = 0;
  for (int w = 0; w < plan.n_windows; ++w)
    window_area += plan.windows[static_cast<std::size_t>(w)].area();
  EXPECT_LT(window_area, 640 * 480 / 3) << "the windows are not a cut-down frame";
  int corners = 0;
  int within_0p1 = 0;
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    const cv::Mat img = renderer.render(Pose3::Identity(), tags, {}, RenderSettings{}, rng);
    const std::vector<TagDetection> want = full.detect(img, 0);
    ASSERT_EQ(want.size(), 4u) << "seed " << seed;
    std::vector<TagDetection> got;
    EXPECT_EQ(detect_planned(img, 0, plan, full, windowed, got), 4) << "seed " << seed;
    for (const TagDetection& w : want) {
      const auto g = std::find_if(got.begin(), got.end(),
                                  [&](const TagDetection& d) { return d.tag_id == w.tag_id; });
      ASSERT_NE(g, got.end()) << "tag " << w.tag_id << ", seed " << seed;
      for (std::size_t k = 0; k < 4; ++k) {
        const double error_px = (g->corners_px[k] - w.corners_px[k]).norm();
        EXPECT_LT(error_px, 0.2) << "tag " << w.tag_id << " corner " << k << ", seed " << seed;
        ++corners;
        within_0p1 += error_px < 0.1 ? 1 : 0;
      }
      EXPECT_EQ(g->camera, 0);
    }
  }
  // Most corners agree to 0.1 px; a few by up to 0.15 px (measured: 1 of the 16 per seed, tag
  // 3's corner 1, for windows of 311 x 201 and 471 x 359 px alike, and none for a window that
  // is the whole frame). The library's quad fit orders a cluster's points, and that order
  // depends on the image it segments (its row slicing follows the image's height), not on
  // the pixels near the tag alone.
  EXPECT_GE(within_0p1, corners * 9 / 10);
}

}  // namespace
}  // namespace canefollow::sim
