// Image-mode renderer of the simulator (spec/simulation.md, "Cameras and detections").
#include "canefollow/sim/render.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "canefollow/perception/detector.hpp"
#include "canefollow/perception/opencv_camera.hpp"
#include "canefollow/perception/pose.hpp"
#include "render_internal.hpp"

namespace canefollow::sim {
namespace {

using render_detail::apply_camera_effects;
using render_detail::line_kernel;
using render_detail::smeared_coverage;

constexpr int kSupersample = 2;     // the ideal canvas is drawn at this scale, then averaged
constexpr int kTexelsPerCell = 8;   // bitmap upsampling, so bilinear warps keep sharp edges
constexpr double kNearZ_m = 0.02;   // points closer than this to the camera plane are culled
constexpr int kCircleSamples = 24;  // per end circle of a cylinder's silhouette

struct Primitive {
  double depth_m = 0.0;
  int tag_index = -1;       // >= 0: a tag
  int cylinder_index = -1;  // >= 0: a cylinder
};

// Ideal (undistorted pinhole) pixel of a camera-frame point.
cv::Point2d pinhole(const CameraConfig& c, const Vec3& p) {
  return {c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy};
}

}  // namespace

Renderer::Renderer(const CameraConfig& camera, const std::string& family)
    : camera_(camera), family_(family) {
  if (camera.width <= 0 || camera.height <= 0) {
    throw std::invalid_argument(fmt::format("camera '{}': size {}x{} must be positive", camera.name,
                                            camera.width, camera.height));
  }
  if (!(camera.fx > 0.0 && camera.fy > 0.0)) {
    throw std::invalid_argument(fmt::format("camera '{}': fx = {}, fy = {} must be positive",
                                            camera.name, camera.fx, camera.fy));
  }
  const TagBitmap probe = tag_bitmap(family, 0);  // throws for an unknown family
  width_at_border_ = probe.width_at_border;
  total_width_ = probe.total_width;
  family_size_ = tag_family_size(family);

  distorted_ = std::any_of(camera.distortion.begin(), camera.distortion.end(),
                           [](double k) { return k != 0.0; });
  double min_x = 0.0;
  double min_y = 0.0;
  double max_x = camera.width - 1.0;
  double max_y = camera.height - 1.0;
  if (distorted_) {
    // For every output (distorted) pixel, where it looks in the ideal pinhole image.
    std::vector<cv::Point2f> raw;
    raw.reserve(static_cast<size_t>(camera.width) * static_cast<size_t>(camera.height));
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u)
        raw.emplace_back(static_cast<float>(u), static_cast<float>(v));
    }
    std::vector<cv::Point2f> ideal;
    const cv::Mat k = camera_matrix(camera);
    cv::undistortPoints(
        raw, ideal, k, distortion_coeffs(camera), cv::noArray(), k,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-10));
    for (const cv::Point2f& p : ideal) {
      min_x = std::min(min_x, static_cast<double>(p.x));
      min_y = std::min(min_y, static_cast<double>(p.y));
      max_x = std::max(max_x, static_cast<double>(p.x));
      max_y = std::max(max_y, static_cast<double>(p.y));
    }
    origin_x_ = std::floor(min_x) - 2.0;
    origin_y_ = std::floor(min_y) - 2.0;
    cv::Mat map_x(camera.height, camera.width, CV_32FC1);
    cv::Mat map_y(camera.height, camera.width, CV_32FC1);
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        const cv::Point2f& p = ideal[static_cast<size_t>(v * camera.width + u)];
        map_x.at<float>(v, u) = static_cast<float>(p.x - origin_x_);
        map_y.at<float>(v, u) = static_cast<float>(p.y - origin_y_);
      }
    }
    cv::convertMaps(map_x, map_y, map_xy_, map_frac_, CV_16SC2);
  }
  ideal_size_ = cv::Size(static_cast<int>(std::ceil(max_x - origin_x_)) + 3,
                         static_cast<int>(std::ceil(max_y - origin_y_)) + 3);
  // Lens blur and vignetting grow with the image radius about the principal point, 1 at the
  // farthest corner.
  double corner2 = 0.0;
  for (const double u : {0.0, camera.width - 1.0}) {
    for (const double v : {0.0, camera.height - 1.0}) {
      corner2 =
          std::max(corner2, (u - camera.cx) * (u - camera.cx) + (v - camera.cy) * (v - camera.cy));
    }
  }
  radius2_.create(camera.height, camera.width, CV_32FC1);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const double r2 = (u - camera.cx) * (u - camera.cx) + (v - camera.cy) * (v - camera.cy);
      radius2_.at<float>(v, u) = static_cast<float>(std::min(1.0, r2 / std::max(corner2, 1.0)));
    }
  }
}

