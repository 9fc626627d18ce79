#include "canefollow/runtime/frame_detector.hpp"

#include <algorithm>
#include <cmath>

#include "canefollow/fusion/tag_to_leg.hpp"

namespace canefollow {

TrackingSettings tracking_settings(const Config& cfg) {
  TrackingSettings s;
  s.full_search_hz = cfg.detector.full_search_hz;
  s.window_px = cfg.detector.window_px;
  s.lost_after_s = resolve(cfg.fusion.kalman, cfg.method) ? cfg.fusion.kf.max_predict_s
                                                          : 1e-3 * cfg.fusion.delta1_ms;
  return s;
}

LegTarget leg_target_shape(const Config& cfg) {
  // |p_tag_leg| is the same for both slots and both sides (a rotation and a mirror keep it).
  const double axis_to_tag_m = X_tag_leg(TagSlot::kFirst, false, cfg.person.calf_radius_m,
                                         cfg.attachment.l_t_m, cfg.attachment.d_t_m)
                                   .translation()
                                   .norm();
  const double half_diagonal_m = cfg.tags.size_m * std::sqrt(0.5);
  LegTarget t;
  t.radius_m = axis_to_tag_m + half_diagonal_m + kLegTargetMarginM;
  t.half_height_m = half_diagonal_m + kLegTargetMarginM;
  return t;
}

FrameDetector::FrameDetector(const Config& cfg) : cfg_(cfg), shape_(leg_target_shape(cfg)) {
  if (resolve(cfg.detector.tracking, cfg.method)) {
    planner_.emplace(cfg.cameras, tracking_settings(cfg));
  }
  for (LegEstimate& l : legs_) l.z = Pose2{kNan, kNan, kNan};
  targets_.fill(shape_);
  frame_cameras_.reserve(16);
  per_frame_.reserve(16);
  jobs_.reserve(16);
  window_jobs_.reserve(16);
}

void FrameDetector::reset() {
  if (planner_) planner_->reset();
  for (LegEstimate& l : legs_)
    l = LegEstimate{Pose2{kNan, kNan, kNan}, LegSource::kLost, 0, Vec3::Constant(kNan)};
  targets_.fill(shape_);
  leg_tag_z_m_ = {kNan, kNan};
  t_legs_s_ = 0.0;
  robot_twist_ = BodyTwist{};
  skipped_frames_ = 0;
}

void FrameDetector::detect(double t_s, double latency_s, std::span<const CameraFrame> frames,
                           std::span<const double> camera_capture_s) {
  if (per_frame_.size() < frames.size()) per_frame_.resize(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) per_frame_[i].clear();
  const auto is_new = [&](const CameraFrame& f) {
    return f.camera < 0 || static_cast<std::size_t>(f.camera) >= camera_capture_s.size() ||
           f.t_capture_s > camera_capture_s[static_cast<std::size_t>(f.camera)];
  };
  const double t_frames_s = t_s - latency_s;
  if (planner_) {
    // The legs predicted to the frames' capture time, in the body frame then: their own
    // motion and the robot's since the fusion saw them.
    const double dt_s = std::clamp(t_frames_s - t_legs_s_, 0.0, 0.1);
    for (std::size_t k = 0; k < 2; ++k) {
      const LegEstimate& leg = legs_[k];
      LegTarget& target = targets_[k];
      if (!is_finite(leg.z) || !std::isfinite(leg_tag_z_m_[k])) {
        target.p_body_m = Vec3::Constant(kNan);
        continue;
      }
      const Vec2 p(leg.z.x, leg.z.y);
      // The robot's motion moves a still point in its frame by -(v + w x p).
      Vec2 v(-(robot_twist_.vx_mps - robot_twist_.wz_radps * p.y()),
             -(robot_twist_.vy_mps + robot_twist_.wz_radps * p.x()));
      if (leg.velocity.allFinite()) {
        v = legs_in_odom_ ? Vec2(v + leg.velocity.head<2>()) : Vec2(leg.velocity.head<2>());
      }
      if (!v.allFinite()) v = Vec2::Zero();
      const Vec2 q = p + dt_s * v;
      target.p_body_m = Vec3(q.x(), q.y(), leg_tag_z_m_[k]);
    }
    frame_cameras_.clear();
    for (const CameraFrame& f : frames) {
      if (f.has_image && is_new(f)) frame_cameras_.push_back(f.camera);
    }
    planner_->begin_tick(t_frames_s, targets_, frame_cameras_);
  }
  // The plans, on this thread and in frame order (frame_plan gives a camera's second frame
  // of the tick its windows); the detector calls go to the pool.
  jobs_.clear();
  window_jobs_.clear();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const CameraFrame& f = frames[i];
    if (!f.has_image || !is_new(f)) continue;
    if (!pool_) {
      std::optional<DetectorConfig> window;
      if (planner_) window = window_detector_config(cfg_.detector);
      pool_ = std::make_unique<DetectPool>(cfg_.tags.family, cfg_.detector, window,
                                           cfg_.detector.workers);
    }
    DetectJob job{&f.image, f.camera, CameraDetectionPlan{}, &per_frame_[i]};
    if (!planner_) {
      job.plan.full = true;
      jobs_.push_back(job);
      continue;
    }
    job.plan = planner_->frame_plan(f.camera);
    if (!job.plan.full && job.plan.n_windows == 0) {
      ++skipped_frames_;
      continue;
    }
    (job.plan.full ? jobs_ : window_jobs_).push_back(job);
  }
  jobs_.insert(jobs_.end(), window_jobs_.begin(), window_jobs_.end());
  if (pool_) pool_->run(jobs_);
}

int FrameDetector::threads() const {
  return pool_ ? pool_->threads() : 0;
}

std::span<const TagDetection> FrameDetector::detections(std::size_t i) const {
  if (i >= per_frame_.size()) return {};
  return per_frame_[i];
}

void FrameDetector::observe(double t_estimate_s, const FusionOutput& fused,
                            const std::array<double, 2>& leg_tag_z_m, const BodyTwist& robot_twist,
                            bool legs_in_odom) {
  if (!planner_) return;
  t_legs_s_ = t_estimate_s;
  legs_ = fused.legs;
  leg_tag_z_m_ = leg_tag_z_m;
  robot_twist_ = robot_twist;
  legs_in_odom_ = legs_in_odom;
  for (std::size_t k = 0; k < 2; ++k) {
    if (fused.legs[k].source == LegSource::kDetected) targets_[k].t_seen_s = t_estimate_s;
  }
}

}  // namespace canefollow
