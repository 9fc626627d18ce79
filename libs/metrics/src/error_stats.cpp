#include "canefollow/metrics/error_stats.hpp"

#include <algorithm>
#include <cmath>

#include "canefollow/metrics/latency_stats.hpp"

namespace canefollow {

ErrorAccumulator::ErrorAccumulator(std::size_t tail_capacity)
    : capacity_(tail_capacity == 0 ? 0
                                   : std::max<std::size_t>(2, tail_capacity & ~std::size_t{1})) {
  samples_.reserve(capacity_);
}

void ErrorAccumulator::add(double ex_m, double ey_m, double etheta_rad) {
  if (!std::isfinite(ex_m) || !std::isfinite(ey_m) || !std::isfinite(etheta_rad)) {
    ++skipped_;
    return;
  }
  const std::size_t index = n_;
  ++n_;
  const double xy = std::hypot(ex_m, ey_m);
  sum_abs_x_ += std::abs(ex_m);
  sum_abs_y_ += std::abs(ey_m);
  sum_abs_theta_ += std::abs(etheta_rad);
  sum_xy_ += xy;
  sum_sq_x_ += ex_m * ex_m;
  sum_sq_y_ += ey_m * ey_m;
  sum_sq_theta_ += etheta_rad * etheta_rad;
  sum_x_ += ex_m;
  sum_y_ += ey_m;
  sum_theta_ += etheta_rad;
  max_xy_ = std::max(max_xy_, xy);
  max_abs_theta_ = std::max(max_abs_theta_, std::abs(etheta_rad));
  if (capacity_ == 0 || index % stride_ != 0) return;
  if (samples_.size() == capacity_) {
    // Full: keep the samples 0, 2s, 4s, ... (every other one kept so far), within the reserve.
    for (std::size_t k = 0; 2 * k < samples_.size(); ++k) samples_[k] = samples_[2 * k];
    samples_.resize(capacity_ / 2);
    stride_ *= 2;
    if (index % stride_ != 0) return;
  }
  samples_.push_back(
      {static_cast<float>(ex_m), static_cast<float>(ey_m), static_cast<float>(etheta_rad)});
}

double p95_nearest_rank(std::vector<double>& values) {
  return quantile_nearest_rank(values, 0.95);
}

ErrorStats ErrorAccumulator::stats() const {
  ErrorStats s;
  s.samples = n_;
  if (n_ == 0) {
    s.x_mean_abs_m = s.y_mean_abs_m = s.theta_mean_abs_deg = s.xy_mean_m = kNan;
    s.x_rms_m = s.y_rms_m = s.theta_rms_deg = kNan;
    s.x_mean_m = s.y_mean_m = s.theta_mean_deg = kNan;
    s.xy_p95_m = s.xy_max_m = s.theta_p95_deg = s.theta_max_deg = kNan;
    s.xy_mean_offset_removed_m = kNan;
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
  s.x_mean_m = sum_x_ / n;
  s.y_mean_m = sum_y_ / n;
  s.theta_mean_deg = rad_to_deg(sum_theta_ / n);
  s.xy_max_m = max_xy_;
  s.theta_max_deg = rad_to_deg(max_abs_theta_);
  s.xy_p95_m = s.theta_p95_deg = s.xy_mean_offset_removed_m = kNan;
  if (!samples_.empty()) {
    std::vector<double> xy, theta;
    xy.reserve(samples_.size());
    theta.reserve(samples_.size());
    double sum_centred = 0.0;
    for (const auto& e : samples_) {
      xy.push_back(std::hypot(static_cast<double>(e[0]), static_cast<double>(e[1])));
      theta.push_back(std::abs(static_cast<double>(e[2])));
      sum_centred += std::hypot(static_cast<double>(e[0]) - s.x_mean_m,
                                static_cast<double>(e[1]) - s.y_mean_m);
    }
    s.xy_mean_offset_removed_m = sum_centred / static_cast<double>(samples_.size());
    s.xy_p95_m = p95_nearest_rank(xy);
    s.theta_p95_deg = rad_to_deg(p95_nearest_rank(theta));
  }
  return s;
}

PooledSignedMean pooled_signed_mean(const std::vector<ErrorStats>& trials) {
  PooledSignedMean m;
  double sx = 0.0, sy = 0.0, st = 0.0;
  for (const ErrorStats& s : trials) {
    if (s.samples == 0 || !std::isfinite(s.x_mean_m) || !std::isfinite(s.y_mean_m) ||
        !std::isfinite(s.theta_mean_deg))
      continue;
    const double n = static_cast<double>(s.samples);
    sx += n * s.x_mean_m;
    sy += n * s.y_mean_m;
    st += n * s.theta_mean_deg;
    m.samples += s.samples;
    ++m.trials;
  }
  if (m.samples == 0) {
    m.x_m = m.y_m = m.theta_deg = kNan;
    return m;
  }
  const double n = static_cast<double>(m.samples);
  m.x_m = sx / n;
  m.y_m = sy / n;
  m.theta_deg = st / n;
  return m;
}

Pose2 following_error(const Pose2& target_body, const Pose2& pose_body) {
  return {target_body.x - pose_body.x, target_body.y - pose_body.y,
          wrap_angle(target_body.theta - pose_body.theta)};
}

}  // namespace canefollow
