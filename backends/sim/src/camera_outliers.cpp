// The geometric cameras' wrong detections (spec/simulation.md): outliers inside the detection
// region (corners pulled by a calf's silhouette, the other leg's id, shallowly occluded
// corners found displaced) and false detections (clutter, reflections).
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "canefollow/perception/pose.hpp"
#include "canefollow/sim/geometric_cameras.hpp"
#include "tag_quad.hpp"

namespace canefollow::sim {

namespace {

using camera_detail::diagonal_intersection;

// Closest approach of the line p1 + s d1 and the line p2 + t d2 (unclamped parameters);
// false for parallel lines.
bool line_closest(const Vec3& p1, const Vec3& d1, const Vec3& p2, const Vec3& d2, double& s,
                  double& t) {
  const Vec3 r = p1 - p2;
  const double a = d1.squaredNorm();
  const double b = d1.dot(d2);
  const double e = d2.squaredNorm();
  const double c = d1.dot(r);
  const double f = d2.dot(r);
  const double denom = a * e - b * b;
  if (!(denom > 1e-15 * a * e)) return false;
  s = (b * f - c * e) / denom;
  t = (a * f - b * c) / denom;
  return true;
}

// Signed image distance (px) of world point `q` from the silhouette of `calf`, seen from a
// camera at X_world_cam, when the calf lies in front of q (its axis' closest approach to the
// ray is between the camera and q): positive outside, negative covered; NaN otherwise. The
// ray passes (dist - radius) from the calf's surface at depth z, which the image shows f / z
// times larger (a cylinder seen across its axis).
double silhouette_clearance_px(const CameraConfig& cam, const Pose3& X_world_cam,
                               const SceneCalf& calf, const Vec3& q) {
  const Vec3 c = X_world_cam.translation();
  const Vec3 d1 = q - c;
  const double len = d1.norm();
  if (len < 1e-6) return kNan;
  // As occluded(): the ray stops 2 mm short of the point.
  const double s_max = std::max(0.0, 1.0 - 0.002 / len);
  const Vec3 d2 = calf.p_world_b - calf.p_world_a;
  double s = 0.0;
  double t = 0.0;
  if (!line_closest(c, d1, calf.p_world_a, d2, s, t)) return kNan;
  if (!(s > 0.0 && s < s_max && t >= 0.0 && t <= 1.0)) return kNan;
  const Vec3 p_ray = c + s * d1;
  const double dist = (p_ray - (calf.p_world_a + t * d2)).norm();
  const double z = (X_world_cam.inverse() * p_ray).z();
  if (!(z > 0.02)) return kNan;
  return (dist - calf.radius_m) * 0.5 * (cam.fx + cam.fy) / z;
}

// The smallest clearance over the calves in front of `q` (NaN when none is).
double min_clearance_px(const CameraConfig& cam, const Pose3& X_world_cam,
                        const SceneSnapshot& scene, const Vec3& q) {
  double best = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < scene.n_calves; ++i) {
    const double c =
        silhouette_clearance_px(cam, X_world_cam, scene.calves[static_cast<std::size_t>(i)], q);
    if (std::isfinite(c) && !(c >= best)) best = c;
  }
  return best;
}

}  // namespace

double GeometricCameras::corner_clearance_px(int camera, const SceneSnapshot& scene, int tag_index,
                                             int corner, int calf) const {
  const Pose3 X_world_cam = scene.X_world_body * X_body_cam_[static_cast<std::size_t>(camera)];
  const Vec3 q = scene.tags[static_cast<std::size_t>(tag_index)].X_world_tag *
                 tag_object_corners(config_.tags.size_m)[static_cast<std::size_t>(corner)];
  return silhouette_clearance_px(config_.cameras[static_cast<std::size_t>(camera)], X_world_cam,
                                 scene.calves[static_cast<std::size_t>(calf)], q);
}

