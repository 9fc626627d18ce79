// The following loop on synthetic detections: a user standing at the target pose, seen first
// with every tag and then by one tag of one leg from one camera whose yaw drifts (the planar
// pose ambiguity of a single tag seen near its frontal view, as logged in a simulated trial).
#include "canefollow/runtime/following_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "canefollow/fusion/tag_to_leg.hpp"
#include "canefollow/perception/pose.hpp"

namespace canefollow {
namespace {

// Detections of one leg's tags as the config's cameras see them: corners projected with the
// camera's intrinsics, kept when the tag faces the camera within 70 deg and lies in the image.
void add_leg_detections(const Config& cfg, Leg leg, const Pose3& X_body_leg, double t_capture_s,
                        std::vector<CameraFrame>& frames, int only_camera = -1,
                        int only_slot = -1) {
  const std::vector<int>& ids = leg == Leg::kLeft ? cfg.tags.left_ids : cfg.tags.right_ids;
  const std::array<Vec3, 4> corners = tag_object_corners(cfg.tags.size_m);
  for (int slot = 0; slot < 2; ++slot) {
    if (only_slot >= 0 && slot != only_slot) continue;
    const Pose3 X_body_tag =
        X_body_leg * X_tag_leg(slot == 0 ? TagSlot::kFirst : TagSlot::kSecond,
                               cfg.side == Side::kLeft, cfg.person.calf_radius_m,
                               cfg.attachment.l_t_m, cfg.attachment.d_t_m)
                         .inverse();
    for (int cam = 0; cam < static_cast<int>(cfg.cameras.size()); ++cam) {
      if (only_camera >= 0 && cam != only_camera) continue;
      const CameraConfig& c = cfg.cameras[static_cast<std::size_t>(cam)];
      const Pose3 X_cam_tag = c.X_body_cam().inverse() * X_body_tag;
      const Vec3 to_camera = -X_cam_tag.translation().normalized();
      if (X_cam_tag.translation().z() <= 0.0 ||
          (-X_cam_tag.linear().col(2)).dot(to_camera) < std::cos(deg_to_rad(70.0)))
        continue;
      std::vector<Vec3> p_cam;
      for (const Vec3& q : corners) p_cam.push_back(X_cam_tag * q);
      const std::vector<Vec2> px = project_to_pixels(p_cam, c);
      TagDetection d;
      d.camera = cam;
      d.tag_id = ids[static_cast<std::size_t>(slot)];
      d.decision_margin = 80.0;
      bool inside = true;
      for (std::size_t i = 0; i < 4; ++i) {
        d.corners_px[i] = px[i];
        inside = inside && px[i].allFinite() && px[i].x() >= 0 && px[i].y() >= 0 &&
                 px[i].x() < c.width && px[i].y() < c.height;
      }
      if (!inside) continue;
      d.center_px = 0.25 * (d.corners_px[0] + d.corners_px[1] + d.corners_px[2] + d.corners_px[3]);
      CameraFrame* frame = nullptr;
      for (CameraFrame& f : frames) {
        if (f.camera == cam) frame = &f;
      }
      if (frame == nullptr) {
        frames.push_back(CameraFrame{cam, t_capture_s, false, {}, {}});
        frame = &frames.back();
      }
      frame->detections.push_back(d);
    }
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
                         t_capture, frames, 0, 0);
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

}  // namespace
}  // namespace canefollow