const Renderer::TagTexture& Renderer::texture(int id) const {
  for (const TagTexture& t : textures_) {
    if (t.id == id) return t;
  }
  const TagBitmap b = tag_bitmap(family_, id);
  TagTexture t;
  t.id = id;
  cv::resize(b.cells, t.texels,
             cv::Size(b.total_width * kTexelsPerCell, b.total_width * kTexelsPerCell), 0, 0,
             cv::INTER_NEAREST);
  textures_.push_back(std::move(t));
  return textures_.back();
}

std::array<Vec2, 4> Renderer::true_corners_px(const Pose3& X_cam_world,
                                              const RenderTag& tag) const {
  std::vector<Vec3> p_cam;
  for (const Vec3& p : tag_object_corners(tag.size_m)) {
    p_cam.push_back(X_cam_world * tag.X_world_tag * p);
  }
  const std::vector<Vec2> px = project_to_pixels(p_cam, camera_);
  return {px[0], px[1], px[2], px[3]};
}

cv::Mat Renderer::render(const Pose3& X_cam_world, const std::vector<RenderTag>& tags,
                         const std::vector<RenderCylinder>& occluders,
                         const RenderSettings& settings, std::mt19937& rng,
                         std::mt19937* effects_rng) const {
  const CameraEffects& fx = settings.effects;
  if (fx.full_well_e > 0.0 && effects_rng == nullptr) {
    throw std::invalid_argument("Renderer::render: sensor noise effects need an effects_rng");
  }
  const double s = kSupersample;
  // Ideal pixel -> supersampled canvas pixel (pixel centres at integers at both scales).
  const auto to_canvas = [&](const cv::Point2d& ideal) {
    return cv::Point2d(s * (ideal.x - origin_x_) + 0.5 * (s - 1.0),
                       s * (ideal.y - origin_y_) + 0.5 * (s - 1.0));
  };
  const cv::Size big(ideal_size_.width * kSupersample, ideal_size_.height * kSupersample);
  cv::Mat canvas(big, CV_8UC1);

  // Background: a vertical gradient and random clutter.
  std::uniform_int_distribution<int> level(40, 220);
  const double top = level(rng);
  const double bottom = level(rng);
  for (int r = 0; r < big.height; ++r) {
    const double a = static_cast<double>(r) / std::max(1, big.height - 1);
    // (memset: Mat::setTo replicates the value byte by byte into a buffer per call, which
    // took a quarter of an image-mode trial's time; the same saturated grey level.)
    std::memset(canvas.ptr(r), cv::saturate_cast<uint8_t>((1.0 - a) * top + a * bottom),
                static_cast<size_t>(big.width));
  }
  std::uniform_real_distribution<double> ux(0.0, big.width);
  std::uniform_real_distribution<double> uy(0.0, big.height);
  std::uniform_real_distribution<double> extent(0.02, 0.25);
  std::uniform_real_distribution<double> angle(0.0, 360.0);
  for (int i = 0; i < settings.clutter_shapes; ++i) {
    const cv::Point2d c(ux(rng), uy(rng));
    const cv::Size2d sz(extent(rng) * big.width, extent(rng) * big.height);
    const int g = level(rng);
    const double rot = angle(rng);
    if (i % 2 == 0) {
      const cv::RotatedRect rr(
          cv::Point2f(static_cast<float>(c.x), static_cast<float>(c.y)),
          cv::Size2f(static_cast<float>(sz.width), static_cast<float>(sz.height)),
          static_cast<float>(rot));
      cv::Point2f pts[4];
      rr.points(pts);
      std::vector<cv::Point> poly;
      for (const cv::Point2f& p : pts) poly.emplace_back(cvRound(p.x), cvRound(p.y));
      cv::fillConvexPoly(canvas, poly, cv::Scalar::all(g), cv::LINE_AA);
    } else {
      cv::ellipse(canvas, cv::Point(cvRound(c.x), cvRound(c.y)),
                  cv::Size(cvRound(0.5 * sz.width), cvRound(0.5 * sz.height)), rot, 0.0, 360.0,
                  cv::Scalar::all(g), cv::FILLED, cv::LINE_AA);
    }
  }

  // The background is static in the world: it is blurred by the camera's own motion.
  if (settings.motion_blur_px > 1.0) {
    cv::filter2D(
        canvas, canvas, -1,
        line_kernel(settings.motion_blur_px * kSupersample, settings.motion_blur_angle_rad),
        cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
  }

  // Scene primitives, far to near.
  std::vector<Primitive> prims;
  for (size_t i = 0; i < tags.size(); ++i) {
    const Pose3 X_cam_tag = X_cam_world * tags[i].X_world_tag;
    const Vec3 t = X_cam_tag.translation();
    if (t.z() <= kNearZ_m) continue;
    if (X_cam_tag.linear().col(2).dot(t) <= 0.0) continue;  // seen from behind
    prims.push_back({t.z(), static_cast<int>(i), -1});
  }
  for (size_t i = 0; i < occluders.size(); ++i) {
    const Vec3 a = X_cam_world * occluders[i].p_world_a;
    const Vec3 b = X_cam_world * occluders[i].p_world_b;
    prims.push_back({0.5 * (a.z() + b.z()), -1, static_cast<int>(i)});
  }
  std::sort(prims.begin(), prims.end(),
            [](const Primitive& p, const Primitive& q) { return p.depth_m > q.depth_m; });

  // Scene brightness is applied at the end; tag grey levels map 0 -> black, 255 -> white.
  cv::Mat lut(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) {
    const double a = i / 255.0;
    lut.at<uint8_t>(0, i) =
        cv::saturate_cast<uint8_t>((1.0 - a) * settings.tag_black + a * settings.tag_white);
  }
  const double cell_m_per_size = 1.0 / width_at_border_;
  for (const Primitive& prim : prims) {
    if (prim.tag_index >= 0) {
      const RenderTag& tag = tags[static_cast<size_t>(prim.tag_index)];
      if (tag.id < 0 || tag.id >= family_size_) continue;
      const Pose3 X_cam_tag = X_cam_world * tag.X_world_tag;
      // Outer corners of the whole bitmap (white border included) in the tag frame, and the
      // matching texel coordinates (pixel centres at integers: edges at -0.5, n - 0.5).
      const double half = 0.5 * tag.size_m * total_width_ * cell_m_per_size;
      const double n_tex = total_width_ * kTexelsPerCell;
      const std::array<Vec3, 4> outer{Vec3(-half, -half, 0), Vec3(half, -half, 0),
                                      Vec3(half, half, 0), Vec3(-half, half, 0)};
      const std::array<cv::Point2f, 4> tex{
          cv::Point2f(-0.5f, -0.5f), cv::Point2f(static_cast<float>(n_tex - 0.5), -0.5f),
          cv::Point2f(static_cast<float>(n_tex - 0.5), static_cast<float>(n_tex - 0.5)),
          cv::Point2f(-0.5f, static_cast<float>(n_tex - 0.5))};
      std::array<cv::Point2d, 4> dst;
      bool ok = true;
      for (size_t k = 0; k < 4; ++k) {
        const Vec3 p = X_cam_tag * outer[k];
        if (p.z() <= kNearZ_m) ok = false;
        if (ok) dst[k] = to_canvas(pinhole(camera_, p));
      }
      if (!ok) continue;
      double x0 = dst[0].x, x1 = dst[0].x, y0 = dst[0].y, y1 = dst[0].y;
      for (const cv::Point2d& p : dst) {
        x0 = std::min(x0, p.x);
        x1 = std::max(x1, p.x);
        y0 = std::min(y0, p.y);
        y1 = std::max(y1, p.y);
      }
      // The tag's own blur, in canvas pixels; the box grows by half of it on every side.
      const double blur_canvas = tag.blur_px > 0.5 ? tag.blur_px * kSupersample : 0.0;
      const int pad = 1 + static_cast<int>(std::ceil(0.5 * blur_canvas));
      const cv::Rect box = cv::Rect(cv::Point(static_cast<int>(std::floor(x0)) - pad,
                                              static_cast<int>(std::floor(y0)) - pad),
                                    cv::Point(static_cast<int>(std::ceil(x1)) + pad + 1,
                                              static_cast<int>(std::ceil(y1)) + pad + 1)) &
                           cv::Rect(0, 0, big.width, big.height);
      if (box.empty()) continue;
      std::array<cv::Point2f, 4> dst_roi;
      for (size_t k = 0; k < 4; ++k) {
        dst_roi[k] =
            cv::Point2f(static_cast<float>(dst[k].x - box.x), static_cast<float>(dst[k].y - box.y));
      }
      const cv::Mat h = cv::getPerspectiveTransform(tex.data(), dst_roi.data());
      cv::Mat lit;
      cv::LUT(texture(tag.id).texels, lut, lit);
      cv::Mat roi = canvas(box);
      if (blur_canvas <= 0.0) {
        cv::warpPerspective(lit, roi, h, roi.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
      } else {
        // Blurred by its own motion: the tag warped onto black (premultiplied by its
        // coverage) and its coverage are smeared by the same kernel, then composited over
        // what is behind it.
        cv::Mat color, cover;
        cv::warpPerspective(lit, color, h, roi.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                            cv::Scalar::all(0));
        cv::warpPerspective(cv::Mat(lit.size(), CV_8UC1, cv::Scalar::all(255)), cover, h,
                            roi.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
        const cv::Mat kernel = line_kernel(blur_canvas, tag.blur_angle_rad);
        cv::Mat color_f, cover_f, behind_f;
        color.convertTo(color_f, CV_32F);
        cover.convertTo(cover_f, CV_32F, 1.0 / 255.0);
        cv::filter2D(color_f, color_f, -1, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
        cv::filter2D(cover_f, cover_f, -1, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
        roi.convertTo(behind_f, CV_32F);
        cv::Mat out_f = behind_f.mul(1.0 - cover_f) + color_f;
        out_f.convertTo(roi, CV_8U);
      }
    } else {
      const RenderCylinder& cyl = occluders[static_cast<size_t>(prim.cylinder_index)];
      const Vec3 a = X_cam_world * cyl.p_world_a;
      const Vec3 b = X_cam_world * cyl.p_world_b;
      const Vec3 axis = (b - a).normalized();
      // The cylinder is the convex hull of its end circles, so its silhouette is the convex
      // hull of their projections.
      const Vec3 u = axis.unitOrthogonal();
      const Vec3 w = axis.cross(u);
      std::vector<cv::Point> pts;
      for (const Vec3& end : {a, b}) {
        for (int k = 0; k < kCircleSamples; ++k) {
          const double phi = 2.0 * M_PI * k / kCircleSamples;
          const Vec3 p = end + cyl.radius_m * (std::cos(phi) * u + std::sin(phi) * w);
          if (p.z() <= kNearZ_m) continue;
          const cv::Point2d c = to_canvas(pinhole(camera_, p));
          pts.emplace_back(cvRound(c.x), cvRound(c.y));
        }
      }
      if (pts.size() < 3) continue;
      std::vector<cv::Point> hull;
      cv::convexHull(pts, hull);
      const double blur_canvas = cyl.blur_px > 0.5 ? cyl.blur_px * kSupersample : 0.0;
      if (blur_canvas <= 0.0) {
        cv::fillConvexPoly(canvas, hull, cv::Scalar::all(cyl.gray), cv::LINE_AA);
        continue;
      }
      // Blurred by its own motion, as a tag: its coverage smeared by the kernel, then
      // composited over what is behind it.
      const int pad = 1 + static_cast<int>(std::ceil(0.5 * blur_canvas));
      const cv::Rect hull_box = cv::boundingRect(hull);
      const cv::Rect box = cv::Rect(hull_box.x - pad, hull_box.y - pad, hull_box.width + 2 * pad,
                                    hull_box.height + 2 * pad) &
                           cv::Rect(0, 0, big.width, big.height);
      if (box.empty()) continue;
      cv::Mat cover_f, behind_f;
      smeared_coverage(hull, box, blur_canvas, cyl.blur_angle_rad)
          .convertTo(cover_f, CV_32F, 1.0 / 255.0);
      cv::Mat roi = canvas(box);
      roi.convertTo(behind_f, CV_32F);
      cv::Mat out_f = behind_f.mul(1.0 - cover_f) + cover_f * static_cast<double>(cyl.gray);
      out_f.convertTo(roi, CV_8U);
    }
  }

  // Average down to the ideal image, then distort by resampling.
  cv::Mat ideal;
  cv::resize(canvas, ideal, ideal_size_, 0, 0, cv::INTER_AREA);
  cv::Mat image;
  if (distorted_) {
    cv::remap(ideal, image, map_xy_, map_frac_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  } else {
    const cv::Rect view(static_cast<int>(-origin_x_), static_cast<int>(-origin_y_), camera_.width,
                        camera_.height);
    image = ideal(view);
  }
  return apply_camera_effects(image, settings, radius2_, rng, effects_rng);
}

}  // namespace canefollow::sim