void GeometricCameras::add_outliers(int camera, const SceneSnapshot& scene,
                                    const SceneSnapshot& earlier, std::mt19937& rng,
                                    std::vector<TagDetection>& dets,
                                    std::vector<OutlierMark>* marks) const {
  const OutlierParameters& op = params_.outliers;
  const CameraConfig& cam = config_.cameras[static_cast<std::size_t>(camera)];
  const Pose3& X_body_cam = X_body_cam_[static_cast<std::size_t>(camera)];
  const Pose3 X_world_cam = scene.X_world_body * X_body_cam;
  const Pose3 X_cam_world = X_world_cam.inverse();
  const auto obj = tag_object_corners(config_.tags.size_m);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto mark = [&](int detection, OutlierKind kind, int scene_tag) {
    if (marks != nullptr) marks->push_back({-1, detection, kind, scene_tag});
  };
  auto scene_index_of = [&](int tag_id) {
    for (int j = 0; j < scene.n_tags; ++j) {
      if (scene.tags[static_cast<std::size_t>(j)].id == tag_id) return j;
    }
    return -1;
  };
  const std::size_t n_true = dets.size();

  // (c) Corners pulled by a calf's silhouette just clear of them.
  for (std::size_t i = 0; i < n_true; ++i) {
    TagDetection& d = dets[i];
    const int j = scene_index_of(d.tag_id);
    if (j < 0) continue;
    const Pose3& X_world_tag = scene.tags[static_cast<std::size_t>(j)].X_world_tag;
    double edge_px = 0.0;
    for (std::size_t k = 0; k < 4; ++k) {
      edge_px += 0.25 * (d.corners_px[(k + 1) % 4] - d.corners_px[k]).norm();
    }
    const double reach_px = op.pulled_corner_clearance_cells * edge_px / 8.0;
    int k_near = -1;
    double clearance = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 4; ++k) {
      const double c =
          min_clearance_px(cam, X_world_cam, scene, X_world_tag * obj[static_cast<std::size_t>(k)]);
      if (std::isfinite(c) && c >= 0.0 && c < clearance) {
        clearance = c;
        k_near = k;
      }
    }
    if (k_near < 0 || !(clearance < reach_px)) continue;
    if (!(u01(rng) < op.pulled_corner_rate * (1.0 - clearance / reach_px))) continue;
    // Along the edge (either way, either edge) that brings the corner nearest the silhouette.
    const auto k = static_cast<std::size_t>(k_near);
    const Vec3 q = X_world_tag * obj[k];
    Vec2 best_dir = Vec2::Zero();
    double best_c = std::numeric_limits<double>::infinity();
    for (const std::size_t n : {(k + 1) % 4, (k + 3) % 4}) {
      const Vec3 e_world = (X_world_tag * obj[n] - q).normalized();
      const Vec2 e_px = (d.corners_px[n] - d.corners_px[k]).normalized();
      for (const double sign : {-1.0, 1.0}) {
        const double c = min_clearance_px(cam, X_world_cam, scene, q + 0.002 * sign * e_world);
        if (std::isfinite(c) && c < best_c) {
          best_c = c;
          best_dir = sign * e_px;
        }
      }
    }
    if (!(best_c < clearance)) continue;
    const double pull_px =
        op.pulled_corner_min_px + (op.pulled_corner_max_px - op.pulled_corner_min_px) * u01(rng);
    d.corners_px[k] += pull_px * best_dir;
    d.center_px = diagonal_intersection(d.corners_px);
    mark(static_cast<int>(i), OutlierKind::kPulledCorner, j);
  }

  // (b) The other leg's id, same slot.
  for (std::size_t i = 0; i < n_true; ++i) {
    TagDetection& d = dets[i];
    const TagsConfig& tc = config_.tags;
    const auto find = [&](const std::vector<int>& ids) {
      return static_cast<int>(std::find(ids.begin(), ids.end(), d.tag_id) - ids.begin());
    };
    const int in_left = find(tc.left_ids);
    const int in_right = find(tc.right_ids);
    const std::vector<int>* other = nullptr;
    int slot = -1;
    if (in_left < static_cast<int>(tc.left_ids.size())) {
      other = &tc.right_ids;
      slot = in_left;
    } else if (in_right < static_cast<int>(tc.right_ids.size())) {
      other = &tc.left_ids;
      slot = in_right;
    }
    if (other == nullptr || slot >= static_cast<int>(other->size())) continue;
    if (!(u01(rng) < op.wrong_leg_rate)) continue;
    const int j = scene_index_of(d.tag_id);
    d.tag_id = (*other)[static_cast<std::size_t>(slot)];
    d.hamming = 1;  // a misdecode lands on a code with corrected bits
    d.decision_margin = std::max(1.0, d.decision_margin - 20.0);
    mark(static_cast<int>(i), OutlierKind::kWrongLeg, j);
  }

  // (a) Tags with one corner shallowly covered by a calf, found with that corner displaced.
  for (int j = 0; j < scene.n_tags; ++j) {
    if (check(camera, scene, j, nullptr) != Visibility::kOccluded) continue;
    const SceneTag& tag = scene.tags[static_cast<std::size_t>(j)];
    if (tag_hidden(tag.id, tag.leg, scene.t_s)) continue;
    const Vec3 c = X_world_cam.translation();
    int k_cov = -1;
    int n_cov = 0;
    for (int k = 0; k < 4; ++k) {
      if (occluded(c, tag.X_world_tag * obj[static_cast<std::size_t>(k)], scene, j)) {
        ++n_cov;
        k_cov = k;
      }
    }
    if (n_cov != 1) continue;
    const auto k = static_cast<std::size_t>(k_cov);
    const Vec3 q = tag.X_world_tag * obj[k];
    const double depth_px = -min_clearance_px(cam, X_world_cam, scene, q);
    if (!(depth_px > 0.0)) continue;  // covered by a plate or a calf's end, not a silhouette
    std::vector<Vec3> p_cam(4);
    for (std::size_t m = 0; m < 4; ++m) p_cam[m] = X_cam_world * (tag.X_world_tag * obj[m]);
    const std::vector<Vec2> px = project_to_pixels(p_cam, cam);
    double edge_px = 0.0;
    for (std::size_t m = 0; m < 4; ++m) edge_px += 0.25 * (px[(m + 1) % 4] - px[m]).norm();
    const double cell_px = edge_px / 8.0;
    const double depth_cells = depth_px / cell_px;
    const double p_decode =
        std::clamp((op.occluded_corner_max_depth_cells - depth_cells) /
                       (op.occluded_corner_max_depth_cells - op.occluded_corner_full_decode_cells),
                   0.0, 1.0);
    const double blur_px = tag_blur_px(cam, X_body_cam, scene, earlier, j, params_.exposure_s);
    const double blur_cells = blur_px / cell_px;
    const double p = op.occluded_corner_fit_rate * p_decode * blur_detection_rate(blur_cells);
    if (!(u01(rng) < p)) continue;
    // The cut vertex on one of the corner's edges: where the silhouette crosses it.
    const std::size_t n = u01(rng) < 0.5 ? (k + 1) % 4 : (k + 3) % 4;
    const Vec3 q_n = tag.X_world_tag * obj[n];
    double lo = 0.0;  // covered
    double hi = 1.0;  // the neighbour corner is visible
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double cl = min_clearance_px(cam, X_world_cam, scene, q + mid * (q_n - q));
      if (std::isfinite(cl) && cl < 0.0) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    const double w = op.occluded_corner_shift_min +
                     (op.occluded_corner_shift_max - op.occluded_corner_shift_min) * u01(rng);
    p_cam[k] = X_cam_world * (q + w * hi * (q_n - q));
    const std::vector<Vec2> fitted = project_to_pixels(p_cam, cam);
    const double sigma = std::hypot(params_.pixel_noise_px, params_.blur_noise_per_px * blur_px);
    TagDetection d;
    d.camera = camera;
    d.tag_id = tag.id;
    for (std::size_t m = 0; m < 4; ++m) {
      d.corners_px[m] = fitted[m] + sigma * Vec2(n01(rng), n01(rng));
    }
    d.center_px = diagonal_intersection(d.corners_px);
    d.hamming = depth_cells > op.occluded_corner_full_decode_cells ? 1 : 0;
    // As detect()'s margin, lowered by the covered cells (estimate).
    d.decision_margin = std::max(1.0, 190.0 * (1.0 - std::exp(-edge_px / 35.0)) *
                                              std::max(0.2, 1.0 - 0.4 * blur_cells) *
                                              std::max(0.2, 1.0 - 0.25 * depth_cells) +
                                          5.0 * n01(rng) - 20.0 * d.hamming);
    dets.push_back(d);
    mark(static_cast<int>(dets.size()) - 1, OutlierKind::kOccludedCorner, j);
  }
}

