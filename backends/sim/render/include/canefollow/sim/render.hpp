#pragma once
// Image-mode renderer of the simulator (spec/simulation.md, "Cameras and detections"): an
// 8-bit grey camera image of AprilTags (the library's own bitmaps) on a cluttered
// background, occluded by calves and trousers, with lens distortion, lighting, motion blur
// and noise, for the real detector to run on.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/geometry/geometry.hpp"

namespace canefollow::sim {

/// A tag in the world: its pose (tag frame of spec/system.md section 2), id and the edge of
/// its black square.
struct RenderTag {
  Pose3 X_world_tag = Pose3::Identity();
  int id = 0;
  double size_m = 0.04;
  // The tag's own motion blur: how far its image moves during the exposure (its motion and
  // the camera's), px of the camera image, and in which direction (0: along +u).
  double blur_px = 0.0;
  double blur_angle_rad = 0.0;
};

/// An opaque cylinder (a calf or a trouser leg): two points on its axis and its radius.
struct RenderCylinder {
  Vec3 p_world_a = Vec3::Zero();
  Vec3 p_world_b = Vec3::UnitZ();
  double radius_m = 0.05;
  std::uint8_t gray = 90;
};

struct RenderSettings {
  double lighting_gain = 1.0;  // multiplies the whole scene's brightness
  double noise_sigma = 2.0;    // additive Gaussian noise, grey levels
  // Motion blur of the static background (the camera's own motion): length of its linear
  // kernel, px (0: none), and its direction in the image (0: along +u). Tags carry their own
  // blur (RenderTag::blur_px); calves and trousers are drawn sharp.
  double motion_blur_px = 0.0;
  double motion_blur_angle_rad = 0.0;
  int clutter_shapes = 40;       // random background rectangles and ellipses
  std::uint8_t tag_black = 30;   // grey level of the tag's black cells (before lighting)
  std::uint8_t tag_white = 225;  // grey level of its white cells
};

/// Caches each tag's texture on first use: one Renderer per thread (e.g. one per camera).
class Renderer {
 public:
  /// Throws std::invalid_argument for an unknown family or a camera of non-positive size or
  /// focal length.
  Renderer(const CameraConfig& camera, const std::string& family = "tag36h11");

  /// Renders the camera's image (camera.width x camera.height, CV_8UC1). Primitives are
  /// drawn far to near (painter's order by the depth of their centres); a tag seen from
  /// behind is not drawn. All randomness (clutter, noise) comes from `rng`.
  cv::Mat render(const Pose3& X_cam_world, const std::vector<RenderTag>& tags,
                 const std::vector<RenderCylinder>& occluders, const RenderSettings& settings,
                 std::mt19937& rng) const;

  /// The tag's black-square corners in raw (distorted) pixels, in the detector's order and
  /// pixel convention: what a perfect detector would report.
  std::array<Vec2, 4> true_corners_px(const Pose3& X_cam_world, const RenderTag& tag) const;

  const CameraConfig& camera() const { return camera_; }

 private:
  struct TagTexture {
    int id = -1;
    cv::Mat texels;  // the bitmap upsampled kTexelsPerCell times, 0 or 255
  };
  const TagTexture& texture(int id) const;

  CameraConfig camera_;
  std::string family_;
  int width_at_border_ = 0;
  int total_width_ = 0;
  int family_size_ = 0;
  // The undistorted ("ideal") pinhole canvas covers every pixel the distorted image sees;
  // ideal pixel (x, y) of the camera's K is canvas pixel (x - origin_x, y - origin_y).
  double origin_x_ = 0.0;
  double origin_y_ = 0.0;
  cv::Size ideal_size_;
  bool distorted_ = false;
  cv::Mat map_x_;  // output pixel -> ideal canvas pixel (CV_32FC1), when distorted_
  cv::Mat map_y_;
  mutable std::vector<TagTexture> textures_;
};

}  // namespace canefollow::sim
