#include "canefollow/fusion/leg_fusion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "canefollow/geometry/expects.hpp"
#include "canefollow/perception/pose.hpp"

namespace canefollow {

namespace {
// Two calves of a walking person differ in yaw by at most about 16 deg (each swings about
// +-8 deg with the gait, docs/improved-method.md); beyond 20 deg one of them is wrong.
constexpr double kLegYawDisagreementRad = deg_to_rad(20.0);

const Vec3 kNanVec3(kNan, kNan, kNan);

// The leg filters' configuration: the re-acquisition bound belongs to leg_consistency.
KalmanConfig leg_kalman_config(const Config& cfg) {
  KalmanConfig kf = cfg.fusion.kf;
  if (!resolve(cfg.fusion.leg_consistency, cfg.method)) kf.max_leg_speed_mps = 0.0;
  return kf;
}

}  // namespace

FusionSwitches FusionSwitches::from(const Config& cfg) {
  FusionSwitches s;
  s.joint_solve = resolve(cfg.fusion.joint_solve, cfg.method);
  s.circular_mean = resolve(cfg.fusion.circular_mean, cfg.method);
  s.reject_flip = resolve(cfg.fusion.reject_flip, cfg.method);
  s.kalman = resolve(cfg.fusion.kalman, cfg.method);
  s.track_ankles = resolve(cfg.fusion.track_ankles, cfg.method);
  s.legs_in_odom = s.kalman && resolve(cfg.fusion.legs_in_odom, cfg.method) &&
                   resolve(cfg.fusion.odom_tracker, cfg.method);
  s.leg_consistency = resolve(cfg.fusion.leg_consistency, cfg.method);
  return s;
}

LegFusion::LegFusion(const Config& cfg)
    : cfg_(cfg),
      sw_(FusionSwitches::from(cfg)),
      kalman_{LegKalman(leg_kalman_config(cfg)), LegKalman(leg_kalman_config(cfg))},
      design_(cfg.filter.order, cfg.filter.cutoff_hz, cfg.rate_hz),
      lowpass_{ButterworthFilter(design_), ButterworthFilter(design_), ButterworthFilter(design_)} {
  const FusionConfig& f = cfg.fusion;
  // The parameter table's ranges of fusion.* and tags.size_m (validate()).
  CF_EXPECTS(f.delta1_ms > 0.0 && f.delta2_ms > 0.0, "fusion.delta1_ms, fusion.delta2_ms > 0");
  CF_EXPECTS(f.standing_width_m >= 0.0 && f.standing_width_m < 1.0,
             "fusion.standing_width_m in [0, 1)");
  CF_EXPECTS(f.max_leg_tilt_deg > 0.0 && f.max_leg_tilt_deg <= 90.0,
             "fusion.max_leg_tilt_deg in (0, 90]");
  CF_EXPECTS(f.kf.gate_chi2 > 0.0 && f.kf.max_predict_s >= 0.0, "fusion.kf gate and horizon");
  CF_EXPECTS(f.kf.meas_noise_m > 0.0 && f.kf.meas_noise_deg > 0.0, "fusion.kf noises > 0");
  CF_EXPECTS(f.kf.reinit_after_gated >= 1, "fusion.kf.reinit_after_gated >= 1");
  CF_EXPECTS(cfg.tags.size_m > 0.0, "tags.size_m > 0");
  CF_EXPECTS(f.min_leg_separation_m >= 0.0 && f.max_tag_residual_px >= 0.0 &&
                 f.kf.max_leg_speed_mps >= 0.0,
             "leg_consistency bounds >= 0");
  occlusion_.delta1_s = f.delta1_ms * 1e-3;
  occlusion_.delta2_s = f.delta2_ms * 1e-3;
  occlusion_.standing_width_m = f.standing_width_m;
  occlusion_.wrap_angles = sw_.circular_mean;
  for (const CameraConfig& c : cfg.cameras) X_body_cam_.push_back(c.X_body_cam());
  const bool mirrored = cfg.side == Side::kLeft;
  for (int leg = 0; leg < 2; ++leg) {
    for (int slot = 0; slot < 2; ++slot) {
      const auto l = static_cast<std::size_t>(leg);
      const auto s = static_cast<std::size_t>(slot);
      X_tag_leg_[l][s] =
          X_tag_leg(slot == 0 ? TagSlot::kFirst : TagSlot::kSecond, mirrored,
                    cfg.person.calf_radius_m, cfg.attachment.l_t_m, cfg.attachment.d_t_m);
      X_leg_tag_[l][s] = X_tag_leg_[l][s].inverse();
    }
  }
  out_.detections.reserve(64);
  reset();
}

void LegFusion::reset() {
  for (auto& w : windows_) w.clear();
  for (auto& k : kalman_) k.reset();
  for (auto& f : lowpass_) f.reset();
  have_filtered_ = false;
  theta_unwrapped_ = 0.0;
  t_prev_s_ = 0.0;
  filtered_prev_ = kNanPose2;
  out_.detections.clear();
  for (auto& l : out_.legs) l = LegEstimate{kNanPose2, LegSource::kLost, 0, kNanVec3};
  out_.P_hc_raw = out_.P_hc_filtered = out_.P_ankles_raw = kNanPose2;
  out_.person_velocity = kNanVec3;
  ankle_offset_ = {Vec2::Zero(), Vec2::Zero()};
}

const FusionOutput& LegFusion::update(double t_s, std::span<const TagPose> poses,
                                      const Pose2* X_odom_body) {
  out_.t_s = t_s;
  // legs_in_odom: the leg filters run in the odom frame; fixes go in, states come out through
  // the robot's pose at this time.
  const bool odom = sw_.legs_in_odom && X_odom_body != nullptr && is_finite(*X_odom_body);
  const Pose2 X_ob = odom ? *X_odom_body : Pose2{0.0, 0.0, 0.0};
  const Pose2 X_bo = inverse(X_ob);
  auto to_body = [&](const Pose2& z) { return odom ? compose(X_bo, z) : z; };
  auto vel_to_body = [&](const Vec3& v) {
    if (!odom) return v;
    const Vec2 v_body = transform_point({0.0, 0.0, X_bo.theta}, v.head<2>());  // rotation only
    return Vec3(v_body.x(), v_body.y(), v.z());
  };
  out_.detections.clear();
  std::array<LegTick, 2> ticks{};

  // The reference for flip rejection: the leg's predicted state, if recent.
  std::array<Pose2, 2> reference{};
  std::array<bool, 2> have_reference{false, false};
  for (std::size_t l = 0; l < 2; ++l) {
    if (sw_.kalman) {
      kalman_[l].predict(t_s);
      if (kalman_[l].initialised() && !kalman_[l].beyond_horizon(t_s)) {
        reference[l] = to_body(kalman_[l].state());
        have_reference[l] = true;
      }
    } else if (windows_[l].size() > 0 && t_s - windows_[l].t(0) < occlusion_.delta1_s) {
      reference[l] = windows_[l].z(0);
      have_reference[l] = true;
    }
  }

  for (const TagPose& pose : poses) {
    DetectionRecord rec;
    rec.camera = pose.detection.camera;
    rec.tag_id = pose.detection.tag_id;
    rec.decision_margin = pose.detection.decision_margin;
    const TagAssignment a = assign_tag(pose.detection.tag_id, cfg_.tags);
    rec.leg = a.leg;
    const bool camera_ok =
        pose.detection.camera >= 0 && pose.detection.camera < static_cast<int>(X_body_cam_.size());
    if (camera_ok && pose.n_solutions > 0) {
      const auto cam = static_cast<std::size_t>(pose.detection.camera);
      rec.X_body_tag = X_body_cam_[cam] * pose.solutions[0].X_cam_tag;  // Eq. 2
      rec.reproj_err_px = pose.solutions[0].reproj_err_px;
    }
    if (a.leg == Leg::kNone) {
      rec.verdict = DetectionVerdict::kUnknownId;
    } else if (!camera_ok || pose.n_solutions <= 0) {
      rec.verdict = DetectionVerdict::kNoSolution;
    } else {
      const auto l = static_cast<std::size_t>(a.leg);
      // The paper takes IPPE's best solution only; the improved method rejects the flip.
      const int s =
          sw_.reject_flip ? select_solution(pose, have_reference[l] ? &reference[l] : nullptr) : 0;
      if (s < 0) {
        rec.verdict = DetectionVerdict::kFlipRejected;
      } else {
        const auto cam = static_cast<std::size_t>(pose.detection.camera);
        rec.solution = s;
        rec.X_body_tag = X_body_cam_[cam] * pose.solutions[static_cast<std::size_t>(s)].X_cam_tag;
        rec.reproj_err_px = pose.solutions[static_cast<std::size_t>(s)].reproj_err_px;
        // Eq. 2: outlier rejection by the detection region R1.
        if (!in_detection_region(rec.X_body_tag.translation(), cfg_.detection_region,
                                 cfg_.side_sign())) {
          rec.verdict = DetectionVerdict::kOutsideRegion;
        } else if (ticks[l].n < static_cast<int>(ticks[l].records.size())) {
          rec.verdict = DetectionVerdict::kUsed;
          rec.used = true;
          ticks[l].records[static_cast<std::size_t>(ticks[l].n++)] =
              static_cast<int>(out_.detections.size());
        }
      }
    }
    out_.detections.push_back(rec);
  }

  if (sw_.leg_consistency && cfg_.fusion.min_leg_separation_m > 0.0) {
    separate_legs(ticks, poses, reference, have_reference);
  }

  // This tick's fix per leg.
  std::array<Pose2, 2> fix{};
  std::array<bool, 2> have_fix{false, false};
  for (std::size_t l = 0; l < 2; ++l) {
    Vec3 calf_axis = Vec3::UnitZ();
    have_fix[l] = fuse_leg_measurement(static_cast<Leg>(l), ticks[l], poses, fix[l], calf_axis);
    // The ankle lies ankle_below_tag_m down the calf axis from the attachment. Only the
    // sagittal lean is followed (the shank's swing about the knee, along the leg's own
    // heading): a leg whose top leans forward by the shank angle alpha has its ankle
    // sin(alpha) x length behind the tag point. The frontal-plane lean is a few degrees in
    // gait and, seen from the side, mostly the fix's noise.
    if (have_fix[l] && calf_axis.allFinite() && calf_axis.z() > 0.1) {
      const Vec2 fwd(std::cos(fix[l].theta), std::sin(fix[l].theta));
      ankle_offset_[l] = -cfg_.person.ankle_below_tag_m * calf_axis.head<2>().dot(fwd) * fwd;
    }
  }

  std::array<LegEstimate, 2>& legs = out_.legs;
  if (sw_.kalman) {
    for (std::size_t l = 0; l < 2; ++l) {
      LegEstimate& e = legs[l];
      e.n_used = ticks[l].n;
      e.source = LegSource::kLost;
      if (have_fix[l]) {
        const LegKalman::UpdateResult r =
            kalman_[l].update(t_s, odom ? compose(X_ob, fix[l]) : fix[l]);
        if (r == LegKalman::UpdateResult::kGated) {
          // A gated fix counts as rejected.
          for (int k = 0; k < ticks[l].n; ++k) {
            DetectionRecord& rec = out_.detections[static_cast<std::size_t>(
                ticks[l].records[static_cast<std::size_t>(k)])];
            rec.used = false;
            rec.verdict = DetectionVerdict::kGated;
          }
          e.n_used = 0;
          have_fix[l] = false;
        } else {
          e.source = LegSource::kDetected;
        }
      }
    }
    for (std::size_t l = 0; l < 2; ++l) {
      LegEstimate& e = legs[l];
      const std::size_t o = 1 - l;
      // With legs_in_odom the velocity is the leg's ground velocity in body axes.
      if (e.source == LegSource::kDetected) {
        e.z = to_body(kalman_[l].state());
        e.velocity = vel_to_body(kalman_[l].velocity());
      } else if (!kalman_[l].initialised()) {
        e = LegEstimate{kNanPose2, LegSource::kLost, 0, kNanVec3};
      } else if (!kalman_[l].beyond_horizon(t_s)) {
        e.z = to_body(kalman_[l].state());
        e.velocity = vel_to_body(kalman_[l].velocity());
        e.source = LegSource::kPredicted;
      } else if (legs[o].source == LegSource::kDetected) {
        // Missing beyond the prediction horizon with the other leg seen: the user has
        // stopped (eq. 10's first rule).
        e.z = standing_beside(static_cast<Leg>(l), to_body(kalman_[o].state()),
                              occlusion_.standing_width_m);
        e.velocity = Vec3::Zero();
        e.source = LegSource::kStanding;
      } else {
        e.z = to_body(kalman_[l].state());  // the prediction stopped at the horizon
        e.velocity = Vec3::Zero();
        e.source = LegSource::kHeld;
      }
    }
  } else {
    // Eqs. 9-10, the paper's rule table.
    for (std::size_t l = 0; l < 2; ++l) {
      if (have_fix[l]) windows_[l].add(t_s, fix[l]);
    }
    for (std::size_t l = 0; l < 2; ++l) {
      LegEstimate& e = legs[l];
      e.n_used = ticks[l].n;
      e.velocity = kNanVec3;
      if (have_fix[l]) {
        e.z = fix[l];
        e.source = LegSource::kDetected;
        continue;
      }
      const std::size_t o = 1 - l;
      const LegStateResult r = compensate_missing_leg(static_cast<Leg>(l), windows_[l], t_s,
                                                      have_fix[o] ? &fix[o] : nullptr, occlusion_);
      e.source = r.source;
      e.z = r.source == LegSource::kLost ? kNanPose2 : r.z;
    }
  }

  const std::array<bool, 2> leg_yaw_observed{have_fix[0] && yaw_observable(ticks[0]),
                                             have_fix[1] && yaw_observable(ticks[1])};
  out_.yaw_observed = leg_yaw_observed[0] || leg_yaw_observed[1];

  // Eq. 11: the point-foot model, P_hc = (z_l + z_r) / 2.
  const Pose2& zl = legs[0].z;
  const Pose2& zr = legs[1].z;
  if (cfg_.fusion.single_leg) {
    // Bench Test 2: one tag on a fixture stands for the person; P_hc is its leg frame. There
    // is no right leg: a detection of one of its ids is false (a reflection, a misread code)
    // and must not bring a midpoint with a phantom leg.
    out_.P_hc_raw = legs[0].source != LegSource::kLost ? zl : kNanPose2;
  } else if (legs[0].source != LegSource::kLost && legs[1].source != LegSource::kLost) {
    out_.P_hc_raw.x = 0.5 * (zl.x + zr.x);
    out_.P_hc_raw.y = 0.5 * (zl.y + zr.y);
    // The paper's arithmetic mean of theta; the improved method's circular mean (the bisector
    // of the two headings; for exactly opposite headings, the left leg's heading).
    out_.P_hc_raw.theta = sw_.circular_mean
                              ? wrap_angle(zl.theta + 0.5 * wrap_angle(zr.theta - zl.theta))
                              : 0.5 * (zl.theta + zr.theta);
  } else {
    out_.P_hc_raw = kNanPose2;
  }
  legs[0].p_ankle_offset = ankle_offset_[0];
  legs[1].p_ankle_offset = ankle_offset_[1];
  out_.P_ankles_raw = out_.P_hc_raw;
  // A bench fixture's single tag is not on a calf: nothing to follow down.
  if (sw_.track_ankles && !cfg_.fusion.single_leg && is_finite(out_.P_hc_raw)) {
    const Vec2 mid = 0.5 * (ankle_offset_[0] + ankle_offset_[1]);
    out_.P_ankles_raw.x += mid.x();
    out_.P_ankles_raw.y += mid.y();
  }
  // The tracker's heading fix (yaw_observed): with one leg's yaw observed (two tags or two
  // cameras) and the other's a single tag's or a prediction that disagrees with it by more
  // than two walking calves do, the observed leg's yaw, not the bisector: the other is then
  // most likely a single tag's flipped solve (one read -62 deg beside an observed -6 deg on
  // paper-path, and the bisector turned the robot's cameras off a walking user:
  // docs/improved-method.md).
  if (is_finite(out_.P_ankles_raw) && leg_yaw_observed[0] != leg_yaw_observed[1] &&
      std::abs(wrap_angle(zl.theta - zr.theta)) > kLegYawDisagreementRad) {
    out_.P_ankles_raw.theta = legs[leg_yaw_observed[0] ? 0 : 1].z.theta;
  }

  // Low-pass, theta unwrapped before filtering.
  if (is_finite(out_.P_hc_raw)) {
    theta_unwrapped_ =
        have_filtered_ ? unwrap_near(out_.P_hc_raw.theta, theta_unwrapped_) : out_.P_hc_raw.theta;
    Pose2 f{lowpass_[0].filter(out_.P_hc_raw.x), lowpass_[1].filter(out_.P_hc_raw.y),
            lowpass_[2].filter(theta_unwrapped_)};
    const double dt = t_s - t_prev_s_;
    // Person velocity: the legs' Kalman velocities averaged, else the filtered P_hc's
    // backward difference.
    if (sw_.kalman) {
      out_.person_velocity = (legs[0].velocity.allFinite() && legs[1].velocity.allFinite())
                                 ? Vec3(0.5 * (legs[0].velocity + legs[1].velocity))
                                 : kNanVec3;
    } else if (have_filtered_ && dt > 0.0) {
      out_.person_velocity = Vec3((f.x - filtered_prev_.x) / dt, (f.y - filtered_prev_.y) / dt,
                                  (f.theta - filtered_prev_.theta) / dt);
    } else {
      out_.person_velocity = kNanVec3;
    }
    filtered_prev_ = f;  // theta kept unwrapped for the difference
    have_filtered_ = true;
    out_.P_hc_filtered = {f.x, f.y, wrap_angle(f.theta)};
  } else {
    out_.P_hc_filtered = kNanPose2;
    out_.person_velocity = kNanVec3;
  }
  t_prev_s_ = t_s;
  return out_;
}

}  // namespace canefollow
