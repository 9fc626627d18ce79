#pragma once
// Eqs. 9-10: each leg's sliding window of detections and the paper's occlusion rules.
#include <array>

#include "canefollow/fusion/types.hpp"

namespace canefollow {

/// Eq. 9: a leg's last two detections (time, state), newest first.
class LegWindow {
 public:
  void add(double t_s, const Pose2& z);
  void clear() { size_ = 0; }
  int size() const { return size_; }
  /// i = 0 is t_k (the newest), i = 1 is t_{k-1}.
  double t(int i) const { return t_[static_cast<std::size_t>(i)]; }
  const Pose2& z(int i) const { return z_[static_cast<std::size_t>(i)]; }

 private:
  std::array<double, 2> t_{};
  std::array<Pose2, 2> z_{};
  int size_ = 0;
};

struct OcclusionParams {
  double delta1_s = 0.100;         // eq. 10, delta1
  double delta2_s = 0.060;         // eq. 10, delta2
  double standing_width_m = 0.20;  // eq. 10, d
  bool wrap_angles = false;        // wrap the theta difference of the slope k (improved)
};

struct LegStateResult {
  Pose2 z;
  LegSource source = LegSource::kLost;
};

/// Eq. 10: the state of `leg`, missing at t_c_s, from its window. `other_detected` is the
/// other leg's state when the other leg was detected at t_c_s, else nullptr.
LegStateResult compensate_missing_leg(Leg leg, const LegWindow& window, double t_c_s,
                                      const Pose2* other_detected, const OcclusionParams& p);

/// The standing position of `leg` beside the other leg's state (eq. 10, first rule).
Pose2 standing_beside(Leg leg, const Pose2& other, double standing_width_m);

}  // namespace canefollow
