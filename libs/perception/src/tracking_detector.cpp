// Tracking detection: windows around the predicted legs, full searches in turn.
#include "canefollow/perception/tracking_detector.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "canefollow/perception/pose.hpp"

namespace canefollow {
namespace {

// Beyond the image's own largest undistorted radius by this factor a projected point counts
// as outside the view: the polynomial lens model can fold far points back into the image
// (the bench's lens, k1 = -0.28, folds at 2.1 against the image corner's 1.0).
constexpr double kNormalizedRadiusMargin = 1.2;

// Points on each rim of a leg's cylinder (1 - cos(pi / 8): the box is 8 % short of the
// cylinder's at worst, along a diagonal).
constexpr int kRimPoints = 8;

cv::Rect clamp_to_image(const cv::Rect& r, int width, int height) {
  return r & cv::Rect(0, 0, width, height);
}

}  // namespace

void check_tracking_settings(const TrackingSettings& s) {
  if (!(s.full_search_hz >= 0.01 && s.full_search_hz <= 1000.0)) {
    throw std::invalid_argument(
        fmt::format("detector.full_search_hz = {} is out of range; allowed: [0.01, 1000] Hz",
                    s.full_search_hz));
  }
  if (s.window_px < 32 || s.window_px > 4096) {
    throw std::invalid_argument(
        fmt::format("detector.window_px = {} is out of range; allowed: 32..4096", s.window_px));
  }
  if (!(s.lost_after_s >= 0.0 && s.lost_after_s <= 10.0)) {
    throw std::invalid_argument(fmt::format(
        "tracking lost_after_s = {} is out of range; allowed: [0, 10] s", s.lost_after_s));
  }
}

DetectorConfig window_detector_config(const DetectorConfig& config) {
  DetectorConfig c = config;
  c.decimate = 1.0;
  return c;
}

TrackingPlanner::TrackingPlanner(std::span<const CameraConfig> cameras,
                                 const TrackingSettings& settings)
    : settings_(settings) {
  check_tracking_settings(settings);
  for (const CameraConfig& c : cameras) {
    CameraModel m;
    m.config = c;
    m.X_cam_body = c.X_body_cam().inverse();
    const double w = c.width - 1.0;
    const double h = c.height - 1.0;
    double r_max = 0.0;
    for (const Vec2& n :
         undistort_to_normalized({Vec2(0, 0), Vec2(w, 0), Vec2(0, h), Vec2(w, h), Vec2(0.5 * w, 0),
                                  Vec2(0, 0.5 * h), Vec2(w, 0.5 * h), Vec2(0.5 * w, h)},
                                 c)) {
      if (n.allFinite()) r_max = std::max(r_max, n.norm());
    }
    m.max_normalized_radius = kNormalizedRadiusMargin * r_max;
    cameras_.push_back(m);
  }
  t_last_full_s_.assign(cameras_.size(), -std::numeric_limits<double>::infinity());
  plans_.assign(cameras_.size(), CameraDetectionPlan{});
  full_used_.assign(cameras_.size(), false);
}

void TrackingPlanner::reset() {
  std::fill(t_last_full_s_.begin(), t_last_full_s_.end(), -std::numeric_limits<double>::infinity());
  std::fill(full_used_.begin(), full_used_.end(), false);
  full_searches_ = 0;
}

bool TrackingPlanner::any_lost(double t_s, std::span<const LegTarget> legs) const {
  for (const LegTarget& leg : legs) {
    if (!(t_s - leg.t_seen_s <= settings_.lost_after_s)) return true;
  }
  return false;
}

CameraDetectionPlan TrackingPlanner::windows_for(int camera,
                                                 std::span<const LegTarget> legs) const {
  CameraDetectionPlan plan;
  if (camera < 0 || static_cast<std::size_t>(camera) >= cameras_.size()) return plan;
  const CameraModel& m = cameras_[static_cast<std::size_t>(camera)];
  const int width = m.config.width;
  const int height = m.config.height;
  std::array<cv::Rect, kMaxWindowsPerCamera> found{};
  int n = 0;
  for (const LegTarget& leg : legs) {
    if (n >= kMaxWindowsPerCamera) break;
    if (!leg.p_body_m.allFinite() || !(leg.radius_m > 0.0) || !(leg.half_height_m >= 0.0)) continue;
    // The cylinder's rims at kRimPoints points each, in the camera frame: their projections'
    // bounding box holds the cylinder's to within 1 - cos(pi / kRimPoints) of its radius
    // (the margin in radius_m covers it).
    std::vector<Vec3> p_cam;
    p_cam.reserve(2 * kRimPoints);
    for (int k = 0; k < 2 * kRimPoints; ++k) {
      const double a = 2.0 * M_PI * (k % kRimPoints) / kRimPoints;
      const Vec3 d(leg.radius_m * std::cos(a), leg.radius_m * std::sin(a),
                   k < kRimPoints ? leg.half_height_m : -leg.half_height_m);
      const Vec3 p = m.X_cam_body * (leg.p_body_m + d);
      // Behind the camera, or beyond the view where the lens model folds: not projected.
      if (p.z() > 0.0 && std::hypot(p.x() / p.z(), p.y() / p.z()) <= m.max_normalized_radius) {
        p_cam.push_back(p);
      }
    }
    if (p_cam.empty()) continue;
    double x0 = std::numeric_limits<double>::infinity();
    double y0 = x0;
    double x1 = -x0;
    double y1 = -x0;
    for (const Vec2& px : project_to_pixels(p_cam, m.config)) {
      if (!px.allFinite()) continue;
      x0 = std::min(x0, px.x());
      y0 = std::min(y0, px.y());
      x1 = std::max(x1, px.x());
      y1 = std::max(y1, px.y());
    }
    if (!(x1 >= x0 && y1 >= y0)) continue;
    // At least window_px on each side, about the box's centre.
    const double half = 0.5 * settings_.window_px;
    const double cx = 0.5 * (x0 + x1);
    const double cy = 0.5 * (y0 + y1);
    x0 = std::min(x0, cx - half);
    x1 = std::max(x1, cx + half);
    y0 = std::min(y0, cy - half);
    y1 = std::max(y1, cy + half);
    // Bounded before the integer conversion (a leg at the camera's plane projects far out).
    const auto bound = [](double v, int hi) { return std::clamp(v, -1.0, hi + 1.0); };
    const int ix0 =
        static_cast<int>(std::floor(bound(x0, width))) / kWindowAlignPx * kWindowAlignPx;
    const int iy0 =
        static_cast<int>(std::floor(bound(y0, height))) / kWindowAlignPx * kWindowAlignPx;
    const int ix1 = static_cast<int>(std::ceil(bound(x1, width))) + 1;
    const int iy1 = static_cast<int>(std::ceil(bound(y1, height))) + 1;
    const cv::Rect r = clamp_to_image(cv::Rect(ix0, iy0, ix1 - ix0, iy1 - iy0), width, height);
    if (r.width < min_image_px(1.0) || r.height < min_image_px(1.0)) continue;
    found[static_cast<std::size_t>(n++)] = r;
  }
  // Overlapping windows become their bounding box (a tag across both is then searched whole).
  if (n == 2 && (found[0] & found[1]).area() > 0) {
    found[0] = found[0] | found[1];
    n = 1;
  }
  plan.n_windows = n;
  plan.windows = found;
  return plan;
}

void TrackingPlanner::begin_tick(double t_s, std::span<const LegTarget> legs,
                                 std::span<const int> frame_cameras) {
  const bool lost = any_lost(t_s, legs);
  const double period_s = 1.0 / settings_.full_search_hz;
  int chosen = -1;
  double chosen_age_s = -1.0;
  for (const int c : frame_cameras) {
    if (c < 0 || static_cast<std::size_t>(c) >= cameras_.size()) continue;
    const double age_s = t_s - t_last_full_s_[static_cast<std::size_t>(c)];
    if (!lost && age_s < period_s) continue;
    if (age_s > chosen_age_s || (age_s == chosen_age_s && c < chosen)) {
      chosen = c;
      chosen_age_s = age_s;
    }
  }
  for (std::size_t c = 0; c < cameras_.size(); ++c) {
    plans_[c] = windows_for(static_cast<int>(c), legs);
    plans_[c].full = static_cast<int>(c) == chosen;
    full_used_[c] = false;
  }
  if (chosen >= 0) {
    t_last_full_s_[static_cast<std::size_t>(chosen)] = t_s;
    ++full_searches_;
  }
}

CameraDetectionPlan TrackingPlanner::frame_plan(int camera) {
  if (camera < 0 || static_cast<std::size_t>(camera) >= cameras_.size()) {
    CameraDetectionPlan full;
    full.full = true;
    return full;
  }
  const auto c = static_cast<std::size_t>(camera);
  CameraDetectionPlan p = plans_[c];
  if (p.full && full_used_[c]) p.full = false;
  if (p.full) full_used_[c] = true;
  return p;
}

int detect_planned(const cv::Mat& gray8, int camera, const CameraDetectionPlan& plan,
                   Detector& full, Detector& window_detector, std::vector<TagDetection>& out) {
  const std::size_t n_before = out.size();
  if (plan.full) {
    for (const TagDetection& d : full.detect(gray8, camera)) out.push_back(d);
    return static_cast<int>(out.size() - n_before);
  }
  const cv::Rect image(0, 0, gray8.cols, gray8.rows);
  for (int w = 0; w < plan.n_windows; ++w) {
    const cv::Rect r = plan.windows[static_cast<std::size_t>(w)] & image;
    if (r.area() <= 0) continue;
    const Vec2 offset(r.x, r.y);
    for (TagDetection d : window_detector.detect(gray8(r), camera)) {
      for (Vec2& c : d.corners_px) c += offset;
      d.center_px += offset;
      out.push_back(d);
    }
  }
  return static_cast<int>(out.size() - n_before);
}

}  // namespace canefollow
