#pragma once
// The renderer's image operations (render.cpp draws the scene with them): motion blur
// (render_motion_blur.cpp) and the real camera's effects on the ideal image
// (render_camera_effects.cpp).
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "canefollow/sim/render.hpp"

namespace canefollow::sim::render_detail {

// A normalised linear motion-blur kernel of `length_px` along `angle_rad` (an odd square).
cv::Mat line_kernel(double length_px, double angle_rad);

// The coverage (0-255) over canvas rectangle `box` of the convex polygon `hull` (canvas
// pixels) smeared by `length_px` along `angle_rad`: drawn in a frame whose x runs along the
// motion, box-filtered along x (linear motion blur, cost independent of its length), and
// resampled back. The rotated frame holds the box and half the smear on every side, so the
// polygon beyond the box (or the canvas) still smears into it.
cv::Mat smeared_coverage(const std::vector<cv::Point>& hull, const cv::Rect& box, double length_px,
                         double angle_rad);

// The camera's image from the ideal one (8-bit, the output size): the lens blur, vignetting
// and exposure gain (RenderSettings::lighting_gain), the sensor noise (CameraEffects' photon
// transfer model from `effects_rng`, else RenderSettings::noise_sigma from `rng`), 8-bit
// quantisation and MJPEG compression. Draws the ideal noise's seed from `rng` either way.
cv::Mat apply_camera_effects(const cv::Mat& image, const RenderSettings& settings,
                             const cv::Mat& radius2, std::mt19937& rng, std::mt19937* effects_rng);

}  // namespace canefollow::sim::render_detail
