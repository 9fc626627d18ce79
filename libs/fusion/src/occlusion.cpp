#include "canefollow/fusion/occlusion.hpp"

namespace canefollow {

void LegWindow::add(double t_s, const Pose2& z) {  // Eq. 9
  t_[1] = t_[0];
  z_[1] = z_[0];
  t_[0] = t_s;
  z_[0] = z;
  if (size_ < 2) ++size_;
}

Pose2 standing_beside(Leg leg, const Pose2& other, double standing_width_m) {
  // The body frame has y to the left. Whichever side of the user the robot walks on
  // (side: left or right), the user faces roughly +x and the user's left leg is at +y of the
  // right leg, so the missing left leg is at the right leg's state + d along y and the
  // missing right leg at the left leg's state - d. Side only mirrors where the legs are
  // relative to the robot, not their order.
  const double sign = leg == Leg::kLeft ? 1.0 : -1.0;
  return {other.x, other.y + sign * standing_width_m, other.theta};
}

// Eq. 10.
LegStateResult compensate_missing_leg(Leg leg, const LegWindow& window, double t_c_s,
                                      const Pose2* other_detected, const OcclusionParams& p) {
  if (window.size() == 0) return {Pose2{}, LegSource::kLost};
  const Pose2& z_k = window.z(0);
  const double dT1 = t_c_s - window.t(0);
  if (dT1 >= p.delta1_s) {
    // The user has stopped: stand beside the other leg. That needs the other leg seen now;
    // with both legs missing each leg holds its own last state.
    if (other_detected != nullptr) {
      return {standing_beside(leg, *other_detected, p.standing_width_m), LegSource::kStanding};
    }
    return {z_k, LegSource::kHeld};
  }
  if (window.size() < 2) return {z_k, LegSource::kHeld};  // one past detection: hold it
  const Pose2& z_km1 = window.z(1);
  const double dT2 = window.t(0) - window.t(1);
  if (dT2 < p.delta2_s && dT2 > 0.0) {
    // k = (z(t_k) - z(t_{k-1})) / dT2. The paper writes z(t_{k-1}) + k dT1, which
    // extrapolates from the older sample; the evident intent is z(t_k) + k dT1.
    double dtheta = z_k.theta - z_km1.theta;
    if (p.wrap_angles) dtheta = wrap_angle(dtheta);
    Pose2 z{z_k.x + (z_k.x - z_km1.x) / dT2 * dT1, z_k.y + (z_k.y - z_km1.y) / dT2 * dT1,
            z_k.theta + dtheta / dT2 * dT1};
    if (p.wrap_angles) z.theta = wrap_angle(z.theta);
    return {z, LegSource::kExtrapolated};
  }
  // Otherwise hold z(t_k) (the paper writes z(t_{k-1}); same remark as above).
  return {z_k, LegSource::kHeld};
}

}  // namespace canefollow
