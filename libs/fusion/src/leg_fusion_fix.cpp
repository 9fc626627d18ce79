// A leg's fix of one tick from its detections (spec/system.md section 3, docs/improved-method.md):
// each detection's leg pose (eqs. 2-4) and the choice of its pose solution (reject_flip), the
// detections' split between the legs and the consistency of a leg's tags (leg_consistency),
// and the fix itself (eqs. 5-8, or the joint solve).
#include <algorithm>
#include <cmath>
#include <limits>

#include "canefollow/fusion/leg_fusion.hpp"
#include "canefollow/perception/pose.hpp"

namespace canefollow {

namespace {

// reject_flip: scales of the distance of a candidate leg state to the predicted one.
constexpr double kReferencePositionScaleM = 0.03;
constexpr double kReferenceAngleScaleRad = 0.25;
// The joint solve starts from at most this many per-tag solutions (lowest error first).
constexpr int kMaxJointStarts = 3;

}  // namespace

Pose3 LegFusion::X_body_leg_of(const TagPose& pose, int solution) const {
  const TagAssignment a = assign_tag(pose.detection.tag_id, cfg_.tags);
  const auto leg = static_cast<std::size_t>(a.leg == Leg::kRight ? 1 : 0);
  const auto cam = static_cast<std::size_t>(pose.detection.camera);
  // Eq. 2, then eqs. 3-4: X_body_leg = X_body_cam * X_cam_tag * X_tag_leg.
  return X_body_cam_[cam] * pose.solutions[static_cast<std::size_t>(solution)].X_cam_tag *
         X_tag_leg_[leg][static_cast<std::size_t>(a.slot)];
}

int LegFusion::select_solution(const TagPose& pose, const Pose2* reference) const {
  const double cos_max_tilt = std::cos(deg_to_rad(cfg_.fusion.max_leg_tilt_deg));
  std::array<bool, 2> valid{false, false};
  std::array<double, 2> distance{0.0, 0.0};
  for (int i = 0; i < pose.n_solutions && i < 2; ++i) {
    const Pose3& X_cam_tag = pose.solutions[static_cast<std::size_t>(i)].X_cam_tag;
    // The tag's z points into the tag: facing the camera means it points away from it.
    const bool faces_camera = X_cam_tag.linear().col(2).dot(X_cam_tag.translation()) > 0.0;
    const Pose3 X_body_leg = X_body_leg_of(pose, i);
    const bool upright = X_body_leg.linear()(2, 2) >= cos_max_tilt;  // leg z . body z
    valid[static_cast<std::size_t>(i)] = faces_camera && upright;
    if (reference != nullptr) {
      const Pose2 z = leg_state(X_body_leg);
      const double dp = std::hypot(z.x - reference->x, z.y - reference->y);
      const double da = wrap_angle(z.theta - reference->theta);
      distance[static_cast<std::size_t>(i)] =
          dp * dp / (kReferencePositionScaleM * kReferencePositionScaleM) +
          da * da / (kReferenceAngleScaleRad * kReferenceAngleScaleRad);
    }
  }
  if (valid[0] && valid[1]) {
    if (reference != nullptr) return distance[1] < distance[0] ? 1 : 0;
    return 0;  // solutions are best first: the lower reprojection error
  }
  if (valid[0]) return 0;
  if (valid[1]) return 1;
  return -1;
}

bool LegFusion::fuse_leg_measurement(Leg leg, LegTick& tick, std::span<const TagPose> poses,
                                     Pose2& z, Vec3& calf_axis) {
  if (tick.n == 0) return false;
  auto& records = out_.detections;
  if (sw_.joint_solve) {
    // One solve over every corner of the leg's used detections, all cameras.
    corners_.clear();
    const std::array<Vec3, 4> p_tag_corners = tag_object_corners(cfg_.tags.size_m);
    const auto l = static_cast<std::size_t>(leg);
    std::array<int, 16> first_corner{};  // tick entry k's corners: [first_corner[k], +n_corners[k])
    std::array<int, 16> n_corners{};
    for (int k = 0; k < tick.n; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      const TagPose& pose = poses[static_cast<std::size_t>(tick.records[ku])];
      const auto cam = static_cast<std::size_t>(pose.detection.camera);
      const TagAssignment a = assign_tag(pose.detection.tag_id, cfg_.tags);
      const std::vector<Vec2> uv = undistort_to_normalized(
          {pose.detection.corners_px.begin(), pose.detection.corners_px.end()}, cfg_.cameras[cam]);
      const Pose3 X_cam_body = X_body_cam_[cam].inverse();
      first_corner[ku] = corners_.size;
      for (std::size_t c = 0; c < 4 && c < uv.size(); ++c) {
        corners_.add({X_leg_tag_[l][static_cast<std::size_t>(a.slot)] * p_tag_corners[c],
                      X_cam_body, uv[c]});
      }
      n_corners[ku] = corners_.size - first_corner[ku];
    }
    // Start from the kept per-tag solutions with the lowest reprojection errors; keep the
    // solve with the lowest final cost.
    auto solve = [&](Pose3& best) {
      std::array<int, 16> order = tick.records;
      std::sort(order.begin(), order.begin() + tick.n, [&](int a, int b) {
        return records[static_cast<std::size_t>(a)].reproj_err_px <
               records[static_cast<std::size_t>(b)].reproj_err_px;
      });
      double best_rms = std::numeric_limits<double>::infinity();
      for (int k = 0; k < tick.n && k < kMaxJointStarts; ++k) {
        const auto r = static_cast<std::size_t>(order[static_cast<std::size_t>(k)]);
        const JointSolveResult res =
            joint_solve_leg(corners_, X_body_leg_of(poses[r], records[r].solution));
        if (res.rms_normalized < best_rms && res.X_body_leg.matrix().allFinite()) {
          best_rms = res.rms_normalized;
          best = res.X_body_leg;
        }
      }
      return std::isfinite(best_rms);
    };
    Pose3 best = Pose3::Identity();
    if (!solve(best)) return false;
    const double max_rms_px = cfg_.fusion.max_tag_residual_px;
    while (sw_.leg_consistency && max_rms_px > 0.0 && tick.n > 1) {
      // The tag whose corners disagree most with the other tags its camera sees of this leg,
      // by its RMS error in pixels at that camera's own joint solve. One camera's solve
      // absorbs that camera's mount error (the leg pose is free); across cameras the mounts'
      // calibration errors would add pixels of residual to every tag.
      int worst = -1;
      double worst_px = 0.0;
      for (int k0 = 0; k0 < tick.n; ++k0) {
        const int cam0 =
            records[static_cast<std::size_t>(tick.records[static_cast<std::size_t>(k0)])].camera;
        bool first_of_camera = true;
        int n_of_camera = 0;
        for (int k = 0; k < tick.n; ++k) {
          if (records[static_cast<std::size_t>(tick.records[static_cast<std::size_t>(k)])].camera !=
              cam0) {
            continue;
          }
          if (k < k0) first_of_camera = false;
          ++n_of_camera;
        }
        if (!first_of_camera || n_of_camera < 2) continue;
        camera_corners_.clear();
        for (int k = 0; k < tick.n; ++k) {
          const auto ku = static_cast<std::size_t>(k);
          if (records[static_cast<std::size_t>(tick.records[ku])].camera != cam0) continue;
          for (int c = first_corner[ku]; c < first_corner[ku] + n_corners[ku]; ++c) {
            camera_corners_.add(corners_.corners[static_cast<std::size_t>(c)]);
          }
        }
        const JointSolveResult res = joint_solve_leg(camera_corners_, best);
        if (!res.X_body_leg.matrix().allFinite()) continue;
        const CameraConfig& cam = cfg_.cameras[static_cast<std::size_t>(cam0)];
        const double f_px = 0.5 * (cam.fx + cam.fy);
        for (int k = 0; k < tick.n; ++k) {
          const auto ku = static_cast<std::size_t>(k);
          if (records[static_cast<std::size_t>(tick.records[ku])].camera != cam0) continue;
          double sum2 = 0.0;
          int n = 0;
          for (int c = first_corner[ku]; c < first_corner[ku] + n_corners[ku]; ++c) {
            Vec2 r;
            if (!corner_residual(corners_.corners[static_cast<std::size_t>(c)], res.X_body_leg,
                                 r)) {
              sum2 += 1e6;  // behind the camera at this solve: inconsistent
            } else {
              sum2 += f_px * f_px * r.squaredNorm();
            }
            ++n;
          }
          const double rms_px = n > 0 ? std::sqrt(sum2 / n) : 0.0;
          if (rms_px > worst_px) {
            worst_px = rms_px;
            worst = k;
          }
        }
      }
      if (worst < 0 || !(worst_px > max_rms_px)) break;
      // Drop it: its record, its tick entry and its corners.
      const auto wu = static_cast<std::size_t>(worst);
      DetectionRecord& rec = records[static_cast<std::size_t>(tick.records[wu])];
      rec.used = false;
      rec.verdict = DetectionVerdict::kInconsistent;
      const int c0 = first_corner[wu];
      const int nc = n_corners[wu];
      for (int c = c0; c + nc < corners_.size; ++c) {
        corners_.corners[static_cast<std::size_t>(c)] =
            corners_.corners[static_cast<std::size_t>(c + nc)];
      }
      corners_.size -= nc;
      for (int k = worst; k + 1 < tick.n; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        tick.records[ku] = tick.records[ku + 1];
        first_corner[ku] = first_corner[ku + 1] - nc;
        n_corners[ku] = n_corners[ku + 1];
      }
      --tick.n;
      if (tick.n == 0 || !solve(best)) {
        tick.n = 0;
        return false;
      }
    }
    z = leg_state(best);
    calf_axis = best.linear().col(2);
    return true;
  }
  // Eqs. 5-8: the mean over the leg's detections of z = [x, y, J_Theta(R_body_leg)].
  double sx = 0.0, sy = 0.0, st = 0.0, ss = 0.0, sc = 0.0;
  Vec3 axis_sum = Vec3::Zero();
  for (int k = 0; k < tick.n; ++k) {
    const auto r = static_cast<std::size_t>(tick.records[static_cast<std::size_t>(k)]);
    const Pose3 X_body_leg = X_body_leg_of(poses[r], records[r].solution);
    axis_sum += X_body_leg.linear().col(2);
    const Pose2 zi = leg_state(X_body_leg);
    sx += zi.x;
    sy += zi.y;
    st += zi.theta;
    ss += std::sin(zi.theta);
    sc += std::cos(zi.theta);
  }
  const double n = static_cast<double>(tick.n);
  z.x = sx / n;  // Eq. 5
  z.y = sy / n;  // Eq. 6
  // Eq. 8: the paper's arithmetic mean of theta; the improved method's circular mean.
  z.theta = sw_.circular_mean ? std::atan2(ss, sc) : st / n;
  if (sw_.circular_mean && ss == 0.0 && sc == 0.0) return false;
  calf_axis = axis_sum.norm() > 1e-9 ? Vec3(axis_sum.normalized()) : Vec3::UnitZ();
  return true;
}

void LegFusion::separate_legs(std::array<LegTick, 2>& ticks, std::span<const TagPose> poses,
                              const std::array<Pose2, 2>& reference,
                              const std::array<bool, 2>& have_reference) {
  const double sep_m = cfg_.fusion.min_leg_separation_m;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Each leg's track: its prediction if recent, else its last estimate (held, standing).
  std::array<Vec2, 2> track{Vec2::Zero(), Vec2::Zero()};
  std::array<bool, 2> have_track{false, false};
  for (std::size_t l = 0; l < 2; ++l) {
    const LegEstimate& last = out_.legs[l];
    if (have_reference[l]) {
      track[l] = Vec2(reference[l].x, reference[l].y);
      have_track[l] = true;
    } else if (last.source != LegSource::kLost && is_finite(last.z)) {
      track[l] = Vec2(last.z.x, last.z.y);
      have_track[l] = true;
    }
  }
  // Each used detection's leg position (body frame), as this frame assigned them.
  std::array<std::array<Vec2, 16>, 2> p{};
  for (std::size_t l = 0; l < 2; ++l) {
    for (int k = 0; k < ticks[l].n; ++k) {
      const auto r = static_cast<std::size_t>(ticks[l].records[static_cast<std::size_t>(k)]);
      p[l][static_cast<std::size_t>(k)] =
          X_body_leg_of(poses[r], out_.detections[r].solution).translation().head<2>();
    }
  }
  std::array<LegTick, 2> kept{};
  std::array<LegTick, 2> moved{};
  for (std::size_t l = 0; l < 2; ++l) {
    const std::size_t o = 1 - l;
    for (int k = 0; k < ticks[l].n; ++k) {
      const Vec2& q = p[l][static_cast<std::size_t>(k)];
      // Nearest evidence of the other leg: its detections of this frame and its track.
      double d_other = have_track[o] ? (q - track[o]).norm() : kInf;
      for (int j = 0; j < ticks[o].n; ++j) {
        d_other = std::min(d_other, (q - p[o][static_cast<std::size_t>(j)]).norm());
      }
      const double e_own = have_track[l] ? (q - track[l]).norm() : kInf;
      const double e_other = have_track[o] ? (q - track[o]).norm() : kInf;
      const int rec = ticks[l].records[static_cast<std::size_t>(k)];
      // On the other leg, and nearer the other leg's track than this leg's: its tag.
      const bool on_other = d_other < sep_m && e_other < e_own;
      LegTick& to = on_other ? moved[o] : kept[l];
      to.records[static_cast<std::size_t>(to.n++)] = rec;
    }
  }
  for (std::size_t l = 0; l < 2; ++l) {
    ticks[l] = kept[l];
    for (int k = 0; k < moved[l].n; ++k) {
      const int rec = moved[l].records[static_cast<std::size_t>(k)];
      DetectionRecord& r = out_.detections[static_cast<std::size_t>(rec)];
      if (ticks[l].n < static_cast<int>(ticks[l].records.size())) {
        r.leg = static_cast<Leg>(l);
        ticks[l].records[static_cast<std::size_t>(ticks[l].n++)] = rec;
      } else {
        r.used = false;
        r.verdict = DetectionVerdict::kOnOtherLeg;
      }
    }
  }
}

bool LegFusion::yaw_observable(const LegTick& tick) const {
  if (tick.n < 2) return false;
  const auto& records = out_.detections;
  const DetectionRecord& first = records[static_cast<std::size_t>(tick.records[0])];
  for (int k = 1; k < tick.n; ++k) {
    const DetectionRecord& other =
        records[static_cast<std::size_t>(tick.records[static_cast<std::size_t>(k)])];
    if (other.camera != first.camera || other.tag_id != first.tag_id) return true;
  }
  return false;
}

}  // namespace canefollow
