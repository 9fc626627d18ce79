#pragma once
// Synthetic detections for tests: a leg at a known body-frame pose, its two tags placed with
// the inverse of eqs. 3-4, their corners projected with the cameras of `cfg` (intrinsics and
// distortion) via project_to_pixels. Shared by the fusion tests and the loop's test.
#include <array>
#include <cmath>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/fusion/tag_to_leg.hpp"
#include "canefollow/perception/pose.hpp"
#include "canefollow/perception/types.hpp"

namespace canefollow::test {

// A tag is seen when it is in front of the camera, faces it within kMaxViewDeg, and all its
// corners land inside the image.
inline constexpr double kMaxViewDeg = 70.0;

/// The detections of the leg's tags (both slots) in every camera of `cfg` that sees them,
/// slot by slot and camera by camera. `corner_noise()` returns a corner's pixel noise; it is
/// called for the four corners of every tag that faces a camera.
template <class CornerNoise>
std::vector<TagDetection> synthetic_leg_detections(const Config& cfg, Leg leg,
                                                   const Pose3& X_body_leg,
                                                   CornerNoise&& corner_noise) {
  std::vector<TagDetection> out;
  const std::vector<int>& ids = leg == Leg::kLeft ? cfg.tags.left_ids : cfg.tags.right_ids;
  const std::array<Vec3, 4> corners = tag_object_corners(cfg.tags.size_m);
  for (int slot = 0; slot < 2; ++slot) {
    const Pose3 X_body_tag =
        X_body_leg * X_tag_leg(slot == 0 ? TagSlot::kFirst : TagSlot::kSecond,
                               cfg.side == Side::kLeft, cfg.person.calf_radius_m,
                               cfg.attachment.l_t_m, cfg.attachment.d_t_m)
                         .inverse();
    for (int cam = 0; cam < static_cast<int>(cfg.cameras.size()); ++cam) {
      const CameraConfig& c = cfg.cameras[static_cast<std::size_t>(cam)];
      const Pose3 X_cam_tag = c.X_body_cam().inverse() * X_body_tag;
      const Vec3 to_camera = -X_cam_tag.translation().normalized();
      const Vec3 outward = -X_cam_tag.linear().col(2);
      if (X_cam_tag.translation().z() <= 0.0 ||
          outward.dot(to_camera) < std::cos(deg_to_rad(kMaxViewDeg)))
        continue;
      std::vector<Vec3> p_cam;
      for (const Vec3& q : corners) p_cam.push_back(X_cam_tag * q);
      const std::vector<Vec2> px = project_to_pixels(p_cam, c);
      bool inside = true;
      TagDetection d;
      d.camera = cam;
      d.tag_id = ids[static_cast<std::size_t>(slot)];
      d.decision_margin = 80.0;
      for (std::size_t i = 0; i < 4; ++i) {
        const Vec2 p = px[i] + corner_noise();
        inside = inside && p.allFinite() && p.x() >= 0 && p.y() >= 0 && p.x() < c.width &&
                 p.y() < c.height;
        d.corners_px[i] = p;
      }
      if (!inside) continue;
      d.center_px = 0.25 * (d.corners_px[0] + d.corners_px[1] + d.corners_px[2] + d.corners_px[3]);
      out.push_back(d);
    }
  }
  return out;
}

/// The same without noise.
inline std::vector<TagDetection> synthetic_leg_detections(const Config& cfg, Leg leg,
                                                          const Pose3& X_body_leg) {
  return synthetic_leg_detections(cfg, leg, X_body_leg, [] { return Vec2(Vec2::Zero()); });
}

}  // namespace canefollow::test