void GeometricCameras::add_false_detection(int camera, std::vector<TagDetection>& out) {
  const CameraConfig& cam = config_.cameras[static_cast<std::size_t>(camera)];
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  TagDetection d;
  d.camera = camera;
  if (u01(rng_) < 0.5) {
    // A false positive in background clutter: a random code of the family, a small quad,
    // often with corrected bits and a low decision margin.
    std::uniform_int_distribution<int> id(0, params_.family_size - 1);
    d.tag_id = id(rng_);
    const double side = 12.0 + 28.0 * u01(rng_);
    const Vec2 c(side + (cam.width - 2.0 * side) * u01(rng_),
                 side + (cam.height - 2.0 * side) * u01(rng_));
    const double rot = 2.0 * kPi * u01(rng_);
    for (std::size_t k = 0; k < 4; ++k) {
      // Library order: (-1, 1), (1, 1), (1, -1), (-1, -1), slightly skewed.
      const double sx = (k == 0 || k == 3) ? -1.0 : 1.0;
      const double sy = (k == 0 || k == 1) ? 1.0 : -1.0;
      const Vec2 local(0.5 * side * sx * (1.0 + 0.15 * (u01(rng_) - 0.5)),
                       0.5 * side * sy * (1.0 + 0.15 * (u01(rng_) - 0.5)));
      d.corners_px[k] = c + Vec2(std::cos(rot) * local.x() - std::sin(rot) * local.y(),
                                 std::sin(rot) * local.x() + std::cos(rot) * local.y());
    }
    d.hamming = static_cast<int>(3.0 * u01(rng_));  // 0 .. 2
    d.decision_margin = 5.0 + 35.0 * u01(rng_);
  } else {
    // A misplaced detection of one of the legs' own ids: a reflection or another copy of
    // the tag 1.5-4 m away, projected properly so its pose is plausible but far.
    const auto& ids = u01(rng_) < 0.5 ? config_.tags.left_ids : config_.tags.right_ids;
    if (ids.empty()) return;
    std::uniform_int_distribution<std::size_t> pick(0, ids.size() - 1);
    d.tag_id = ids[pick(rng_)];
    const double range = 1.5 + 2.5 * u01(rng_);
    const double hx = (u01(rng_) - 0.5) * 0.8;  // within the field of view
    const double hy = (u01(rng_) - 0.5) * 0.5;
    Pose3 X_cam_tag = Pose3::Identity();
    X_cam_tag.translation() = range * Vec3(hx, hy, 1.0).normalized();
    X_cam_tag.linear() = rotation_from_rpy(0.4 * (u01(rng_) - 0.5), 0.8 * (u01(rng_) - 0.5),
                                           0.3 * (u01(rng_) - 0.5));
    const auto obj = tag_object_corners(config_.tags.size_m);
    std::vector<Vec3> p_cam(4);
    for (std::size_t k = 0; k < 4; ++k) p_cam[k] = X_cam_tag * obj[k];
    const std::vector<Vec2> px = project_to_pixels(p_cam, cam);
    for (std::size_t k = 0; k < 4; ++k) d.corners_px[k] = px[k];
    d.hamming = 0;
    d.decision_margin = 20.0 + 40.0 * u01(rng_);
  }
  d.center_px = diagonal_intersection(d.corners_px);
  out.push_back(d);
}

}  // namespace canefollow::sim
