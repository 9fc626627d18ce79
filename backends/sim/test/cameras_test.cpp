// Geometric cameras: pinhole projection, occlusion, obliqueness, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "canefollow/fusion/tag_to_leg.hpp"
#include "canefollow/sim/geometric_cameras.hpp"
#include "canefollow/sim/subject.hpp"

namespace canefollow::sim {
namespace {

// One camera at the body origin looking along the body's z (identity mount), no distortion.
Config one_camera_config() {
  Config c = default_config();
  CameraConfig cam = c.cameras[0];
  cam.distortion = {0, 0, 0, 0, 0};
  cam.xyz_m = Vec3::Zero();
  cam.rpy_deg = Vec3::Zero();
  c.cameras = {cam};
  return c;
}

CameraSensingParameters noiseless() {
  CameraSensingParameters p;
  p.pixel_noise_px = 0.0;
  p.blur_noise_per_px = 0.0;
  p.hamming1_rate = 0.0;
  return p;
}

SceneSnapshot one_tag_at(const Vec3& p, const Mat3& R = Mat3::Identity()) {
  SceneSnapshot s;
  s.n_tags = 1;
  s.tags[0].id = 0;
  s.tags[0].leg = 0;
  s.tags[0].X_world_tag.linear() = R;
  s.tags[0].X_world_tag.translation() = p;
  return s;
}

TEST(GeometricCameras, SquarelyFacingTagProjectsWherePinholeMathSays) {
  const Config cfg = one_camera_config();
  GeometricCameras cams(cfg, noiseless(), {}, 1);
  // Tag frame = camera frame orientation (R = I: z into the tag, away from the camera),
  // 0.5 m ahead. Corner (-h, h) with h = 0.02 m: u = cx + fx (-0.02 / 0.5) = 319.5 - 13.2,
  // v = cy + fy (0.02 / 0.5) = 239.5 + 13.2.
  const SceneSnapshot s = one_tag_at(Vec3(0, 0, 0.5));
  std::mt19937 rng(3);
  std::vector<TagDetection> out;
  cams.detect(0, s, s, rng, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].corners_px[0].x(), 306.3, 1e-9);
  EXPECT_NEAR(out[0].corners_px[0].y(), 252.7, 1e-9);
  EXPECT_NEAR(out[0].corners_px[2].x(), 332.7, 1e-9);
  EXPECT_NEAR(out[0].corners_px[2].y(), 226.3, 1e-9);
  EXPECT_NEAR(out[0].center_px.x(), 319.5, 1e-9);
  EXPECT_EQ(out[0].hamming, 0);
  EXPECT_GT(out[0].decision_margin, 20.0);
}

TEST(GeometricCameras, TagBehindACalfIsDropped) {
  const Config cfg = one_camera_config();
  GeometricCameras cams(cfg, noiseless(), {}, 1);
  SceneSnapshot s = one_tag_at(Vec3(0, 0, 0.5));
  // A horizontal calf of radius 5 cm across the line of sight, halfway.
  s.n_calves = 1;
  s.calves[0] = {Vec3(-0.2, 0, 0.25), Vec3(0.2, 0, 0.25), 0.05};
  EXPECT_EQ(cams.visibility(0, s, 0), GeometricCameras::Visibility::kOccluded);
  // Moved 8 cm aside (beyond radius + half the tag): visible.
  s.calves[0] = {Vec3(-0.2, 0.08, 0.25), Vec3(0.2, 0.08, 0.25), 0.05};
  EXPECT_EQ(cams.visibility(0, s, 0), GeometricCameras::Visibility::kVisible);
}

TEST(GeometricCameras, ObliqueTagIsDropped) {
  const Config cfg = one_camera_config();
  GeometricCameras cams(cfg, noiseless(), {}, 1);
  auto tilted = [](double deg) {
    return Eigen::AngleAxisd(deg_to_rad(deg), Vec3::UnitY()).toRotationMatrix();
  };
  // The limit is 70 deg between the view ray and the tag normal.
  EXPECT_EQ(cams.visibility(0, one_tag_at(Vec3(0, 0, 0.5), tilted(60)), 0),
            GeometricCameras::Visibility::kVisible);
  EXPECT_EQ(cams.visibility(0, one_tag_at(Vec3(0, 0, 0.5), tilted(75)), 0),
            GeometricCameras::Visibility::kOblique);
  // Facing away (its back to the camera).
  EXPECT_EQ(cams.visibility(0, one_tag_at(Vec3(0, 0, 0.5), tilted(180)), 0),
            GeometricCameras::Visibility::kOblique);
}

TEST(GeometricCameras, OutsideTheImageAndBehindTheCameraAreDropped) {
  const Config cfg = one_camera_config();
  GeometricCameras cams(cfg, noiseless(), {}, 1);
  // fx = 330: x / z = 1 is 330 px off centre, outside a 640 px wide image.
  EXPECT_EQ(cams.visibility(0, one_tag_at(Vec3(0.5, 0, 0.5)), 0),
            GeometricCameras::Visibility::kOutside);
  EXPECT_EQ(cams.visibility(0, one_tag_at(Vec3(0, 0, -0.5)), 0),
            GeometricCameras::Visibility::kBehind);
}

TEST(GeometricCameras, TagCornersLieOutsideTheirOwnCalf) {
  // Eqs. 3-4 inverted place the tags on the attachment: no corner may be inside the calf
  // cylinder, or the tag's own calf would wrongly hide it.
  const Config cfg = default_config();
  for (const Subject& subj : paper_subjects()) {
    for (bool mirrored : {false, true}) {
      for (TagSlot slot : {TagSlot::kFirst, TagSlot::kSecond}) {
        const Pose3 X_leg_tag = X_tag_leg(slot, mirrored, subj.calf_radius_m, cfg.attachment.l_t_m,
                                          cfg.attachment.d_t_m)
                                    .inverse();
        for (const Vec3& c : {Vec3(-0.02, 0.02, 0), Vec3(0.02, 0.02, 0), Vec3(0.02, -0.02, 0),
                              Vec3(-0.02, -0.02, 0)}) {
          const Vec3 p = X_leg_tag * c;
          EXPECT_GT(std::hypot(p.x(), p.y()), subj.calf_radius_m + 0.003) << subj.name;
        }
      }
    }
  }
}

std::vector<TagDetection> run(std::uint64_t seed) {
  const Config cfg = one_camera_config();
  GeometricCameras cams(cfg, CameraSensingParameters{}, {}, seed);
  SceneHistory hist;
  std::vector<TagDetection> all;
  std::vector<CameraFrame> frames;
  for (int i = 0; i <= 250; ++i) {
    SceneSnapshot s = one_tag_at(Vec3(0.001 * i, 0, 0.5));
    s.t_s = 0.002 * i;
    hist.push(s);
    cams.read(s.t_s, hist, frames);
    for (const CameraFrame& f : frames)
      all.insert(all.end(), f.detections.begin(), f.detections.end());
  }
  return all;
}

TEST(GeometricCameras, SameSeedSameDetectionsDifferentSeedDifferent) {
  const auto a = run(5);
  const auto b = run(5);
  const auto c = run(6);
  // 0.5 s at 120 Hz minus the first 20 ms of latency: about 57 frames.
  ASSERT_GT(a.size(), 50u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].corners_px[0], b[i].corners_px[0]);
  }
  ASSERT_FALSE(c.empty());
  EXPECT_NE(a[0].corners_px[0], c[0].corners_px[0]);
}

