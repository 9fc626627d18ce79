#include "canefollow/fusion/person_tracker.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace canefollow {

PersonTracker::PersonTracker(const TrackerConfig& cfg, bool heading_from_walking)
    : cfg_(cfg), heading_from_walking_(heading_from_walking) {}

void PersonTracker::reset() noexcept {
  initialised_ = false;
  standing_ = false;
  maneuver_ = false;
  innovation_mean_.setZero();
  fix_head_ = fix_count_ = 0;
  gated_in_a_row_ = 0;
  have_yaw_ = false;
  yaw_from_observed_ = false;
  heading_rate_radps_ = 0.0;
}

void PersonTracker::predict_to(double t_s, double q_gain) noexcept {
  const double dt = t_s - t_s_;
  if (!(dt > 0.0)) return;
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = F(1, 3) = dt;
  // White-acceleration noise of spectral density q = sigma_a^2 per axis.
  const double q = q_gain * cfg_.accel_noise_mps2 * cfg_.accel_noise_mps2;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Q(0, 0) = Q(1, 1) = q * dt * dt * dt / 3.0;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = q * dt * dt / 2.0;
  Q(2, 2) = Q(3, 3) = q * dt;
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
  t_s_ = t_s;
}

double PersonTracker::heading() const noexcept {
  const double speed = x_.tail<2>().norm();
  const double walk = std::atan2(x_(3), x_(2));
  if (!heading_from_walking_) return have_yaw_ ? yaw_lp_rad_ : walk;
  if (!have_yaw_) return walk;
  // Blend from the calf yaw (standing) to the walking direction (walking).
  const double span = std::max(1e-6, cfg_.heading_full_speed_mps - cfg_.heading_min_speed_mps);
  const double w = std::clamp((speed - cfg_.heading_min_speed_mps) / span, 0.0, 1.0);
  return wrap_angle(yaw_lp_rad_ + w * wrap_angle(walk - yaw_lp_rad_));
}

bool PersonTracker::recent_fixes_still(double t_s, const Eigen::Vector2d& z) const noexcept {
  bool covers_window = false;
  for (std::size_t k = 0; k < fix_count_; ++k) {
    const Fix& f = fixes_[(fix_head_ + kFixes - 1 - k) % kFixes];
    if (t_s - f.t_s > cfg_.stand_window_s) {
      covers_window = true;
      break;
    }
    if ((f.p - z).norm() > cfg_.stand_distance_m) return false;
  }
  return covers_window;
}

bool PersonTracker::update(double t_s, const Pose2& z, bool yaw_observed) noexcept {
  if (!std::isfinite(z.x) || !std::isfinite(z.y) || !std::isfinite(t_s)) return false;
  const Eigen::Vector2d zp(z.x, z.y);
  standing_ = initialised_ && recent_fixes_still(t_s, zp);
  fixes_[fix_head_] = {t_s, zp};
  fix_head_ = (fix_head_ + 1) % kFixes;
  if (fix_count_ < kFixes) ++fix_count_;
  const double r2 = cfg_.meas_noise_m * cfg_.meas_noise_m;
  if (!initialised_) {
    x_ << z.x, z.y, 0.0, 0.0;
    P_ = Eigen::Vector4d(r2, r2, 1.0, 1.0).asDiagonal();
    t_s_ = t_s;
    initialised_ = true;
    gated_in_a_row_ = 0;
    if (std::isfinite(z.theta)) {
      yaw_lp_rad_ = z.theta;
      have_yaw_ = true;
      yaw_from_observed_ = yaw_observed;
    }
    heading_prev_rad_ = heading();
    heading_rate_radps_ = 0.0;
    return true;
  }
  const double t_prev = t_s_;
  predict_to(t_s, maneuver_ ? cfg_.maneuver_gain : 1.0);
  const double dt = t_s - t_prev;
  const Eigen::Vector2d innovation(z.x - x_(0), z.y - x_(1));
  if (dt > 0.0 && innovation.norm() <= cfg_.gate_m) {
    innovation_mean_ +=
        (1.0 - std::exp(-dt / cfg_.maneuver_tau_s)) * (innovation - innovation_mean_);
    maneuver_ = innovation_mean_.norm() > cfg_.maneuver_bias_m;
  }
  if (innovation.norm() > cfg_.gate_m) {
    if (++gated_in_a_row_ >= cfg_.reinit_after_gated) {
      initialised_ = false;
      return update(t_s, z);
    }
    return false;
  }
  gated_in_a_row_ = 0;
  // Position measurement: H = [I 0].
  const Eigen::Matrix2d S = P_.topLeftCorner<2, 2>() + r2 * Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 4, 2> K = P_.leftCols<2>() * S.inverse();
  x_ += K * innovation;
  P_ = (Eigen::Matrix4d::Identity() - K * Eigen::Matrix<double, 2, 4>::Identity()) * P_;
  P_ = 0.5 * (P_ + P_.transpose());
  if (standing_ && dt > 0.0) {
    // The person stands: stop coasting and settle on the fixes.
    const double a = 1.0 - std::exp(-dt / cfg_.stand_tau_s);
    x_.head<2>() += a * (zp - x_.head<2>());
    x_.tail<2>() *= 1.0 - a;
  }
  // The calf yaw: a single tag's ambiguous yaw (it drifts opposite to the robot's own turn, so
  // turning after it beside a standing user feeds the drift) only until an observed one.
  bool yaw_replaced = false;
  if (std::isfinite(z.theta) && dt > 0.0 && (yaw_observed || !yaw_from_observed_)) {
    if (!have_yaw_ || (yaw_observed && !yaw_from_observed_)) {
      yaw_lp_rad_ = z.theta;
      have_yaw_ = true;
      yaw_replaced = true;
    } else {
      const double a = 1.0 - std::exp(-dt / cfg_.yaw_tau_s);
      yaw_lp_rad_ = wrap_angle(yaw_lp_rad_ + a * wrap_angle(z.theta - yaw_lp_rad_));
    }
    yaw_from_observed_ = yaw_from_observed_ || yaw_observed;
  }
  if (dt > 0.0) {
    const double h = heading();
    if (!yaw_replaced) {  // a replaced yaw is not a turn
      const double rate = wrap_angle(h - heading_prev_rad_) / dt;
      const double a = 1.0 - std::exp(-dt / cfg_.yaw_tau_s);
      heading_rate_radps_ += a * (rate - heading_rate_radps_);
    }
    heading_prev_rad_ = h;
  }
  return true;
}

Pose2 PersonTracker::pose_at(double t_s) const noexcept {
  if (!initialised_) {
    const double nan = std::nan("");
    return {nan, nan, nan};
  }
  const double dt = std::max(0.0, t_s - t_s_);
  return {x_(0) + dt * x_(2), x_(1) + dt * x_(3), wrap_angle(heading() + dt * heading_rate_radps_)};
}

}  // namespace canefollow
