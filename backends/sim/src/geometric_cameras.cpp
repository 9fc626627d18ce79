#include "canefollow/sim/geometric_cameras.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "canefollow/perception/pose.hpp"
#include "tag_quad.hpp"

namespace canefollow::sim {

namespace {

using camera_detail::diagonal_intersection;

// Closest distance between segments p1-q1 and p2-q2 with the parameter on the first
// restricted to [0, s_max] (Ericson, Real-Time Collision Detection, 2005, section 5.1.9).
double segment_distance(const Vec3& p1, const Vec3& q1, double s_max, const Vec3& p2,
                        const Vec3& q2) {
  const Vec3 d1 = q1 - p1;
  const Vec3 d2 = q2 - p2;
  const Vec3 r = p1 - p2;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  double s = 0.0;
  double t = 0.0;
  const double c = d1.dot(r);
  const double b = d1.dot(d2);
  const double denom = a * e - b * b;
  s = denom > 1e-15 ? std::clamp((b * f - c * e) / denom, 0.0, s_max) : 0.0;
  t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, s_max);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, s_max);
  }
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

// The outlier generator's seed: the cameras' seed XOR a constant ("outliers" in ASCII), both
// halves of the 64 bits folded in.
constexpr std::uint64_t kOutlierSeedXor = 0x6f75746c69657273ull;

std::mt19937 outlier_generator(std::uint64_t seed) {
  const std::uint64_t s = seed ^ kOutlierSeedXor;
  std::seed_seq seq{static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(s >> 32)};
  return std::mt19937(seq);
}

}  // namespace

const char* to_string(OutlierKind kind) {
  switch (kind) {
    case OutlierKind::kOccludedCorner:
      return "occluded_corner";
    case OutlierKind::kWrongLeg:
      return "wrong_leg";
    case OutlierKind::kPulledCorner:
      return "pulled_corner";
  }
  return "?";
}

CameraSensingParameters with_outliers(CameraSensingParameters params, bool enabled) {
  params.outliers.enabled = enabled;
  return params;
}

void SceneHistory::push(const SceneSnapshot& s) {
  ring_[head_] = s;
  head_ = (head_ + 1) % ring_.size();
  size_ = std::min(size_ + 1, ring_.size());
}

const SceneSnapshot& SceneHistory::at_or_before(double t_s) const {
  const std::size_t n = ring_.size();
  // Newest first.
  for (std::size_t k = 1; k <= size_; ++k) {
    const SceneSnapshot& s = ring_[(head_ + n - k) % n];
    if (s.t_s <= t_s + 1e-9) return s;
  }
  return ring_[(head_ + n - size_) % n];
}

const SceneSnapshot& SceneHistory::before(const SceneSnapshot& s) const {
  const std::size_t n = ring_.size();
  const std::size_t idx = static_cast<std::size_t>(&s - ring_.data());
  const std::size_t oldest = (head_ + n - size_) % n;
  if (idx == oldest) return s;
  return ring_[(idx + n - 1) % n];
}

GeometricCameras::GeometricCameras(const Config& config, const CameraSensingParameters& params,
                                   const std::vector<Event>& events, std::uint64_t seed)
    : config_(config),
      params_(params),
      events_(events),
      rng_(static_cast<std::mt19937::result_type>(seed * 2654435761u + 17u)),
      outlier_rng_(outlier_generator(seed)) {
  if (config_.cameras.empty()) throw std::invalid_argument("config: cameras is empty");
  const int n = static_cast<int>(config_.cameras.size());
  for (const Event& e : events_) {
    const bool names_camera =
        e.type == EventType::kCameraFail || e.type == EventType::kCameraFreeze;
    if (names_camera && (e.camera < 0 || e.camera >= n)) {
      throw std::invalid_argument(
          std::string("scenario: events ") +
          (e.type == EventType::kCameraFail ? "camera_fail" : "camera_freeze") +
          " camera = " + std::to_string(e.camera) + " (the config has cameras 0 .. " +
          std::to_string(n - 1) + ")");
    }
  }
  for (const CameraConfig& c : config_.cameras) X_body_cam_.push_back(c.X_body_cam());
  last_frame_.resize(config_.cameras.size());
  last_frame_outliers_.resize(config_.cameras.size());
  // Free-running cameras: each starts at its own phase of the frame period.
  schedule_.emplace(config_.cameras.size(),
                    FrameTiming{config_.rate_hz, params_.latency_s, params_.camera_latency_spread_s,
                                params_.frame_jitter_s},
                    rng_);
}

