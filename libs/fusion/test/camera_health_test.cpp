// The camera health monitor (camera_health.hpp) with the default robot's four cameras
// (default_config(): cam0 at 30 deg to forward, cam1 at 90 deg (left), cam2 at -90 deg,
// cam3 at -30 deg, 0.10 m from the centre at 0.30 m, about 88 deg horizontal field of view)
// and the default health settings (frame 0.5 s, no tags 2 s, tags facing within 60 deg),
// ticked at 120 Hz. The legs of a user beside the robot, facing forward (yaw 0), stand at
// (0.30, 0.55) (left) and (0.30, 0.35) (right): from cam0 they are 36 and 21 deg off its
// axis, from cam1 the left leg is 37 deg off and the right one 56 deg (outside its 44 deg
// half field of view), and both are behind cam2 and cam3. The tags, on the calves' sides
// towards the robot, face cam0 and cam1 (the fusion tests' synthetic detections, with a
// 70 deg limit, find two tags of the left leg in each).
#include "canefollow/fusion/camera_health.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

namespace canefollow {
namespace {

constexpr double kDt = 1.0 / 120.0;
const Vec3 kLeftLeg(0.30, 0.55, 0.30);
const Vec3 kRightLeg(0.30, 0.35, 0.30);

LegObservation leg(const Vec3& p_body, bool detected = true, double yaw_rad = 0.0) {
  LegObservation o;
  o.p_body = p_body;
  o.yaw_rad = yaw_rad;
  o.detected = detected;
  return o;
}

struct Trace {
  Config cfg = default_config();
  CameraHealthMonitor monitor{cfg};
  std::vector<CameraHealthEvent> events;
  int tick = 0;

