// The fusion pipeline end to end on synthetic scenes: known leg poses, tags placed with the
// inverse of eqs. 3-4, corners projected with the default cameras of default_config() (their
// intrinsics and distortion) via project_to_pixels, poses solved with solve_tag_pose.
#include "canefollow/fusion/leg_fusion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "canefollow/config/validated_config.hpp"
#include "canefollow/perception/pose.hpp"
#include "synthetic_tags.hpp"

namespace canefollow {
namespace {

struct LegPose {
  Vec3 p_body_leg;
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;  // the shank's fore-aft tilt
  Pose3 X() const { return pose_from_xyz_rpy(p_body_leg, Vec3(0.0, pitch_rad, yaw_rad)); }
};

std::vector<TagPose> render(const Config& cfg, const LegPose& left, const LegPose& right,
                            double noise_px, std::mt19937* rng, bool see_left = true,
                            bool see_right = true) {
  std::vector<TagPose> poses;
  std::normal_distribution<double> noise(0.0, noise_px);
  const bool noisy = rng != nullptr && noise_px > 0.0;
  const auto corner_noise = [&] {
    return noisy ? Vec2(noise(*rng), noise(*rng)) : Vec2(Vec2::Zero());
  };
  for (const Leg leg : {Leg::kLeft, Leg::kRight}) {
    if ((leg == Leg::kLeft && !see_left) || (leg == Leg::kRight && !see_right)) continue;
    const Pose3 X_body_leg = (leg == Leg::kLeft ? left : right).X();
    for (const TagDetection& d :
         test::synthetic_leg_detections(cfg, leg, X_body_leg, corner_noise)) {
      poses.push_back(
          solve_tag_pose(d, cfg.cameras[static_cast<std::size_t>(d.camera)], cfg.tags.size_m));
    }
  }
  return poses;
}

Config config_for(Method m, Side side = Side::kRight) {
  Config cfg = default_config();
  cfg.method = m;
  cfg.side = side;
  return cfg;
}

// The user ahead-left of the robot (spec section 4: target (0.35, 0.45)), legs 0.2 m apart.
const LegPose kLeft{Vec3(0.40, 0.55, 0.30), deg_to_rad(5.0), 0.0};
const LegPose kRight{Vec3(0.30, 0.35, 0.30), deg_to_rad(-8.0), 0.0};

double position_error_m(const Pose2& z, const LegPose& truth) {
  return std::hypot(z.x - truth.p_body_leg.x(), z.y - truth.p_body_leg.y());
}
double angle_error_rad(const Pose2& z, const LegPose& truth) {
  return std::abs(wrap_angle(z.theta - truth.yaw_rad));
}

TEST(LegFusionScene, NoiselessSceneGivesBothLegsWithinAMillimetreAndHalfADegreeBothMethods) {
  for (Method m : {Method::kPaper, Method::kImproved}) {
    for (Side side : {Side::kRight, Side::kLeft}) {
      const Config cfg = config_for(m, side);
      const double sy = cfg.side_sign();
      // side: left mirrors the scene: the user on the robot's right.
      const LegPose left{Vec3(0.40, sy > 0 ? 0.55 : -0.35, 0.30), kLeft.yaw_rad, 0.0};
      const LegPose right{Vec3(0.30, sy > 0 ? 0.35 : -0.55, 0.30), kRight.yaw_rad, 0.0};
      const std::vector<TagPose> poses = render(cfg, left, right, 0.0, nullptr);
      LegFusion fusion(cfg);
      const FusionOutput& out = fusion.update(1.0, poses);
      for (Leg leg : {Leg::kLeft, Leg::kRight}) {
        const LegEstimate& e = out.leg(leg);
        const LegPose& truth = leg == Leg::kLeft ? left : right;
        ASSERT_EQ(e.source, LegSource::kDetected) << to_string(leg);
        EXPECT_GE(e.n_used, 1);
        EXPECT_LT(position_error_m(e.z, truth), 0.001) << static_cast<int>(m) << to_string(leg);
        EXPECT_LT(rad_to_deg(angle_error_rad(e.z, truth)), 0.5);
      }
      // Eq. 11: the midpoint of the legs, and the filter's first output equals its input.
      EXPECT_NEAR(out.P_hc_raw.x, 0.35, 0.001);
      EXPECT_NEAR(out.P_hc_raw.y, sy * 0.45, 0.001);
      EXPECT_NEAR(out.P_hc_filtered.x, out.P_hc_raw.x, 1e-12);
      for (const DetectionRecord& r : out.detections) EXPECT_TRUE(r.used);
    }
  }
}

TEST(LegFusionScene, NoiselessTiltedShankIsRecoveredByBothMethods) {
  // The shank tilts fore-aft by up to 35 deg in gait; the yaw of the tilted leg is still J_Theta.
  const LegPose left{Vec3(0.40, 0.55, 0.30), deg_to_rad(10.0), deg_to_rad(30.0)};
  const LegPose right{Vec3(0.30, 0.35, 0.30), 0.0, deg_to_rad(-30.0)};
  for (Method m : {Method::kPaper, Method::kImproved}) {
    const Config cfg = config_for(m);
    LegFusion fusion(cfg);
    const FusionOutput& out = fusion.update(0.0, render(cfg, left, right, 0.0, nullptr));
    EXPECT_LT(position_error_m(out.leg(Leg::kLeft).z, left), 0.001);
    EXPECT_LT(rad_to_deg(angle_error_rad(out.leg(Leg::kLeft).z, left)), 0.5);
    EXPECT_LT(position_error_m(out.leg(Leg::kRight).z, right), 0.001);
  }
}

TEST(LegFusionScene, TrackAnklesFollowsEachCalfAxisDownToTheAnkleAlongTheLegsHeading) {
  // Both shanks lean 30 deg with the knee ahead (pitch +30 about the leg's y: the calf axis'
  // top points forward), the left leg yawed 10 deg. The ankle is ankle_below_tag_m = 0.23 m
  // down the axis: 0.23 sin(30 deg) = 0.115 m behind the tag point along the leg's heading:
  // left (-0.115 cos 10, -0.115 sin 10) = (-0.1133, -0.0200), right (-0.115, 0); their mean
  // moves P_hc by (-0.1141, -0.0100).
  const LegPose left{Vec3(0.40, 0.55, 0.30), deg_to_rad(10.0), deg_to_rad(30.0)};
  const LegPose right{Vec3(0.30, 0.35, 0.30), 0.0, deg_to_rad(30.0)};
  for (Method m : {Method::kPaper, Method::kImproved}) {
    for (Switch sw : {Switch::kAuto, Switch::kOn}) {
      Config cfg = config_for(m);
      cfg.fusion.track_ankles = sw;
      ASSERT_NEAR(cfg.person.ankle_below_tag_m, 0.23, 1e-12);
      LegFusion fusion(cfg);
      const FusionOutput& out = fusion.update(0.0, render(cfg, left, right, 0.0, nullptr));
      const bool on = sw == Switch::kOn || m == Method::kImproved;
      const double dx = out.P_ankles_raw.x - out.P_hc_raw.x;
      const double dy = out.P_ankles_raw.y - out.P_hc_raw.y;
      EXPECT_NEAR(dx, on ? -0.1141 : 0.0, 0.002) << static_cast<int>(m);
      EXPECT_NEAR(dy, on ? -0.0100 : 0.0, 0.002) << static_cast<int>(m);
      EXPECT_EQ(out.P_ankles_raw.theta, out.P_hc_raw.theta);
      // The legs report their ankle offset either way; only the tracker input depends on the
      // switch.
      EXPECT_NEAR(out.leg(Leg::kRight).p_ankle_offset.x(), -0.115, 0.002);
      // A leg unseen keeps its last offset (the ankle's lean of its latest fix).
      const FusionOutput& next =
          fusion.update(1.0 / 120.0, render(cfg, left, right, 0.0, nullptr, true, false));
      EXPECT_NEAR(next.leg(Leg::kRight).p_ankle_offset.x(), -0.115, 0.002);
    }
  }
}

TEST(LegFusionScene, WithPixelNoiseTheImprovedFixIsMoreAccurateThanThePapers) {
  // 0.3 px corner noise, 200 trials of random leg placements around the default scene; each
  // trial a fresh pipeline (so the Kalman filter does not average over trials: this compares
  // single-tick fixes).
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> jitter_m(-0.05, 0.05);
  std::uniform_real_distribution<double> yaw_deg(-20.0, 20.0);
  std::uniform_real_distribution<double> pitch_deg(-25.0, 25.0);
  double sum_pos[2] = {0.0, 0.0}, sum_ang[2] = {0.0, 0.0};
  int n[2] = {0, 0};
  const Config cfg_paper = config_for(Method::kPaper);
  const Config cfg_improved = config_for(Method::kImproved);
  for (int trial = 0; trial < 200; ++trial) {
    const LegPose left{kLeft.p_body_leg + Vec3(jitter_m(rng), jitter_m(rng), 0.0),
                       deg_to_rad(yaw_deg(rng)), deg_to_rad(pitch_deg(rng))};
    const LegPose right{kRight.p_body_leg + Vec3(jitter_m(rng), jitter_m(rng), 0.0),
                        deg_to_rad(yaw_deg(rng)), deg_to_rad(pitch_deg(rng))};
    // The same noisy corners for both methods.
    const std::vector<TagPose> poses = render(cfg_paper, left, right, 0.3, &rng);
    for (int k = 0; k < 2; ++k) {
      LegFusion fusion(k == 0 ? cfg_paper : cfg_improved);
      const FusionOutput& out = fusion.update(0.0, poses);
      for (Leg leg : {Leg::kLeft, Leg::kRight}) {
        const LegEstimate& e = out.leg(leg);
        if (e.source != LegSource::kDetected) continue;
        const LegPose& truth = leg == Leg::kLeft ? left : right;
        sum_pos[k] += position_error_m(e.z, truth);
        sum_ang[k] += angle_error_rad(e.z, truth);
        ++n[k];
      }
    }
  }
  ASSERT_GT(n[0], 300);
  ASSERT_GT(n[1], 300);
  const double pos_paper_mm = 1e3 * sum_pos[0] / n[0], pos_improved_mm = 1e3 * sum_pos[1] / n[1];
  const double ang_paper_deg = rad_to_deg(sum_ang[0] / n[0]);
  const double ang_improved_deg = rad_to_deg(sum_ang[1] / n[1]);
  std::printf(
      "0.3 px noise, mean leg error: paper %.2f mm %.2f deg (%d fixes), improved %.2f mm "
      "%.2f deg (%d fixes)\n",
      pos_paper_mm, ang_paper_deg, n[0], pos_improved_mm, ang_improved_deg, n[1]);
  EXPECT_LT(pos_improved_mm, pos_paper_mm);
  EXPECT_LT(ang_improved_deg, ang_paper_deg);
}

TEST(LegFusionScene, TagOutsideTheDetectionRegionIsDroppedAndUnknownIdsReportedAsNone) {
  Config cfg = config_for(Method::kPaper);
  cfg.detection_region.x_m = {-0.40, 0.35};  // the left leg's tags (x about 0.36-0.44) fall out
  std::vector<TagPose> poses = render(cfg, kLeft, kRight, 0.0, nullptr);
  TagPose stranger = poses.front();
  stranger.detection.tag_id = 7;
  poses.push_back(stranger);
  LegFusion fusion(cfg);
  const FusionOutput& out = fusion.update(0.0, poses);
  int outside = 0;
  for (const DetectionRecord& r : out.detections) {
    if (r.tag_id == 7) {
      EXPECT_EQ(r.leg, Leg::kNone);
      EXPECT_FALSE(r.used);
      EXPECT_EQ(r.verdict, DetectionVerdict::kUnknownId);
    } else if (r.leg == Leg::kLeft && r.X_body_tag.translation().x() > 0.35) {
      EXPECT_FALSE(r.used);
      EXPECT_EQ(r.verdict, DetectionVerdict::kOutsideRegion);
      ++outside;
    }
  }
  EXPECT_GT(outside, 0);
  EXPECT_EQ(out.leg(Leg::kLeft).source, LegSource::kLost);
  EXPECT_EQ(out.leg(Leg::kRight).source, LegSource::kDetected);
  EXPECT_FALSE(out.valid());  // no P_hc while one leg has never been seen
}

TEST(LegFusionScene, SingleLegBenchIgnoresAFalseDetectionOfTheOtherLegsIds) {
  // Bench Test 2 (fusion.single_leg): the fixture's one tag is the person. A misplaced
  // detection of a right-leg id once made the right leg "seen"; from then on the rule table
  // stood it 0.20 m beside the tag (eq. 10, standing rule) and P_hc became their midpoint,
  // 0.10 m off in y for the rest of the trial (found in `canefollow experiment test2`, the
  // paper's method: y 4.2 cm instead of 0.3 cm). P_hc must stay the left leg's state.
  for (Method m : {Method::kPaper, Method::kImproved}) {
    Config cfg = config_for(m);
    cfg.fusion.single_leg = true;
    LegFusion fusion(cfg);
    const std::vector<TagPose> left_only = render(cfg, kLeft, kRight, 0.0, nullptr, true, false);
    const std::vector<TagPose> both = render(cfg, kLeft, kRight, 0.0, nullptr, true, true);
    double t = 0.0;
    for (int k = 0; k < 10; ++k, t += 1.0 / 120.0) fusion.update(t, left_only);
    fusion.update(t, both);  // the false sighting of the right leg's ids
    t += 1.0 / 120.0;
    for (int k = 0; k < 60; ++k, t += 1.0 / 120.0) {  // half a second: well past delta1
      const FusionOutput& out = fusion.update(t, left_only);
      ASSERT_TRUE(out.valid()) << static_cast<int>(m);
      EXPECT_NEAR(out.P_hc_raw.x, kLeft.p_body_leg.x(), 2e-3) << static_cast<int>(m);
      EXPECT_NEAR(out.P_hc_raw.y, kLeft.p_body_leg.y(), 2e-3) << static_cast<int>(m);
    }
  }
}

// A TagPose of `leg` seen by `camera` whose solutions are the truth and a flipped pose that
// tilts the calf by `flip_deg` about the camera's x axis through the tag centre.
TagPose fabricated(const Config& cfg, int camera, int tag_id, TagSlot slot, const LegPose& leg,
                   double flip_deg, bool flipped_first) {
  const Pose3 X_cam_body = cfg.cameras[static_cast<std::size_t>(camera)].X_body_cam().inverse();
  const Pose3 X_cam_tag =
      X_cam_body * leg.X() *
      X_tag_leg(slot, false, cfg.person.calf_radius_m, cfg.attachment.l_t_m, cfg.attachment.d_t_m)
          .inverse();
  Pose3 flipped = X_cam_tag;
  flipped.linear() = Eigen::AngleAxisd(deg_to_rad(flip_deg), Vec3::UnitX()) * X_cam_tag.linear();
  TagPose p;
  p.detection.camera = camera;
  p.detection.tag_id = tag_id;
  p.n_solutions = 2;
  p.solutions[flipped_first ? 0 : 1] = {flipped, 0.20};
  p.solutions[flipped_first ? 1 : 0] = {X_cam_tag, 0.25};
  return p;
}

TEST(LegFusionFlip, TheWrongBestSolutionIsRejectedByTheImprovedMethodOnly) {
  // Joint solve off (the fabricated detections have no corners), so the kept solution is what
  // enters the mean.
  for (Method m : {Method::kPaper, Method::kImproved}) {
    Config cfg = config_for(m);
    cfg.fusion.joint_solve = Switch::kOff;
    LegFusion fusion(cfg);
    // A flip that tilts the calf 70 deg (beyond max_leg_tilt_deg = 50), listed first.
    const std::vector<TagPose> poses{fabricated(cfg, 0, 0, TagSlot::kFirst, kLeft, 70.0, true),
                                     fabricated(cfg, 0, 2, TagSlot::kFirst, kRight, 0.0, false)};
    const FusionOutput& out = fusion.update(0.0, poses);
    const double err = position_error_m(out.leg(Leg::kLeft).z, kLeft);
    if (m == Method::kPaper) {
      EXPECT_EQ(out.detections[0].solution, 0);
      EXPECT_GT(err, 0.02);  // the leg centre 64 mm behind a tag tilted 70 deg moves by cm
    } else {
      EXPECT_EQ(out.detections[0].solution, 1);
      EXPECT_LT(err, 1e-9);
    }
  }
}

TEST(LegFusionFlip, ADetectionWithBothSolutionsTiltedIsRejected) {
  Config cfg = config_for(Method::kImproved);
  cfg.fusion.joint_solve = Switch::kOff;
  LegFusion fusion(cfg);
  TagPose bad = fabricated(cfg, 0, 0, TagSlot::kFirst, kLeft, 70.0, true);
  bad.solutions[1].X_cam_tag.linear() =
      Eigen::AngleAxisd(deg_to_rad(-65.0), Vec3::UnitX()) * bad.solutions[1].X_cam_tag.linear();
  const std::vector<TagPose> poses{bad};
  const FusionOutput& out = fusion.update(0.0, poses);
  EXPECT_FALSE(out.detections[0].used);
  EXPECT_EQ(out.detections[0].verdict, DetectionVerdict::kFlipRejected);
  EXPECT_EQ(out.leg(Leg::kLeft).source, LegSource::kLost);
}

TEST(LegFusionFlip, TwoUprightSolutionsAreDecidedByThePredictedLegState) {
  // Yaw flips keep the calf upright; the Kalman prediction decides.
  Config cfg = config_for(Method::kImproved);
  cfg.fusion.joint_solve = Switch::kOff;
  LegFusion fusion(cfg);
  const auto yaw_flipped = [&](bool first) {
    TagPose p = fabricated(cfg, 0, 0, TagSlot::kFirst, kLeft, 0.0, first);
    Pose3& X = p.solutions[first ? 0 : 1].X_cam_tag;
    X.linear() =
        Eigen::AngleAxisd(deg_to_rad(30.0), Vec3::UnitY()) * X.linear();  // camera y is down
    return p;
  };
  const std::vector<TagPose> good{yaw_flipped(false)};  // the truth first: initialises the track
  fusion.update(0.0, good);
  const std::vector<TagPose> swapped{yaw_flipped(true)};
  const FusionOutput& out = fusion.update(1.0 / 120.0, swapped);
  EXPECT_EQ(out.detections[0].solution, 1);
  EXPECT_LT(position_error_m(out.leg(Leg::kLeft).z, kLeft), 1e-3);
}

// The tracker's heading fix (P_ankles_raw.theta) with one leg's yaw observed (two detections)
// and the other's a single tag's: the bisector while the two agree as walking calves do (the
// scene's +5 and -8 deg), the observed leg's yaw alone, exactly, when the single tag's is off
// by more than 20 deg (-8 - 40 = -48 deg: as a flipped solve; one read -62 deg beside an
// observed -6 deg on paper-path and turned the robot off a walking user,
// docs/improved-method.md). Eq. 11's midpoint (P_hc_raw) keeps the bisector either way.
TEST(LegFusionScene, ASingleTagsYawThatContradictsTheObservedLegIsLeftOutOfTheHeading) {
  const Config cfg = config_for(Method::kImproved);
  int checked = 0;
  for (const double off_deg : {0.0, -40.0}) {
    for (std::size_t observed = 0; observed < 2; ++observed) {
      const std::size_t single = 1 - observed;
      LegPose left = kLeft, right = kRight;
      (single == 0 ? left : right).yaw_rad += deg_to_rad(off_deg);
      std::array<std::vector<TagPose>, 2> by_leg;
      for (const TagPose& p : render(cfg, left, right, 0.0, nullptr)) {
        by_leg[static_cast<std::size_t>(assign_tag(p.detection.tag_id, cfg.tags).leg)].push_back(p);
      }
      // Two detections of different tags or cameras on one leg, one on the other.
      const std::vector<TagPose>& o = by_leg[observed];
      const TagPose* second = nullptr;
      for (const TagPose& p : o) {
        if (p.detection.tag_id != o[0].detection.tag_id ||
            p.detection.camera != o[0].detection.camera)
          second = &p;
      }
      if (second == nullptr || by_leg[single].empty()) continue;
      LegFusion fusion(cfg);
      const std::vector<TagPose> input{o[0], *second, by_leg[single][0]};
      const FusionOutput& out = fusion.update(0.0, input);
      ASSERT_TRUE(out.yaw_observed);
      ++checked;
      const double yaw_observed = out.legs[observed].z.theta;
      const double yaw_single = out.legs[single].z.theta;
      const double bisector = wrap_angle(yaw_single + 0.5 * wrap_angle(yaw_observed - yaw_single));
      EXPECT_NEAR(out.P_hc_raw.theta, bisector, 1e-12);
      if (off_deg == 0.0) {
        EXPECT_LT(std::abs(rad_to_deg(wrap_angle(yaw_observed - yaw_single))), 20.0);
        EXPECT_DOUBLE_EQ(out.P_ankles_raw.theta, out.P_hc_raw.theta) << observed;
      } else {
        EXPECT_GT(std::abs(rad_to_deg(wrap_angle(yaw_observed - yaw_single))), 20.0);
        EXPECT_DOUBLE_EQ(out.P_ankles_raw.theta, yaw_observed) << observed;
      }
    }
  }
  EXPECT_GE(checked, 2);  // each case had a leg seen twice and the other at least once
}

TEST(LegFusionScene, OnlyTwoTagsOrTwoCamerasMakeALegsHeadingObserved) {
  const Config cfg = config_for(Method::kImproved);
  const std::vector<TagPose> all = render(cfg, kLeft, kRight, 0.0, nullptr);
  // The scene has, for some leg, two detections of different tags or cameras.
  const TagPose* first = nullptr;
  const TagPose* other_tag_or_camera = nullptr;
  const TagPose* same_tag_other_camera = nullptr;
  for (const TagPose& a : all) {
    for (const TagPose& b : all) {
      if (&a == &b || assign_tag(a.detection.tag_id, cfg.tags).leg !=
                          assign_tag(b.detection.tag_id, cfg.tags).leg)
        continue;
      first = &a;
      other_tag_or_camera = &b;
      if (a.detection.tag_id == b.detection.tag_id) same_tag_other_camera = &b;
    }
  }
  ASSERT_NE(first, nullptr);
  {
    LegFusion fusion(cfg);
    const std::vector<TagPose> one{*first};
    const FusionOutput& out = fusion.update(0.0, one);
    EXPECT_GT(out.leg(assign_tag(first->detection.tag_id, cfg.tags).leg).n_used, 0);
    EXPECT_FALSE(out.yaw_observed);  // one tag, one camera: the planar ambiguity
  }
  {
    LegFusion fusion(cfg);
    const std::vector<TagPose> two{*first, *other_tag_or_camera};
    EXPECT_TRUE(fusion.update(0.0, two).yaw_observed);
  }
  if (same_tag_other_camera != nullptr) {
    LegFusion fusion(cfg);
    const std::vector<TagPose> two{*first, *same_tag_other_camera};
    EXPECT_TRUE(fusion.update(0.0, two).yaw_observed);
  }
  {
    // The same tag twice from one camera (two frames in one tick) is still one view.
    LegFusion fusion(cfg);
    const std::vector<TagPose> twice{*first, *first};
    EXPECT_FALSE(fusion.update(0.0, twice).yaw_observed);
  }
}

TEST(LegFusionAngles, NearPiTheCircularMeanIsRightAndTheArithmeticWrong) {
  // Two detections of the left leg at 179 deg and -179 deg (true mean 180 deg; arithmetic 0),
  // and the right leg at -179 deg: the eq. 11 midpoint is about 180 deg (arithmetic: -89.5).
  for (Switch circular : {Switch::kOff, Switch::kOn}) {
    Config cfg = config_for(Method::kPaper);
    cfg.fusion.circular_mean = circular;
    cfg.fusion.reject_flip = Switch::kOff;  // the fabricated legs face away from the cameras
    LegFusion fusion(cfg);
    LegPose l1 = kLeft, l2 = kLeft, r = kRight;
    l1.yaw_rad = deg_to_rad(179.0);
    l2.yaw_rad = deg_to_rad(-179.0);
    r.yaw_rad = deg_to_rad(-179.0);
    const std::vector<TagPose> poses{fabricated(cfg, 0, 0, TagSlot::kFirst, l1, 0.0, false),
                                     fabricated(cfg, 1, 1, TagSlot::kSecond, l2, 0.0, false),
                                     fabricated(cfg, 0, 2, TagSlot::kFirst, r, 0.0, false)};
    const FusionOutput& out = fusion.update(0.0, poses);
    const double left_deg = rad_to_deg(out.leg(Leg::kLeft).z.theta);
    const double phc_deg = rad_to_deg(out.P_hc_raw.theta);
    if (circular == Switch::kOn) {
      EXPECT_NEAR(std::abs(left_deg), 180.0, 1e-6);
      EXPECT_NEAR(phc_deg, -179.5, 1e-6);  // the bisector of 180 and -179 deg
    } else {
      EXPECT_NEAR(left_deg, 0.0, 1e-6);   // the paper's arithmetic mean: pointing backwards
      EXPECT_NEAR(phc_deg, -89.5, 1e-6);  // (0 + -179) / 2
    }
  }
}

// Mid-swing: the left leg swings forward at 1 m/s past the standing right leg (the stance
// leg) and is occluded for 200 ms.
double occlusion_error_m(Method m, double coast_tau_s = 0.0) {
  Config cfg = config_for(m);
  cfg.fusion.kf.coast_tau_s = coast_tau_s;
  LegFusion fusion(cfg);
  const double dt = 1.0 / 120.0;
  const LegPose right{Vec3(0.45, 0.35, 0.30), 0.0, 0.0};
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < 54; ++i) {  // 0.45 s; the left leg from x = 0.25 m to 0.69 m
    const double t = i * dt;
    const LegPose left{Vec3(0.25 + 1.0 * t, 0.55, 0.30), 0.0, 0.0};
    const bool occluded = i >= 24 && i < 48;  // t in [0.2, 0.4)
    const FusionOutput& out = fusion.update(t, render(cfg, left, right, 0.0, nullptr, !occluded));
    EXPECT_EQ(out.leg(Leg::kRight).source, LegSource::kDetected) << t;
    if (!occluded) {
      EXPECT_EQ(out.leg(Leg::kLeft).source, LegSource::kDetected) << t;
    } else {
      sum += position_error_m(out.leg(Leg::kLeft).z, left);
      ++n;
    }
  }
  return sum / n;
}

TEST(LegFusionOcclusion, KalmanBridgesA200MsOcclusionAtOneMetrePerSecondBetterThanTheRuleTable) {
  const double paper_m = occlusion_error_m(Method::kPaper);
  const double improved_m = occlusion_error_m(Method::kImproved);
  std::printf(
      "200 ms occlusion at 1 m/s, mean left-leg error: rule table %.1f mm, Kalman %.1f mm\n",
      1e3 * paper_m, 1e3 * improved_m);
  // Rule table, last detection at frame 23: frames 24-34 extrapolate exactly (dT1 < 100 ms),
  // frames 35 or 36 to 47 stand beside the right leg at x = 0.45 m while the truth is
  // 0.25 + i / 120 m: errors 0.092-0.192 m, a mean over the 24 frames of 0.073-0.077 m.
  EXPECT_NEAR(paper_m, 0.075, 0.004);
  EXPECT_LT(improved_m, 0.2 * paper_m);
  // The default coasting (fusion.kf.coast_tau_s 0.06 s) assumes an unseen foot is about to
  // land, so it is worse on this constant-velocity leg (measured 48.8 mm) but still better
  // than the rule table; the next test shows what it buys, a foot that lands while unseen.
  const double coasting_m = occlusion_error_m(Method::kImproved, 0.06);
  EXPECT_GT(coasting_m, improved_m);
  EXPECT_LT(coasting_m, paper_m);
}

// The case the default coasting is for: a swinging foot that lands while occluded. The user
// walks at about 1 m/s (P1: 1.02 m/s) beside a standing robot; the left foot swings at twice
// that, 2 m/s, x = 0.20 + 2 t, until it lands at t = 0.25 s (50 ms into the occlusion, 58 ms
// after the last fix) at x = 0.70 m, 0.25 m ahead of the standing right foot, and stands
// there. Occluded for t in [0.2, 0.4) as above; the method's defaults (coast_tau_s 0.06 s).
struct LandingFootErrors {
  double mean_m = 0.0;  // over the 24 occluded frames
  double end_m = 0.0;   // at the last occluded frame, t = 47/120 s
};
LandingFootErrors landing_foot_errors(Method m) {
  const Config cfg = config_for(m);
  LegFusion fusion(cfg);
  const double dt = 1.0 / 120.0;
  const LegPose right{Vec3(0.45, 0.35, 0.30), 0.0, 0.0};
  LandingFootErrors e;
  int n = 0;
  for (int i = 0; i < 54; ++i) {
    const double t = i * dt;
    const LegPose left{Vec3(0.20 + 2.0 * std::min(t, 0.25), 0.55, 0.30), 0.0, 0.0};
    const bool occluded = i >= 24 && i < 48;
    const FusionOutput& out = fusion.update(t, render(cfg, left, right, 0.0, nullptr, !occluded));
    EXPECT_EQ(out.leg(Leg::kRight).source, LegSource::kDetected) << t;
    if (!occluded) {
      EXPECT_EQ(out.leg(Leg::kLeft).source, LegSource::kDetected) << t;
    } else {
      e.end_m = position_error_m(out.leg(Leg::kLeft).z, left);
      e.mean_m += e.end_m;
      ++n;
    }
  }
  e.mean_m /= n;
  return e;
}

TEST(LegFusionOcclusion, KalmanCoastingBridgesAFootThatLandsDuringTheOcclusion) {
  const LandingFootErrors paper = landing_foot_errors(Method::kPaper);
  const LandingFootErrors kalman = landing_foot_errors(Method::kImproved);
  std::printf(
      "foot landing in a 200 ms occlusion: rule table mean %.1f mm, end %.1f mm; Kalman mean "
      "%.1f mm, end %.1f mm\n",
      1e3 * paper.mean_m, 1e3 * paper.end_m, 1e3 * kalman.mean_m, 1e3 * kalman.end_m);
  // Kalman, last fix at t_f = 23/120 s, x_f = 0.5833 m, v = 2 m/s: constant velocity for 1/60 s,
  // then the velocity decays with tau = 0.06 s, so at t_f + s the predicted displacement is
  // v (1/60 + tau (1 - e^-(s - 1/60)/tau)). At the end, s = 0.2 s: 2 (0.01667 + 0.06 (1 -
  // e^-3.056)) = 2 (0.01667 + 0.05717) = 0.1477 m, to x = 0.7310 m against the landed 0.70 m:
  // 31.0 mm ahead. Frame by frame the same formula gives 0-31 mm, a mean of 15.3 mm. The
  // margin, 3 mm, covers the filter's velocity estimate after 24 noise-free fixes and the pose
  // solver's rounding. Constant velocity (no decay) would end 0.283 m ahead.
  EXPECT_NEAR(kalman.end_m, 0.0310, 0.003);
  EXPECT_NEAR(kalman.mean_m, 0.0153, 0.003);
  // Rule table: frames 24-30 extrapolate exactly (the foot lands at frame 30), 31-34 overshoot
  // by 17-67 mm, from frame 35 or 36 (dT1 >= 100 ms) the foot stands beside the right leg at
  // x = 0.45 m, 0.25 m behind the landed foot: a mean of 0.135-0.142 m, 0.25 m at the end.
  EXPECT_NEAR(paper.end_m, 0.25, 0.002);
  EXPECT_NEAR(paper.mean_m, 0.139, 0.005);
  // The Kalman's error is a fifth of the rule table's or less, on the mean and at the end.
  EXPECT_LT(kalman.mean_m, 0.2 * paper.mean_m);
  EXPECT_LT(kalman.end_m, 0.2 * paper.end_m);
}

// A planted foot seen from a robot driving forward at 1 m/s: in the body frame the foot moves
// back at 1 m/s, in the odom frame it stands still. The left foot is occluded for 200 ms.
double planted_foot_error_m(Switch legs_in_odom) {
  Config cfg = config_for(Method::kImproved);
  cfg.fusion.legs_in_odom = legs_in_odom;
  LegFusion fusion(cfg);
  const double dt = 1.0 / 120.0;
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < 54; ++i) {
    const double t = i * dt;
    const Pose2 X_odom_body{1.0 * t, 0.0, 0.0};
    const LegPose left{Vec3(0.70 - 1.0 * t, 0.55, 0.30), 0.0, 0.0};   // odom x = 0.70
    const LegPose right{Vec3(0.50 - 1.0 * t, 0.35, 0.30), 0.0, 0.0};  // odom x = 0.50
    const bool occluded = i >= 24 && i < 48;
    const FusionOutput& out =
        fusion.update(t, render(cfg, left, right, 0.0, nullptr, !occluded), &X_odom_body);
    if (occluded) {
      sum += position_error_m(out.leg(Leg::kLeft).z, left);
      ++n;
    }
  }
  return sum / n;
}