double image_blur_px(const CameraConfig& cam, const Vec3& p_cam_now, const Vec3& p_cam_before,
                     double dt_s, double exposure_s, double* angle_rad) {
  if (angle_rad != nullptr) *angle_rad = 0.0;
  if (!(dt_s > 0.0) || p_cam_now.z() <= 0.05 || p_cam_before.z() <= 0.05) return 0.0;
  const Vec2 du(cam.fx * (p_cam_now.x() / p_cam_now.z() - p_cam_before.x() / p_cam_before.z()),
                cam.fy * (p_cam_now.y() / p_cam_now.z() - p_cam_before.y() / p_cam_before.z()));
  if (angle_rad != nullptr) *angle_rad = std::atan2(du.y(), du.x());
  return du.norm() / dt_s * exposure_s;
}

double tag_blur_px(const CameraConfig& cam, const Pose3& X_body_cam, const SceneSnapshot& scene,
                   const SceneSnapshot& earlier, int tag_index, double exposure_s,
                   double* angle_rad) {
  if (angle_rad != nullptr) *angle_rad = 0.0;
  const auto j = static_cast<std::size_t>(tag_index);
  if (tag_index >= earlier.n_tags || earlier.tags[j].id != scene.tags[j].id) return 0.0;
  const Pose3 X_cam_world = (scene.X_world_body * X_body_cam).inverse();
  const Pose3 X_cam_world_before = (earlier.X_world_body * X_body_cam).inverse();
  return image_blur_px(cam, (X_cam_world * scene.tags[j].X_world_tag).translation(),
                       X_cam_world_before * earlier.tags[j].X_world_tag.translation(),
                       scene.t_s - earlier.t_s, exposure_s, angle_rad);
}

bool GeometricCameras::camera_failed(int camera, double t) const {
  for (const Event& e : events_) {
    if (e.type == EventType::kCameraFail && e.camera == camera && e.active(t)) return true;
  }
  return false;
}

bool GeometricCameras::camera_frozen(int camera, double t) const {
  for (const Event& e : events_) {
    if (e.type == EventType::kCameraFreeze && e.camera == camera && e.active(t)) return true;
  }
  return false;
}

bool GeometricCameras::tag_hidden(int tag_id, int leg, double t) const {
  for (const Event& e : events_) {
    if (e.type != EventType::kHideTags || !e.active(t)) continue;
    if (std::find(e.tag_ids.begin(), e.tag_ids.end(), tag_id) != e.tag_ids.end()) return true;
    if (e.leg == LegSelect::kBoth && leg >= 0) return true;
    if (e.leg == LegSelect::kLeft && leg == 0) return true;
    if (e.leg == LegSelect::kRight && leg == 1) return true;
  }
  return false;
}

bool GeometricCameras::occluded(const Vec3& c, const Vec3& q, const SceneSnapshot& scene,
                                int tag_index) const {
  const double len = (q - c).norm();
  // Stop the ray 2 mm short of the corner so the tag's own surface does not count.
  const double s_max = std::max(0.0, 1.0 - 0.002 / len);
  for (int i = 0; i < scene.n_calves; ++i) {
    const SceneCalf& calf = scene.calves[static_cast<std::size_t>(i)];
    if (segment_distance(c, q, s_max, calf.p_world_a, calf.p_world_b) < calf.radius_m) {
      return true;
    }
  }
  // The printed plates of the other tags (the attachments' faces).
  const double half = 0.5 * params_.plate_per_tag_size * config_.tags.size_m;
  for (int j = 0; j < scene.n_tags; ++j) {
    if (j == tag_index) continue;
    const Pose3& X = scene.tags[static_cast<std::size_t>(j)].X_world_tag;
    const Vec3 n = X.linear().col(2);
    const Vec3 d = q - c;
    const double den = n.dot(d);
    if (std::abs(den) < 1e-12) continue;
    const double s = n.dot(X.translation() - c) / den;
    if (s <= 0.0 || s >= s_max) continue;
    const Vec3 p_tag = X.inverse() * (c + s * d);
    if (std::abs(p_tag.x()) <= half && std::abs(p_tag.y()) <= half) return true;
  }
  return false;
}

