#include "canefollow/metrics/error_stats.hpp"

#include <cmath>

namespace canefollow {

void ErrorAccumulator::add(double ex_m, double ey_m, double etheta_rad) {
  if (!std::isfinite(ex_m) || !std::isfinite(ey_m) || !std::isfinite(etheta_rad)) {
    ++skipped_;
    return;
  }
  ++n_;
  sum_abs_x_ += std::abs(ex_m);
  sum_abs_y_ += std::abs(ey_m);
  sum_abs_theta_ += std::abs(etheta_rad);
  sum_xy_ += std::hypot(ex_m, ey_m);
  sum_sq_x_ += ex_m * ex_m;
  sum_sq_y_ += ey_m * ey_m;
  sum_sq_theta_ += etheta_rad * etheta_rad;
}

ErrorStats ErrorAccumulator::stats() const {
  ErrorStats s;
  s.samples = n_;
  if (n_ == 0) {
    const double nan = std::nan("");
    s.x_mean_abs_m = s.y_mean_abs_m = s.theta_mean_abs_deg = s.xy_mean_m = nan;
    s.x_rms_m = s.y_rms_m = s.theta_rms_deg = nan;
    return s;
  }
  const double n = static_cast<double>(n_);
  s.x_mean_abs_m = sum_abs_x_ / n;
  s.y_mean_abs_m = sum_abs_y_ / n;
  s.theta_mean_abs_deg = rad_to_deg(sum_abs_theta_ / n);
  s.xy_mean_m = sum_xy_ / n;
  s.x_rms_m = std::sqrt(sum_sq_x_ / n);
  s.y_rms_m = std::sqrt(sum_sq_y_ / n);
  s.theta_rms_deg = rad_to_deg(std::sqrt(sum_sq_theta_ / n));
  return s;
}

Pose2 following_error(const Pose2& target_body, const Pose2& pose_body) {
  return {target_body.x - pose_body.x, target_body.y - pose_body.y,
          wrap_angle(target_body.theta - pose_body.theta)};
}

}  // namespace canefollow