  /// One tick: camera i delivers one frame with dets[i] tag detections (a negative entry:
  /// no frame); the legs, at `left` and `right`, detected this tick or not.
  void step(const std::array<int, 4>& dets, bool legs_detected = true, const Vec3& left = kLeftLeg,
            const Vec3& right = kRightLeg) {
    for (int i = 0; i < 4; ++i)
      if (dets[static_cast<std::size_t>(i)] >= 0)
        monitor.add_frame(i, dets[static_cast<std::size_t>(i)]);
    const std::array<LegObservation, 2> legs{leg(left, legs_detected), leg(right, legs_detected)};
    for (const CameraHealthEvent& e : monitor.update(tick * kDt, legs)) events.push_back(e);
    ++tick;
  }
  double t() const { return (tick - 1) * kDt; }
};

// The geometry the other cases rely on (numbers in the file's comment).
TEST(CameraHealth, InViewFollowsTheCamerasFieldOfViewAndRange) {
  Trace r;
  EXPECT_TRUE(r.monitor.sees_leg(0, leg(kLeftLeg)));
  EXPECT_TRUE(r.monitor.sees_leg(0, leg(kRightLeg)));
  EXPECT_TRUE(r.monitor.sees_leg(1, leg(kLeftLeg)));
  EXPECT_FALSE(r.monitor.in_view(1, kRightLeg));  // 56 deg off cam1's axis
  EXPECT_FALSE(r.monitor.sees_leg(1, leg(kRightLeg)));
  for (int cam : {2, 3}) {
    EXPECT_FALSE(r.monitor.sees_leg(cam, leg(kLeftLeg)));
    EXPECT_FALSE(r.monitor.sees_leg(cam, leg(kRightLeg)));
  }
  // Turned 90 deg (facing the robot's side), the tags face away from cam1 by more than
  // 60 deg; so does a leg of unknown yaw, which counts nowhere.
  EXPECT_FALSE(r.monitor.sees_leg(1, leg(kLeftLeg, true, deg_to_rad(90.0))));
  EXPECT_FALSE(r.monitor.sees_leg(0, leg(kLeftLeg, true, std::nan(""))));
  // Along cam0's axis: in view up to health.max_range_m (1.2 m), not beyond.
  const Pose3 X_body_cam0 = r.cfg.cameras[0].X_body_cam();
  EXPECT_TRUE(r.monitor.in_view(0, X_body_cam0 * Vec3(0.0, 0.0, 1.15)));
  EXPECT_FALSE(r.monitor.in_view(0, X_body_cam0 * Vec3(0.0, 0.0, 1.25)));
  // Near the image border, 20 px margin: u = cx + fx x (1 + k1 x^2 + k2 x^4) (distortion
  // -0.05, 0.01) is 319.5 + 330 * 0.685 = 545.5 px at x = 0.7 (inside 619) and
  // 319.5 + 330 * 0.915 = 621.5 px at x = 0.95 (outside); both 0.6 m ahead, within range.
  EXPECT_TRUE(r.monitor.in_view(0, X_body_cam0 * Vec3(0.7 * 0.6, 0.0, 0.6)));
  EXPECT_FALSE(r.monitor.in_view(0, X_body_cam0 * Vec3(0.95 * 0.6, 0.0, 0.6)));
  EXPECT_FALSE(r.monitor.in_view(0, Vec3::Constant(std::nan(""))));
}

// A camera that delivers no frames raises its event at health.frame_timeout_s and not
// before; the others raise nothing; frames again give one "recovered" event.
TEST(CameraHealth, NoFramesRaisedAtTheTimeoutAndNotBefore) {
  Trace r;
  const double timeout = r.cfg.health.frame_timeout_s;
  while (r.tick * kDt < timeout - 1e-9) r.step({3, 1, 0, -1});  // cam3 silent
  EXPECT_TRUE(r.events.empty()) << "raised before the timeout at t = " << r.events[0].t_s;
  r.step({3, 1, 0, -1});
  ASSERT_EQ(r.events.size(), 1u);
  const CameraHealthEvent e = r.events[0];
  EXPECT_EQ(e.camera, 3);
  EXPECT_EQ(e.kind, CameraHealthKind::kNoFrames);
  EXPECT_FALSE(e.recovered);
  EXPECT_NEAR(e.t_s, timeout, kDt);
  EXPECT_NEAR(e.duration_s, timeout, kDt);
  EXPECT_EQ(r.monitor.describe(e), "camera 3 (cam3): no frame for 0.50 s");
  EXPECT_FALSE(r.monitor.status()[3].frames_ok);
  // Once raised, not again while the camera stays silent.
  for (int i = 0; i < 240; ++i) r.step({3, 1, 0, -1});
  EXPECT_EQ(r.events.size(), 1u);
  r.step({3, 1, 0, 0});
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_TRUE(r.events[1].recovered);
  EXPECT_EQ(r.events[1].kind, CameraHealthKind::kNoFrames);
  EXPECT_NEAR(r.events[1].duration_s, r.t(), 1e-9);  // silent since the first tick
  EXPECT_TRUE(r.monitor.status()[3].frames_ok);
  EXPECT_EQ(r.monitor.status()[3].frames, 1);
  EXPECT_EQ(r.monitor.status()[0].detections, 3L * r.tick);
}

// cam2 and cam3 face away from the user: frames without tags for 10 s raise nothing.
TEST(CameraHealth, FarSideCamerasThatSeeNothingAreHealthy) {
  Trace r;
  for (int i = 0; i < 1200; ++i) r.step({2, 1, 0, 0});
  EXPECT_TRUE(r.events.empty()) << r.monitor.describe(r.events[0]);
  EXPECT_EQ(r.monitor.status()[2].ticks_leg_in_view, 0);
  EXPECT_EQ(r.monitor.status()[0].ticks_leg_in_view, 1200);
}

// cam0 delivers frames without tags while cam1 tracks the left leg, whose tags face cam0:
// raised after no_tags_timeout_s (2 s) of that, not before; a tag again recovers it.
TEST(CameraHealth, NoTagsWhileALegIsInViewRaised) {
  Trace r;
  const double timeout = r.cfg.health.no_tags_timeout_s;
  // The first tick starts the clock; 2 s of time in view are then reached at t = 2 s.
  while (r.tick * kDt < timeout - 1e-9) r.step({0, 1, 0, 0});
  EXPECT_TRUE(r.events.empty()) << "raised before the timeout at t = " << r.events[0].t_s;
  r.step({0, 1, 0, 0});
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].camera, 0);
  EXPECT_EQ(r.events[0].kind, CameraHealthKind::kNoTags);
  EXPECT_FALSE(r.events[0].recovered);
  EXPECT_NEAR(r.events[0].t_s, timeout, kDt);
  EXPECT_EQ(r.monitor.describe(r.events[0]),
            "camera 0 (cam0): no tags for 2.00 s while a leg is in its view");
  EXPECT_FALSE(r.monitor.status()[0].tags_ok);
  EXPECT_TRUE(r.monitor.status()[0].frames_ok);
  for (int i = 0; i < 120; ++i) r.step({0, 1, 0, 0});
  EXPECT_EQ(r.events.size(), 1u);
  r.step({1, 1, 0, 0});
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_TRUE(r.events[1].recovered);
  EXPECT_EQ(r.events[1].kind, CameraHealthKind::kNoTags);
  EXPECT_NEAR(r.events[1].duration_s, r.t(), 1e-9);
}