double GeometricCameras::blur_detection_rate(double blur_cells) const {
  return 1.0 - std::clamp((blur_cells - params_.blur_fail_start_cells) /
                              (params_.blur_fail_full_cells - params_.blur_fail_start_cells),
                          0.0, 1.0);
}

GeometricCameras::Visibility GeometricCameras::visibility(int camera, const SceneSnapshot& scene,
                                                          int tag_index) const {
  return check(camera, scene, tag_index, nullptr);
}

GeometricCameras::Visibility GeometricCameras::check(int camera, const SceneSnapshot& scene,
                                                     int tag_index,
                                                     std::array<Vec2, 4>* px_out) const {
  const CameraConfig& cam = config_.cameras[static_cast<std::size_t>(camera)];
  const Pose3 X_world_cam = scene.X_world_body * X_body_cam_[static_cast<std::size_t>(camera)];
  const Pose3 X_cam_world = X_world_cam.inverse();
  const SceneTag& tag = scene.tags[static_cast<std::size_t>(tag_index)];
  const Pose3 X_cam_tag = X_cam_world * tag.X_world_tag;
  const auto obj = tag_object_corners(config_.tags.size_m);
  std::vector<Vec3> p_cam(4);
  for (std::size_t k = 0; k < 4; ++k) {
    p_cam[k] = X_cam_tag * obj[k];
    if (p_cam[k].z() < 0.02) return Visibility::kBehind;
  }
  // The visible face looks along -z_tag (z points into the tag).
  const Vec3 normal_out = -X_cam_tag.linear().col(2);
  const Vec3 to_cam = -X_cam_tag.translation().normalized();
  if (normal_out.dot(to_cam) < std::cos(deg_to_rad(params_.max_view_angle_deg))) {
    return Visibility::kOblique;
  }
  const std::vector<Vec2> px = project_to_pixels(p_cam, cam);
  const double m = params_.image_margin_px;
  double min_edge = 1e9;
  for (std::size_t k = 0; k < 4; ++k) {
    const Vec2& p = px[k];
    if (!(p.x() >= m && p.y() >= m && p.x() <= cam.width - 1 - m && p.y() <= cam.height - 1 - m)) {
      return Visibility::kOutside;
    }
    min_edge = std::min(min_edge, (px[(k + 1) % 4] - p).norm());
  }
  if (min_edge < params_.min_edge_px) return Visibility::kTooSmall;
  const Vec3 c = X_world_cam.translation();
  for (std::size_t k = 0; k < 4; ++k) {
    if (occluded(c, tag.X_world_tag * obj[k], scene, tag_index)) return Visibility::kOccluded;
  }
  if (px_out != nullptr) {
    for (std::size_t k = 0; k < 4; ++k) (*px_out)[k] = px[k];
  }
  return Visibility::kVisible;
}

