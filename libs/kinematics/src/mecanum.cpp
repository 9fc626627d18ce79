#include "canefollow/kinematics/mecanum.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "canefollow/config/config.hpp"
#include "canefollow/geometry/require.hpp"

namespace canefollow {

bool is_finite(const BodyTwist& v) {
  return std::isfinite(v.vx_mps) && std::isfinite(v.vy_mps) && std::isfinite(v.wz_radps);
}

MecanumKinematics::MecanumKinematics(double wheel_radius_m, double a_plus_b_m)
    : r_m_(wheel_radius_m), k_m_(a_plus_b_m) {
  require_positive("base.wheel_radius_m", wheel_radius_m);
  require_positive("base.a_plus_b_m", a_plus_b_m);
  // Eq. 12: w = 1/r * M * [vx, vy, wz]; rows rear-right, rear-left, front-left, front-right
  // (enum Wheel), i.e. ros2_controllers' RR = vx - vy + (a+b) wz, RL = vx + vy - (a+b) wz,
  // FL = vx - vy - (a+b) wz, FR = vx + vy + (a+b) wz (all over r).
  ik_ << 1.0, -1.0, k_m_,  //
      1.0, 1.0, -k_m_,     //
      1.0, -1.0, -k_m_,    //
      1.0, 1.0, k_m_;
  ik_ /= r_m_;
  // The least-squares inverse of eq. 12. The columns of M, c1 = [1 1 1 1],
  // c2 = [-1 1 -1 1], c3 = (a+b) [1 -1 -1 1], are mutually orthogonal, so
  // M^T M = diag(4, 4, 4 (a+b)^2) and pinv(M / r) = r (M^T M)^-1 M^T:
  //   vx = r/4 (w1 + w2 + w3 + w4), vy = r/4 (-w1 + w2 - w3 + w4),
  //   wz = r / (4 (a+b)) (w1 - w2 - w3 + w4).
  fk_ << 1.0, 1.0, 1.0, 1.0,  //
      -1.0, 1.0, -1.0, 1.0,   //
      1.0 / k_m_, -1.0 / k_m_, -1.0 / k_m_, 1.0 / k_m_;
  fk_ *= 0.25 * r_m_;
}

MecanumKinematics::MecanumKinematics(const BaseConfig& base)
    : MecanumKinematics(base.wheel_radius_m, base.a_plus_b_m) {}

WheelSpeeds MecanumKinematics::inverse(const BodyTwist& v) const noexcept {
  if (!is_finite(v)) return WheelSpeeds{};
  const Eigen::Vector4d w = ik_ * Eigen::Vector3d(v.vx_mps, v.vy_mps, v.wz_radps);
  return {w[0], w[1], w[2], w[3]};
}

BodyTwist MecanumKinematics::forward(const WheelSpeeds& w) const noexcept {
  const Eigen::Vector3d v = fk_ * Eigen::Vector4d(w[0], w[1], w[2], w[3]);
  return {v[0], v[1], v[2]};
}

SaturatedCommand MecanumKinematics::saturate(const BodyTwist& v,
                                             double max_wheel_radps) const noexcept {
  SaturatedCommand out;
  if (!is_finite(v) || !std::isfinite(max_wheel_radps) || max_wheel_radps <= 0.0) {
    out.scale = 0.0;
    return out;
  }
  const WheelSpeeds w = inverse(v);
  double w_max = 0.0;
  for (double wi : w) {
    // Overflowing inputs (finite but ~1e308) give inf or NaN wheels: scale them to zero.
    w_max = std::isfinite(wi) ? std::max(w_max, std::abs(wi)) : HUGE_VAL;
  }
  out.scale = (w_max > max_wheel_radps) ? max_wheel_radps / w_max : 1.0;
  // The logged twist is the scaled one and the wheels are its inverse kinematics, so the
  // body command in the log is exactly the one sent (the clamp only removes rounding).
  out.twist = {out.scale * v.vx_mps, out.scale * v.vy_mps, out.scale * v.wz_radps};
  out.wheels = inverse(out.twist);
  for (double& wi : out.wheels) wi = std::clamp(wi, -max_wheel_radps, max_wheel_radps);
  return out;
}

}  // namespace canefollow
