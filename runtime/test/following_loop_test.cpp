// The following loop on synthetic detections: a user standing at the target pose, seen first
// with every tag and then by one tag of one leg from one camera whose yaw drifts (the planar
// pose ambiguity of a single tag seen near its frontal view, as logged in a simulated trial).
#include "canefollow/runtime/following_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "synthetic_tags.hpp"

namespace canefollow {
namespace {

// One leg's synthetic detections (test::synthetic_leg_detections) as camera frames captured
// at t_capture_s, optionally from one camera and of one tag id only.
void add_leg_detections(const Config& cfg, Leg leg, const Pose3& X_body_leg, double t_capture_s,
                        std::vector<CameraFrame>& frames, int only_camera = -1,
                        int only_tag_id = -1) {
  for (const TagDetection& d : test::synthetic_leg_detections(cfg, leg, X_body_leg)) {
    if ((only_camera >= 0 && d.camera != only_camera) ||
        (only_tag_id >= 0 && d.tag_id != only_tag_id))
      continue;
    CameraFrame* frame = nullptr;
    for (CameraFrame& f : frames) {
      if (f.camera == d.camera) frame = &f;
    }
    if (frame == nullptr) {
      frames.push_back(CameraFrame{d.camera, t_capture_s, false, {}, {}});
      frame = &frames.back();
    }
    frame->detections.push_back(d);
  }
}

BaseStatus still_base(double t_s) {
  BaseStatus s;
  s.valid = true;
  s.link_ok = true;
  s.t_received_s = t_s;
  return s;  // wheels at rest: the robot has not moved
}

TEST(FollowingLoop, ASingleTagsDriftingYawDoesNotTurnTheRobotBesideAStandingUser) {
  Config cfg = default_config();  // method improved, the user ahead-left at (0.35, 0.45)
  FollowingLoop loop(cfg);
  // The user stands at the target: calves 0.22 m apart about (0.35, 0.45), facing +x within
  // a few degrees (the legs of the fusion tests' scene).
  const Pose3 X_body_left =
      pose_from_xyz_rpy(Vec3(0.40, 0.55, 0.30), Vec3(0.0, 0.0, deg_to_rad(5.0)));
  const Vec3 p_body_right(0.30, 0.35, 0.30);
  const double yaw_right = deg_to_rad(-8.0);
  const double dt = 1.0 / cfg.rate_hz;
  const double latency_s = 0.02;
  std::vector<CameraFrame> frames;
  double max_wz_single = 0.0;
  double heading_before_deg = 0.0;
  double max_heading_change_deg = 0.0;
  double yaw_seen_end_deg = 0.0;
  int single_tag_ticks = 0;
  for (int i = 0; i < static_cast<int>(4.0 * cfg.rate_hz); ++i) {
    const double t = i * dt;
    const double t_capture = t - latency_s;
    frames.clear();
    if (t < 2.0) {
      // Both legs, every tag every camera sees: headings measured.
      add_leg_detections(cfg, Leg::kLeft, X_body_left, t_capture, frames);
      add_leg_detections(cfg, Leg::kRight,
                         pose_from_xyz_rpy(p_body_right, Vec3(0.0, 0.0, yaw_right)), t_capture,
                         frames);
    } else {
      // One tag of the near leg from cam0 only, its solved yaw drifting to -40 deg in 2 s
      // (the logged drift was -25 deg in 0.1 s, then -80 deg in 0.8 s) while the leg stands.
      const double yaw = yaw_right + deg_to_rad(-20.0) * (t - 2.0);
      add_leg_detections(cfg, Leg::kRight, pose_from_xyz_rpy(p_body_right, Vec3(0.0, 0.0, yaw)),
                         t_capture, frames, 0, cfg.tags.right_ids[0]);
    }
    const TickRecord& r = loop.tick(t, frames, still_base(t));
    ASSERT_NE(r.command, nullptr);
    if (t < 2.0) {
      heading_before_deg = rad_to_deg(r.est_phc.theta);
      continue;
    }
    ASSERT_GT(r.detections, 0) << "t " << t;  // the tag is in cam0's view
    ASSERT_EQ(r.detections, 1);
    ++single_tag_ticks;
    max_wz_single = std::max(max_wz_single, std::abs(r.command->controller_body.wz_radps));
    yaw_seen_end_deg = rad_to_deg(r.fusion->leg(Leg::kRight).z.theta);
    max_heading_change_deg = std::max(max_heading_change_deg,
                                      std::abs(rad_to_deg(r.est_phc.theta) - heading_before_deg));
  }
  EXPECT_GT(single_tag_ticks, 200);
  // The leg's own state follows the (wrong) yaw it is given ...
  EXPECT_LT(yaw_seen_end_deg, -30.0);
  // ... but the person's heading holds what the last unambiguous fixes said (-1.5 deg, the
  // mean of the legs' -8 and +5 deg), and the robot is not turned: what remains is the heading
  // controller's integral of those 1.5 deg on a robot that never moves in this test (0.06 to
  // 0.09 rad/s). Following the drift, the estimate reached -40 deg and the command 30 rad/s.
  EXPECT_NEAR(heading_before_deg, -1.5, 0.5);
  EXPECT_LT(max_heading_change_deg, 1.0);
  EXPECT_LT(max_wz_single, 0.15);
}

// Camera health through the loop: a user stands beside the robot facing forward, calves at
// (0.30, 0.55) and (0.30, 0.35) (where the synthetic detections find the left leg's two tags
// in cam0 and in cam1, the right leg's in cam0 only), every camera delivers a frame each
// tick, and cam0's frames hold no tags (covered) while cam1 still sees the far leg, whose
// tags face cam0. The loop gives the monitor the fusion's legs at the height of their tags:
// cam0 raises "no tags" after health.no_tags_timeout_s (2 s) and nothing else is raised.
// With cam0's tags kept (the control), nothing at all.
std::vector<CameraHealthEvent> health_events_standing_user(bool cam0_covered, int* cam0_tags_seen) {
  const Config cfg = default_config();
  FollowingLoop loop(cfg);
  const Pose3 X_body_left = pose_from_xyz_rpy(Vec3(0.30, 0.55, 0.30), Vec3::Zero());
  const Pose3 X_body_right = pose_from_xyz_rpy(Vec3(0.30, 0.35, 0.30), Vec3::Zero());
  std::vector<CameraHealthEvent> events;
  std::vector<CameraFrame> frames;
  *cam0_tags_seen = 0;
  for (int i = 0; i < static_cast<int>(3.0 * cfg.rate_hz); ++i) {
    const double t = i / cfg.rate_hz;
    frames.clear();
    for (int cam = 0; cam < 4; ++cam) frames.push_back(CameraFrame{cam, t - 0.02, false, {}, {}});
    add_leg_detections(cfg, Leg::kLeft, X_body_left, t - 0.02, frames);
    add_leg_detections(cfg, Leg::kRight, X_body_right, t - 0.02, frames);
    *cam0_tags_seen += static_cast<int>(frames[0].detections.size());
    if (cam0_covered) frames[0].detections.clear();
    const TickRecord& r = loop.tick(t, frames, still_base(t));
    events.insert(events.end(), r.health_events.begin(), r.health_events.end());
    EXPECT_EQ(r.camera_health.size(), 4u);
  }
  return events;
}

TEST(FollowingLoop, ACoveredCameraWithALegInViewRaisesAHealthEvent) {
  int cam0_tags = 0;
  const std::vector<CameraHealthEvent> covered = health_events_standing_user(true, &cam0_tags);
  ASSERT_GT(cam0_tags, 0);  // uncovered, cam0 sees the user
  ASSERT_EQ(covered.size(), 1u);
  EXPECT_EQ(covered[0].camera, 0);
  EXPECT_EQ(covered[0].kind, CameraHealthKind::kNoTags);
  EXPECT_FALSE(covered[0].recovered);
  EXPECT_NEAR(covered[0].t_s, default_config().health.no_tags_timeout_s, 1.5 / 120.0);
  EXPECT_TRUE(health_events_standing_user(false, &cam0_tags).empty());
}

// A frozen camera (its driver repeating the last frame, with the old capture time) is not a
// camera that sees the user: the repeated frames are no sighting, so the user is lost after
// lost_timeout_s as with a dead camera (apps/canefollow/test/fault_matrix_test.cpp's
// camera_frozen row in the closed loop). Frames of one camera sharing a capture time within
// a tick still count.
TEST(FollowingLoop, RepeatedFramesOfAFrozenCameraAreNoSighting) {
  const Config cfg = default_config();
  FollowingLoop loop(cfg);
  const Pose3 X_body_left = pose_from_xyz_rpy(Vec3(0.40, 0.55, 0.30), Vec3::Zero());
  const Pose3 X_body_right = pose_from_xyz_rpy(Vec3(0.30, 0.35, 0.30), Vec3::Zero());
  const double dt = 1.0 / cfg.rate_hz;
  std::vector<CameraFrame> frozen;
  bool seen_after_freeze = false;
  SafetyState state_at_end = SafetyState::kIdle;
  for (int i = 0; i < static_cast<int>(3.0 * cfg.rate_hz); ++i) {
    const double t = i * dt;
    std::vector<CameraFrame> frames;
    if (t < 1.5) {
      add_leg_detections(cfg, Leg::kLeft, X_body_left, t - 0.02, frames);
      add_leg_detections(cfg, Leg::kRight, X_body_right, t - 0.02, frames);
      frozen = frames;
    } else {
      frames = frozen;  // the same frames again, their capture time of 1.5 s ago
    }
    const TickRecord& r = loop.tick(t, frames, still_base(t));
    if (t < 1.5) {
      ASSERT_GT(r.fusion->leg(Leg::kLeft).n_used, 0) << "t = " << t;
    } else {
      seen_after_freeze = seen_after_freeze || r.fusion->leg(Leg::kLeft).n_used > 0 ||
                          r.fusion->leg(Leg::kRight).n_used > 0;
    }
    state_at_end = r.command->state;
  }
  EXPECT_FALSE(seen_after_freeze);
  EXPECT_NE(state_at_end, SafetyState::kFollowing);
}

}  // namespace
}  // namespace canefollow