// The same silent cam0, but the legs lie outside its view (behind the robot): no event.
TEST(CameraHealth, NoTagsWithTheLegsOutsideTheViewRaisesNothing) {
  Trace r;
  const Vec3 behind_left(-0.35, 0.55, 0.30);
  const Vec3 behind_right(-0.35, 0.35, 0.30);
  ASSERT_FALSE(r.monitor.in_view(0, behind_left));
  ASSERT_FALSE(r.monitor.in_view(0, behind_right));
  for (int i = 0; i < 600; ++i) r.step({0, 1, 0, 0}, true, behind_left, behind_right);
  EXPECT_TRUE(r.events.empty()) << r.monitor.describe(r.events[0]);
}

// A leg in a camera's field of view with its tags turned away from it (the user turned to
// face the robot's side) is not "in view": cam1 seeing nothing then raises nothing.
TEST(CameraHealth, ALegWhoseTagsFaceAwayIsNotInView) {
  Trace r;
  const Vec3 left(0.30, 0.55, 0.30);
  for (int i = 0; i < 600; ++i) {
    r.monitor.add_frame(0, 2);
    r.monitor.add_frame(1, 0);
    r.monitor.add_frame(2, 0);
    r.monitor.add_frame(3, 0);
    const std::array<LegObservation, 2> legs{leg(left, true, deg_to_rad(90.0)),
                                             leg(kRightLeg, true, deg_to_rad(90.0))};
    for (const CameraHealthEvent& e : r.monitor.update(i * kDt, legs)) r.events.push_back(e);
  }
  ASSERT_TRUE(r.monitor.in_view(1, left));  // the leg itself is in cam1's field of view
  EXPECT_TRUE(r.events.empty()) << r.monitor.describe(r.events[0]);
  EXPECT_EQ(r.monitor.status()[1].ticks_leg_in_view, 0);
}

// Legs no camera has detected for longer than health.leg_recent_s (a person who has gone,
// held at their last place) say nothing about cam0, which sees nothing either.
TEST(CameraHealth, LegsNotDetectedRecentlyDoNotCount) {
  Trace r;
  r.step({0, 1, 0, 0}, true);
  for (int i = 0; i < 600; ++i) r.step({0, 0, 0, 0}, false);
  EXPECT_TRUE(r.events.empty()) << r.monitor.describe(r.events[0]);
  EXPECT_EQ(r.monitor.status()[0].ticks_leg_in_view, 1 + 30);  // 0.25 s after the detection
}

// A camera without frames raises the frame event only, not also the tags one.
TEST(CameraHealth, ADeadCameraIsNotAlsoReportedForMissingTags) {
  Trace r;
  for (int i = 0; i < 600; ++i) r.step({-1, 1, 0, 0});
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, CameraHealthKind::kNoFrames);
  EXPECT_EQ(r.events[0].camera, 0);
}

}  // namespace
}  // namespace canefollow
