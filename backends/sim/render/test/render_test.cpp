// Tests of the image-mode renderer: what it draws must be what the real detector and pose
// solve recover (spec/simulation.md, "Cameras and detections").
#include "canefollow/sim/render.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "canefollow/perception/detector.hpp"
#include "canefollow/perception/pose.hpp"

namespace canefollow::sim {
namespace {

CameraConfig distorted_camera() {
  CameraConfig c;  // 640x480, fx = fy = 420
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

double max_corner_error(const std::array<Vec2, 4>& a, const std::array<Vec2, 4>& b) {
  double m = 0.0;
  for (size_t k = 0; k < 4; ++k) m = std::max(m, (a[k] - b[k]).norm());
  return m;
}

struct Outcome {
  std::vector<TagDetection> found;
  std::array<Vec2, 4> truth;
};

Outcome render_and_detect(const CameraConfig& cam, const RenderTag& tag,
                          const std::vector<RenderCylinder>& occluders, unsigned seed) {
  Renderer renderer(cam);
  std::mt19937 rng(seed);
  RenderSettings settings;  // noise 2 grey levels, no blur
  const cv::Mat img = renderer.render(Pose3::Identity(), {tag}, occluders, settings, rng);
  EXPECT_EQ(img.type(), CV_8UC1);
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  Detector detector;
  return {detector.detect(img, 0), renderer.true_corners_px(Pose3::Identity(), tag)};
}

TEST(Renderer, FrontalTagAtHalfMetreIsDetectedAtItsTrueCornersAndPose) {
  const CameraConfig cam;  // no distortion
  const RenderTag tag = tag_at(Vec3(0.03, -0.02, 0.5), 0.0, 3);
  for (unsigned seed : {1u, 2u, 3u}) {
    const Outcome o = render_and_detect(cam, tag, {}, seed);
    ASSERT_EQ(o.found.size(), 1u) << "seed " << seed;
    EXPECT_EQ(o.found[0].tag_id, 3);
    EXPECT_LT(max_corner_error(o.found[0].corners_px, o.truth), 0.5) << "seed " << seed;
    const TagPose pose = solve_tag_pose(o.found[0], cam, tag.size_m);
    ASSERT_GE(pose.n_solutions, 1);
    const Pose3& X = pose.solutions[0].X_cam_tag;
    EXPECT_LT((X.translation() - tag.X_world_tag.translation()).norm(), 0.005) << "seed " << seed;
    // A frontal tag's tilt is ill-conditioned: tilting this 40 mm tag at 0.5 m by 7 deg makes
    // its near edge longer than its far one by 2 x 0.02 x sin(7 deg) / 0.5 = 1 % of its 48 px,
    // 0.47 px, the size of the detector's sub-pixel corner bias (0.1-0.2 px here at every
    // decimation). The better of the two IPPE solutions is within 8 deg (measured: 1.4 deg at
    // decimate 2, 5.7-5.9 at 1.5, 4.2-4.3 at 1); a renderer drawing the tag at a wrong angle
    // or place fails the corner bound above first.
    double best_rad = Eigen::AngleAxisd(X.linear()).angle();
    if (pose.n_solutions > 1)
      best_rad =
          std::min(best_rad, Eigen::AngleAxisd(pose.solutions[1].X_cam_tag.linear()).angle());
    EXPECT_LT(best_rad, 8.0 * M_PI / 180.0) << "seed " << seed;
  }
}

TEST(Renderer, DistortedOffCentreTiltedTagLandsOnItsDistortedProjection) {
  // Near the image corner with k1 = -0.28 the distortion moves the tag by ~20 px, so a
  // renderer that ignored it would miss the 0.5 px bound by far.
  const CameraConfig cam = distorted_camera();
  const RenderTag tag = tag_at(Vec3(0.2, 0.13, 0.45), 0.35, 11);
  const Outcome o = render_and_detect(cam, tag, {}, 7);
  ASSERT_EQ(o.found.size(), 1u);
  EXPECT_LT(max_corner_error(o.found[0].corners_px, o.truth), 0.5);
  const std::vector<Vec2> pinhole =
      project_to_pixels({tag.X_world_tag.translation()}, CameraConfig{});
  EXPECT_GT((pinhole[0] - o.found[0].center_px).norm(), 10.0);
  const TagPose pose = solve_tag_pose(o.found[0], cam, tag.size_m);
  ASSERT_GE(pose.n_solutions, 1);
  EXPECT_LT((pose.solutions[0].X_cam_tag.translation() - tag.X_world_tag.translation()).norm(),
            0.008);
}

TEST(Renderer, CylinderInFrontHidesTheTagAndBehindItDoesNot) {
  const CameraConfig cam;
  const RenderTag tag = tag_at(Vec3(0.0, 0.0, 0.5), 0.0, 0);
  RenderCylinder calf;
  calf.radius_m = 0.03;  // 6 cm wide at 0.3 m: covers the 4 cm tag entirely
  calf.p_world_a = Vec3(0.0, -0.3, 0.3);
  calf.p_world_b = Vec3(0.0, 0.3, 0.3);
  EXPECT_TRUE(render_and_detect(cam, tag, {calf}, 4).found.empty());
  calf.p_world_a.z() = calf.p_world_b.z() = 0.7;  // behind the tag: drawn first, overdrawn
  EXPECT_EQ(render_and_detect(cam, tag, {calf}, 4).found.size(), 1u);
}

TEST(Renderer, TagSeenFromBehindIsNotDrawn) {
  const RenderTag tag = tag_at(Vec3(0.0, 0.0, 0.5), M_PI, 0);
  EXPECT_TRUE(render_and_detect(CameraConfig{}, tag, {}, 5).found.empty());
}

TEST(Renderer, SameSeedSameImageOtherSeedOther) {
  Renderer renderer(CameraConfig{});
  const RenderTag tag = tag_at(Vec3(0.0, 0.0, 0.5), 0.0, 0);
  RenderSettings settings;
  settings.motion_blur_px = 5.0;
  std::mt19937 a(9), b(9), c(10);
  const cv::Mat ia = renderer.render(Pose3::Identity(), {tag}, {}, settings, a);
  const cv::Mat ib = renderer.render(Pose3::Identity(), {tag}, {}, settings, b);
  const cv::Mat ic = renderer.render(Pose3::Identity(), {tag}, {}, settings, c);
  EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(ia, ic, cv::NORM_INF), 0.0);
}

// Gradient energy (sum of squared differences between neighbours) along u and along v in
// the box around a frontal tag at 0.5 m (40 mm at fx 420: 34 px, centred).
std::array<double, 2> gradient_energy(const RenderTag& tag, const RenderSettings& settings) {
  Renderer renderer(CameraConfig{});
  std::mt19937 rng(4);
  const cv::Mat img = renderer.render(Pose3::Identity(), {tag}, {}, settings, rng);
  cv::Mat f;
  img.convertTo(f, CV_64F);
  const cv::Rect box(319 - 24, 239 - 24, 49, 49);
  double eu = 0.0, ev = 0.0;
  for (int r = box.y; r < box.y + box.height; ++r) {
    for (int c = box.x; c < box.x + box.width; ++c) {
      const double du = f.at<double>(r, c + 1) - f.at<double>(r, c);
      const double dv = f.at<double>(r + 1, c) - f.at<double>(r, c);
      eu += du * du;
      ev += dv * dv;
    }
  }
  return {eu, ev};
}

TEST(Renderer, ATagIsBlurredByItsOwnMotionAndNotByTheBackgrounds) {
  RenderSettings sharp;
  sharp.noise_sigma = 0.0;
  sharp.clutter_shapes = 0;
  const RenderTag still = tag_at(Vec3(0.0, 0.0, 0.5), 0.0, 1);
  const std::array<double, 2> e0 = gradient_energy(still, sharp);
  // Its own motion, 8 px along u during the exposure (a swinging calf): the edges across u
  // are smeared over 8 px, a cell is 4.2 px wide, so most of the u gradient goes, while the
  // edges across v keep most of theirs (only their ends are smeared). Measured: 0.10 and
  // 0.72 of the sharp tag's.
  RenderTag moving = still;
  moving.blur_px = 8.0;
  moving.blur_angle_rad = 0.0;
  const std::array<double, 2> e1 = gradient_energy(moving, sharp);
  EXPECT_LT(e1[0], 0.4 * e0[0]);
  EXPECT_GT(e1[1], 0.6 * e0[1]);
  // The background blurred by the camera's motion (8 px), the tag moving with the camera
  // (a followed calf): the tag stays as sharp as when nothing moves.
  RenderSettings camera_moving = sharp;
  camera_moving.motion_blur_px = 8.0;
  const std::array<double, 2> e2 = gradient_energy(still, camera_moving);
  EXPECT_NEAR(e2[0], e0[0], 0.02 * e0[0]);
  EXPECT_NEAR(e2[1], e0[1], 0.02 * e0[1]);
}

// The robot's white-black threshold, derived from the simulator's sensor noise (2 grey
// levels: 14, detector.sensor_noise_grey), against the library's 5 on rendered frames: eight
// tags at 0.35-0.7 m, turned up to 55 deg, on the default clutter, through the distorted
// lens, two calves in front, at decimate 1.5 (the robot's) and 1, three seeds. The same tags
// are found, their corners within 0.1 px (measured: identical, 0 px), so the faster threshold
// changes no detection the image mode makes.
TEST(Renderer, NoiseDerivedThresholdFindsTheSameTagsAsTheLibraryDefault) {
  const CameraConfig cam = distorted_camera();
  const Renderer renderer(cam);
  std::vector<RenderTag> tags;
  for (int i = 0; i < 8; ++i) {
    const double z_m = 0.35 + 0.05 * i;
    const double x_m = (i % 4 - 1.5) * 0.3 * z_m;
    const double y_m = (i < 4 ? -0.2 : 0.2) * z_m;
    tags.push_back(tag_at(Vec3(x_m, y_m, z_m), (i % 3 - 1) * 55.0 * M_PI / 180.0, i));
  }
  std::vector<RenderCylinder> calves(2);
  calves[0].p_world_a = Vec3(-0.16, -0.5, 0.3);
  calves[0].p_world_b = Vec3(-0.16, 0.5, 0.3);
  calves[0].radius_m = 0.02;
  calves[1].p_world_a = Vec3(0.02, -0.5, 0.3);
  calves[1].p_world_b = Vec3(0.02, 0.5, 0.3);
  calves[1].radius_m = 0.015;
  const RenderSettings settings;  // noise 2 grey levels
  ASSERT_EQ(settings.noise_sigma, DetectorConfig{}.sensor_noise_grey);
  int compared = 0;
  double worst_px = 0.0;
  for (const double decimate : {1.5, 1.0}) {
    DetectorConfig library;
    library.decimate = decimate;
    library.min_white_black_diff = kLibraryMinWhiteBlackDiff;
    DetectorConfig derived;
    derived.decimate = decimate;
    ASSERT_EQ(min_white_black_diff_for(derived), 14);
    Detector library_detector("tag36h11", library);
    Detector derived_detector("tag36h11", derived);
    for (unsigned seed : {1u, 2u, 3u}) {
      SCOPED_TRACE("decimate " + std::to_string(decimate) + ", seed " + std::to_string(seed));
      std::mt19937 rng(seed);
      const cv::Mat img = renderer.render(Pose3::Identity(), tags, calves, settings, rng);
      const std::vector<TagDetection> want = library_detector.detect(img, 0);
      const std::vector<TagDetection> got = derived_detector.detect(img, 0);
      // Measured: 3 tags at decimate 1.5 and 5 at 1 (the others cut by a calf or too small).
      EXPECT_GE(want.size(), 3u);
      ASSERT_EQ(got.size(), want.size());
      for (const TagDetection& w : want) {
        const auto same = std::find_if(got.begin(), got.end(),
                                       [&](const TagDetection& g) { return g.tag_id == w.tag_id; });
        ASSERT_NE(same, got.end()) << "tag " << w.tag_id << " lost";
        const double error_px = max_corner_error(same->corners_px, w.corners_px);
        EXPECT_LT(error_px, 0.1) << "tag " << w.tag_id;
        worst_px = std::max(worst_px, error_px);
        ++compared;
      }
    }
  }
  std::printf("threshold 14 vs 5: %d detections compared, corners within %.3g px\n", compared,
              worst_px);
}

TEST(Renderer, UnknownFamilyIsRejected) {
  EXPECT_THROW(Renderer(CameraConfig{}, "tag99h1"), std::invalid_argument);
}

}  // namespace
}  // namespace canefollow::sim