TEST(LegFusionOcclusion, InTheOdomFrameAPlantedFootIsBridgedExactly) {
  const double odom_m = planted_foot_error_m(Switch::kAuto);  // improved: on
  const double body_m = planted_foot_error_m(Switch::kOff);
  std::printf("planted foot, 200 ms occlusion, robot at 1 m/s: odom frame %.1f mm, body %.1f mm\n",
              1e3 * odom_m, 1e3 * body_m);
  // Odom frame: the foot's velocity is zero, the prediction stays put (noise-free scene).
  EXPECT_LT(odom_m, 0.001);
  // Body frame: the coasting velocity decays while the foot keeps moving back at 1 m/s: after
  // 1/60 s of constant velocity the prediction lags by t - 1/60 - 0.06 (1 - e^-(t - 1/60)/0.06),
  // 0 to 0.126 m over the 200 ms, several centimetres on average.
  EXPECT_GT(body_m, 0.03);
}

TEST(LegFusionOcclusion, BothLegsMissingEachHoldsItsOwnStateAndNothingIsLost) {
  const Config cfg = config_for(Method::kPaper);
  LegFusion fusion(cfg);
  fusion.update(0.0, render(cfg, kLeft, kRight, 0.0, nullptr));
  const FusionOutput& out = fusion.update(0.5, {});
  EXPECT_EQ(out.leg(Leg::kLeft).source, LegSource::kHeld);
  EXPECT_EQ(out.leg(Leg::kRight).source, LegSource::kHeld);
  EXPECT_NEAR(out.leg(Leg::kLeft).z.x, kLeft.p_body_leg.x(), 1e-3);
  EXPECT_TRUE(out.valid());
}

