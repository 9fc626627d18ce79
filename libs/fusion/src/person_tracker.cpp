#include "canefollow/fusion/person_tracker.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace canefollow {

PersonTracker::PersonTracker(const TrackerConfig& cfg, bool heading_from_walking)
    : cfg_(cfg), heading_from_walking_(heading_from_walking) {}

void PersonTracker::reset() noexcept {
  initialised_ = false;
  standing_ = false;
  maneuver_ = false;
  innovation_mean_.setZero();
  fix_head_ = fix_count_ = 0;
  feet_head_ = feet_count_ = 0;
  foot_head_ = {0, 0};
  foot_count_ = {0, 0};
  planted_ = false;
  gated_in_a_row_ = 0;
  have_yaw_ = false;
  yaw_from_observed_ = false;
  have_calf_ = false;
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

void PersonTracker::coast_factors(double dt_s, double& a, double& b) const noexcept {
  a = std::max(0.0, dt_s);
  b = 1.0;
  if (!(cfg_.coast_after_s > 0.0) || !(a > cfg_.coast_after_s)) return;
  const double e = std::exp(-(a - cfg_.coast_after_s) / cfg_.coast_tau_s);
  a = cfg_.coast_after_s + cfg_.coast_tau_s * (1.0 - e);
  b = e;
}

Vec2 PersonTracker::velocity_at(double t_s) const noexcept {
  double a = 0.0, b = 1.0;
  coast_factors(t_s - t_s_, a, b);
  return b * x_.tail<2>();
}

double PersonTracker::walking_weight() const noexcept {
  if (!heading_from_walking_) return have_yaw_ ? 0.0 : 1.0;
  if (!have_yaw_) return 1.0;
  // Blend from the calf yaw (standing) to the walking direction (walking).
  const double span = std::max(1e-6, cfg_.heading_full_speed_mps - cfg_.heading_min_speed_mps);
  return std::clamp((x_.tail<2>().norm() - cfg_.heading_min_speed_mps) / span, 0.0, 1.0);
}

double PersonTracker::heading() const noexcept {
  const double walk = std::atan2(x_(3), x_(2));
  if (!have_yaw_) return walk;
  const double w = walking_weight();
  const double h = wrap_angle(yaw_lp_rad_ + w * wrap_angle(walk - yaw_lp_rad_));
  // In a turn the walking direction lags the calves: beyond the band of the gait's calf swing
  // the heading is held at the band's edge about the calves' yaw (walking share w of it).
  const double band_rad = deg_to_rad(cfg_.heading_calf_band_deg);
  if (!(band_rad > 0.0) || !have_calf_ || t_s_ - calf_t_s_ > kCalfFreshS) return h;
  const double d = wrap_angle(h - calf_yaw_rad_);
  const double excess = std::abs(d) - band_rad;
  if (!(excess > 0.0)) return h;
  return wrap_angle(h - w * std::copysign(excess, d));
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
  // After a gap longer than coast_after_s the prediction is the coasted one.
  double coast_a = 0.0, coast_b = 1.0;
  coast_factors(t_s - t_prev, coast_a, coast_b);
  const Eigen::Vector4d x_coasted(x_(0) + coast_a * x_(2), x_(1) + coast_a * x_(3), coast_b * x_(2),
                                  coast_b * x_(3));
  predict_to(t_s, maneuver_ ? cfg_.maneuver_gain : 1.0);
  if (coast_b < 1.0) x_ = x_coasted;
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
  if (std::isfinite(z.theta) && yaw_observed && cfg_.heading_calf_band_deg > 0.0) {
    if (!have_calf_ || t_s - calf_t_s_ > kCalfFreshS) {
      calf_yaw_rad_ = z.theta;
    } else if (t_s > calf_t_s_) {
      const double a = 1.0 - std::exp(-(t_s - calf_t_s_) / cfg_.heading_calf_tau_s);
      calf_yaw_rad_ = wrap_angle(calf_yaw_rad_ + a * wrap_angle(z.theta - calf_yaw_rad_));
    }
    have_calf_ = true;
    calf_t_s_ = t_s;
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

bool PersonTracker::observe_feet(double t_s, double faster_leg_speed_mps) noexcept {
  if (!(cfg_.feet_window_s > 0.0) || !std::isfinite(t_s)) return false;
  feet_[feet_head_] = {t_s, std::isfinite(faster_leg_speed_mps)
                                ? std::abs(faster_leg_speed_mps)
                                : std::numeric_limits<double>::infinity()};
  feet_head_ = (feet_head_ + 1) % kFixes;
  if (feet_count_ < kFixes) ++feet_count_;
  if (!initialised_) return false;
  double max_mps = 0.0;
  bool covers_window = false;
  for (std::size_t k = 0; k < feet_count_; ++k) {
    const FeetSample& f = feet_[(feet_head_ + kFixes - 1 - k) % kFixes];
    if (t_s - f.t_s > cfg_.feet_window_s) {
      covers_window = true;
      break;
    }
    max_mps = std::max(max_mps, f.speed_mps);
  }
  if (!covers_window || !std::isfinite(max_mps)) return false;
  const double cap_mps = cfg_.feet_speed_gain * max_mps;
  const double v_mps = x_.tail<2>().norm();
  if (!(v_mps > cap_mps)) return false;
  x_.tail<2>() *= cap_mps / v_mps;
  return true;
}

bool PersonTracker::foot_still(std::size_t leg, double t_s) const noexcept {
  const std::size_t n = foot_count_[leg];
  if (n == 0) return false;
  const auto& ring = foot_[leg];
  const FootSample& newest = ring[(foot_head_[leg] + kFixes - 1) % kFixes];
  if (t_s - newest.t_s > kPlantEvidenceS) return false;
  for (std::size_t k = 1; k < n; ++k) {
    const FootSample& f = ring[(foot_head_[leg] + kFixes - 1 - k) % kFixes];
    if ((f.p - newest.p).norm() > cfg_.plant_distance_m) return false;
    if (newest.t_s - f.t_s >= cfg_.plant_window_s) return true;  // the window is covered
  }
  return false;
}

bool PersonTracker::observe_stance(double t_s, const Vec2& p_odom_left,
                                   const Vec2& p_odom_right) noexcept {
  if (!(cfg_.plant_window_s > 0.0) || !std::isfinite(t_s)) return false;
  const std::array<const Vec2*, 2> feet{&p_odom_left, &p_odom_right};
  for (std::size_t l = 0; l < 2; ++l) {
    if (!feet[l]->allFinite()) continue;
    foot_[l][foot_head_[l]] = {t_s, Eigen::Vector2d(feet[l]->x(), feet[l]->y())};
    foot_head_[l] = (foot_head_[l] + 1) % kFixes;
    if (foot_count_[l] < kFixes) ++foot_count_[l];
  }
  const double dt = t_s - stance_t_s_;
  stance_t_s_ = t_s;
  planted_ = initialised_ && foot_still(0, t_s) && foot_still(1, t_s);
  if (!planted_) return false;
  // Both feet stand: the person does not move. The midpoint of the feet's newest points.
  const Eigen::Vector2d mid = 0.5 * (foot_[0][(foot_head_[0] + kFixes - 1) % kFixes].p +
                                     foot_[1][(foot_head_[1] + kFixes - 1) % kFixes].p);
  x_.tail<2>().setZero();
  if (dt > 0.0) x_.head<2>() += (1.0 - std::exp(-dt / cfg_.plant_tau_s)) * (mid - x_.head<2>());
  // The heading blends to the calf yaw at zero speed: that change is no turn, and a person on
  // two planted feet does not turn.
  heading_prev_rad_ = heading();
  heading_rate_radps_ = 0.0;
  return true;
}

Pose2 PersonTracker::pose_at(double t_s) const noexcept {
  if (!initialised_) {
    return kNanPose2;
  }
  const double dt = std::max(0.0, t_s - t_s_);
  double a = 0.0, b = 1.0;
  coast_factors(dt, a, b);
  // The walking direction's lag on a turn: led by its rate (the calf yaw's share is not).
  const double lead_s = walking_weight() * cfg_.heading_lead_s;
  return {x_(0) + a * x_(2), x_(1) + a * x_(3),
          wrap_angle(heading() + (dt + lead_s) * heading_rate_radps_)};
}

}  // namespace canefollow