TEST(GeometricCameras, HiddenTagsAndFailedCamerasGiveNoDetections) {
  const Config cfg = one_camera_config();
  Event hide;
  hide.type = EventType::kHideTags;
  hide.leg = LegSelect::kLeft;
  hide.t_s = 0.0;
  hide.duration_s = 10.0;
  CameraSensingParameters p = noiseless();
  p.false_rate = 0.0;
  GeometricCameras cams(cfg, p, {hide}, 1);
  SceneHistory hist;
  std::vector<CameraFrame> frames;
  int n_frames = 0;
  for (int i = 0; i <= 100; ++i) {
    SceneSnapshot s = one_tag_at(Vec3(0, 0, 0.5));
    s.t_s = 0.002 * i;
    hist.push(s);
    cams.read(s.t_s, hist, frames);
    for (const CameraFrame& f : frames) {
      ++n_frames;
      EXPECT_TRUE(f.detections.empty());
    }
  }
  EXPECT_GT(n_frames, 15);  // frames still arrive, without the hidden tag

  Event fail;
  fail.type = EventType::kCameraFail;
  fail.camera = 0;
  fail.t_s = 0.0;
  fail.duration_s = 10.0;
  GeometricCameras failed(cfg, p, {fail}, 1);
  for (int i = 0; i <= 100; ++i) {
    failed.read(0.002 * i, hist, frames);
    EXPECT_TRUE(frames.empty());
  }
}

}  // namespace
}  // namespace canefollow::sim