TEST(LegFusionOcclusion, ImprovedMethodStandsAMissingLegBesideTheOtherBeyondTheHorizon) {
  const Config cfg = config_for(Method::kImproved);  // max_predict_s = 0.4
  LegFusion fusion(cfg);
  fusion.update(0.0, render(cfg, kLeft, kRight, 0.0, nullptr));
  const FusionOutput& a = fusion.update(0.3, render(cfg, kLeft, kRight, 0.0, nullptr, false));
  EXPECT_EQ(a.leg(Leg::kLeft).source, LegSource::kPredicted);
  const FusionOutput& b = fusion.update(0.5, render(cfg, kLeft, kRight, 0.0, nullptr, false));
  EXPECT_EQ(b.leg(Leg::kLeft).source, LegSource::kStanding);
  EXPECT_NEAR(b.leg(Leg::kLeft).z.y, kRight.p_body_leg.y() + 0.20,
              1e-3);  // +d: left of the right leg
}

TEST(LegFusionVelocity, PersonVelocityIsTheWalkingSpeedInBothMethods) {
  // Both legs move at 0.5 m/s along x (the user walking away from a standing robot).
  for (Method m : {Method::kPaper, Method::kImproved}) {
    const Config cfg = config_for(m);
    LegFusion fusion(cfg);
    EXPECT_FALSE(fusion.update(0.0, {}).person_velocity.allFinite());  // unknown: NaN
    const double dt = 1.0 / 120.0;
    Vec3 v = Vec3::Zero();
    for (int i = 1; i <= 36; ++i) {  // 0.3 s
      const double t = i * dt;
      const LegPose left{Vec3(0.40 + 0.5 * t, 0.55, 0.30), 0.0, 0.0};
      const LegPose right{Vec3(0.30 + 0.5 * t, 0.35, 0.30), 0.0, 0.0};
      v = fusion.update(t, render(cfg, left, right, 0.0, nullptr)).person_velocity;
    }
    // Kalman: the legs' velocities; paper: the difference of the filtered P_hc, whose slope
    // on a ramp settles to the ramp's slope (unity DC gain) after the filter's transient.
    EXPECT_NEAR(v.x(), 0.5, 0.02) << static_cast<int>(m);
    EXPECT_NEAR(v.y(), 0.0, 0.02);
    EXPECT_NEAR(v.z(), 0.0, 0.05);
  }
}

// The filter's range is the parameter table's (the constructors only assert it): the paper's
// cutoff of 100 Hz at 120 Hz is refused there, naming the key, the value and the bound.
TEST(LegFusionConfig, TheTableRefusesTheCutoffAboveNyquist) {
  Config cfg = default_config();
  cfg.filter.cutoff_hz = 100.0;  // the paper's value at 120 Hz
  try {
    (void)validate(cfg);
    ADD_FAILURE() << "the table accepted filter.cutoff_hz = 100 at 120 Hz";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "config: filter.cutoff_hz = 100 must be below rate_hz / 2 = 60 Hz");
  }
}

}  // namespace
}  // namespace canefollow
