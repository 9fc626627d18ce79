#pragma once
// Streaming error statistics for trial summaries (spec/interfaces.md, summary.json): constant
// memory whatever the trial length.
#include <cstddef>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

/// Summary of pose errors: mean absolute x, y (m) and theta (deg), mean Euclidean xy error
/// (m) and RMS of each component.
struct ErrorStats {
  std::size_t samples = 0;
  double x_mean_abs_m = 0.0;
  double y_mean_abs_m = 0.0;
  double theta_mean_abs_deg = 0.0;
  double xy_mean_m = 0.0;
  double x_rms_m = 0.0;
  double y_rms_m = 0.0;
  double theta_rms_deg = 0.0;
};

/// Accumulates errors e = (ex, ey, etheta); samples with a non-finite component are skipped
/// (and counted in skipped()).
class ErrorAccumulator {
 public:
  void add(double ex_m, double ey_m, double etheta_rad);
  void add(const Pose2& e) { add(e.x, e.y, e.theta); }
  ErrorStats stats() const;
  std::size_t skipped() const { return skipped_; }

 private:
  std::size_t n_ = 0;
  std::size_t skipped_ = 0;
  double sum_abs_x_ = 0.0, sum_abs_y_ = 0.0, sum_abs_theta_ = 0.0, sum_xy_ = 0.0;
  double sum_sq_x_ = 0.0, sum_sq_y_ = 0.0, sum_sq_theta_ = 0.0;
};

/// Error of the person's pose against the following target, both in the body frame:
/// e = target - pose, theta wrapped to (-pi, pi] (spec/system.md section 4).
Pose2 following_error(const Pose2& target_body, const Pose2& pose_body);

}  // namespace canefollow
