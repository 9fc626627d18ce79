#pragma once
// Image-mode renderer of the simulator (spec/simulation.md, "Cameras and detections"): an
// 8-bit grey camera image of AprilTags (the library's own bitmaps) on a cluttered
// background, occluded by calves and trousers, with lens distortion, lighting, motion blur
// and noise, for the real detector to run on; optionally with a real camera's lens blur,
// vignetting, signal-dependent noise and MJPEG compression (CameraEffects).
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
  // Its own motion blur, as RenderTag's (0: drawn sharp).
  double blur_px = 0.0;
  double blur_angle_rad = 0.0;
};

/// What a real camera adds to the ideal render (WorldRealism::image_effects), in the order
/// applied: lens blur, vignetting, exposure gain (RenderSettings::lighting_gain), sensor noise
/// that depends on the signal, 8-bit quantisation, MJPEG compression. The defaults are all
/// off: the ideal render. Sources of the magnitudes: docs/simulation-parameters.md.
struct CameraEffects {
  // Lens blur: a Gaussian point spread function of this sigma, px of the output image, on
  // the optical axis, growing with the squared normalised image radius to the corner value.
  double lens_blur_sigma_px = 0.0;
  double lens_blur_corner_sigma_px = 0.0;
  // Vignetting: relative illumination at the image corner (1: none), falling with the squared
  // normalised image radius from 1 at the principal point.
  double vignetting_corner = 1.0;
  // Sensor noise of the photon transfer model (EMVA 1288): variance in grey levels^2 of
  // (k read_noise_e)^2 + k signal_grey, k = analog_gain 255 / full_well_e grey levels per
  // electron; replaces RenderSettings::noise_sigma when full_well_e > 0.
  double full_well_e = 0.0;
  double read_noise_e = 0.0;
  double analog_gain = 1.0;
  // MJPEG: the frame JPEG-compressed at this quality (1-100) and decoded (0: none).
  int jpeg_quality = 0;

  /// Grey levels per electron.
  double grey_per_electron() const {
    return full_well_e > 0.0 ? analog_gain * 255.0 / full_well_e : 0.0;
  }
  /// The noise's standard deviation at `signal_grey`, grey levels.
  double noise_sigma_grey(double signal_grey) const;
};

struct RenderSettings {
  double lighting_gain = 1.0;  // multiplies the whole scene's brightness
  double noise_sigma = 2.0;    // additive Gaussian noise, grey levels
  // Motion blur of the static background (the camera's own motion): length of its linear
  // kernel, px (0: none), and its direction in the image (0: along +u). Tags carry their own
  // blur (RenderTag::blur_px), and so do calves and trousers (RenderCylinder::blur_px).
  double motion_blur_px = 0.0;
  double motion_blur_angle_rad = 0.0;
  int clutter_shapes = 40;       // random background rectangles and ellipses
  std::uint8_t tag_black = 30;   // grey level of the tag's black cells (before lighting)
  std::uint8_t tag_white = 225;  // grey level of its white cells
  CameraEffects effects;         // all off: the ideal render
};

/// Caches each tag's texture on first use: one Renderer per thread (e.g. one per camera).
class Renderer {
 public:
  /// Throws std::invalid_argument for an unknown family or a camera of non-positive size or
  /// focal length.
  Renderer(const CameraConfig& camera, const std::string& family = "tag36h11");

  /// Renders the camera's image (camera.width x camera.height, CV_8UC1). Primitives are
  /// drawn far to near (painter's order by the depth of their centres); a tag seen from
  /// behind is not drawn. The scene's randomness (clutter, the ideal noise) comes from `rng`;
  /// the sensor noise of `settings.effects` from `effects_rng` (required then), which leaves
  /// `rng`'s sequence the same with the effects on or off.
  cv::Mat render(const Pose3& X_cam_world, const std::vector<RenderTag>& tags,
                 const std::vector<RenderCylinder>& occluders, const RenderSettings& settings,
                 std::mt19937& rng, std::mt19937* effects_rng = nullptr) const;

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
  // Output pixel -> ideal canvas pixel, when distorted_: the fixed-point form of the float
  // maps (cv::convertMaps, CV_16SC2 and CV_16UC1), which remap's bilinear path computes from
  // float maps on every call anyway, so the image is the same.
  cv::Mat map_xy_;
  cv::Mat map_frac_;
  cv::Mat radius2_;  // squared image radius over that of the corner, per output pixel (CV_32F)
  mutable std::vector<TagTexture> textures_;
};

}  // namespace canefollow::sim