void GeometricCameras::detect(int camera, const SceneSnapshot& scene, const SceneSnapshot& earlier,
                              std::mt19937& rng, std::vector<TagDetection>& out) const {
  const CameraConfig& cam = config_.cameras[static_cast<std::size_t>(camera)];
  const Pose3& X_body_cam = X_body_cam_[static_cast<std::size_t>(camera)];
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int j = 0; j < scene.n_tags; ++j) {
    std::array<Vec2, 4> px;
    if (check(camera, scene, j, &px) != Visibility::kVisible) continue;
    const SceneTag& tag = scene.tags[static_cast<std::size_t>(j)];
    double edge = 0.0;
    for (std::size_t k = 0; k < 4; ++k) edge += 0.25 * (px[(k + 1) % 4] - px[k]).norm();
    const double cell_px = edge / 8.0;
    // Motion blur: image speed of the tag centre (pinhole) times the exposure.
    const double blur_px = tag_blur_px(cam, X_body_cam, scene, earlier, j, params_.exposure_s);
    const double blur_cells = blur_px / cell_px;
    const double p_fail = 1.0 - blur_detection_rate(blur_cells);
    if (p_fail > 0.0 && u01(rng) < p_fail) continue;
    const double sigma = std::hypot(params_.pixel_noise_px, params_.blur_noise_per_px * blur_px);
    TagDetection d;
    d.camera = camera;
    d.tag_id = tag.id;
    for (std::size_t k = 0; k < 4; ++k) {
      d.corners_px[k] = px[k] + sigma * Vec2(n01(rng), n01(rng));
    }
    d.center_px = diagonal_intersection(d.corners_px);
    d.hamming = u01(rng) < params_.hamming1_rate ? 1 : 0;
    // Decision margin: grows with the tag's size in pixels and falls with blur (AprilTag 3
    // reports about 30-80 for small or blurred tags and 100-200 for large sharp ones; an
    // estimate to be replaced by the image mode's measurement).
    d.decision_margin = std::max(
        1.0, 190.0 * (1.0 - std::exp(-edge / 35.0)) * std::max(0.2, 1.0 - 0.4 * blur_cells) +
                 5.0 * n01(rng) - 20.0 * d.hamming);
    out.push_back(d);
  }
}

void GeometricCameras::read(double t_s, const SceneHistory& history,
                            std::vector<CameraFrame>& frames) {
  frames.clear();
  if (history.empty()) return;
  last_outliers_.clear();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // Deliver in capture order across cameras.
  int cam = 0;
  double t_capture = 0.0;
  while (schedule_->next_due(t_s, rng_, cam, t_capture)) {
    const bool dropped = u01(rng_) < params_.drop_rate;
    const bool fake = u01(rng_) < params_.false_rate;
    if (dropped || camera_failed(cam, t_capture)) continue;
    CameraFrame& last = last_frame_[static_cast<std::size_t>(cam)];
    if (camera_frozen(cam, t_capture) && last.camera == cam) {
      // A frozen camera (driver or USB hang): its last frame again, with its old capture time.
      for (OutlierMark m : last_frame_outliers_[static_cast<std::size_t>(cam)]) {
        m.frame = static_cast<int>(frames.size());
        last_outliers_.push_back(m);
      }
      frames.push_back(last);
      continue;
    }
    const SceneSnapshot& scene = history.at_or_before(t_capture);
    CameraFrame frame;
    frame.camera = cam;
    frame.t_capture_s = scene.t_s;
    frame.has_image = false;
    detect(cam, scene, history.before(scene), rng_, frame.detections);
    auto& dets = frame.detections;
    dets.erase(std::remove_if(dets.begin(), dets.end(),
                              [&](const TagDetection& d) {
                                int leg = -1;
                                for (int k = 0; k < scene.n_tags; ++k) {
                                  if (scene.tags[static_cast<std::size_t>(k)].id == d.tag_id) {
                                    leg = scene.tags[static_cast<std::size_t>(k)].leg;
                                  }
                                }
                                return tag_hidden(d.tag_id, leg, scene.t_s);
                              }),
               dets.end());
    std::vector<OutlierMark>& marks = last_frame_outliers_[static_cast<std::size_t>(cam)];
    marks.clear();
    if (params_.outliers.enabled) {
      // From the outlier generator only: with the effect off nothing here draws or changes.
      add_outliers(cam, scene, history.before(scene), outlier_rng_, dets, &marks);
      for (OutlierMark& m : marks) {
        m.frame = static_cast<int>(frames.size());
        last_outliers_.push_back(m);
      }
    }
    if (fake) add_false_detection(cam, dets);
    last = frame;
    frames.push_back(std::move(frame));
  }
}

}  // namespace canefollow::sim
