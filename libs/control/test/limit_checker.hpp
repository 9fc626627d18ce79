#pragma once
// Test helper: checks a stream of body commands against every limit of the CommandLimiter,
// from the finite differences of the outputs themselves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "canefollow/config/config.hpp"
#include "canefollow/kinematics/mecanum.hpp"

namespace canefollow {

// Checks one output against every limit, from the finite differences of the outputs (not the
// limiter's own state), and keeps the history.
class LimitChecker {
 public:
  LimitChecker(const LimitsConfig& lim, const BaseConfig& base)
      : lim_(lim), base_(base), kin_(base) {}
  void check(const BodyTwist& v, double dt) {
    ASSERT_TRUE(is_finite(v));
    const double tol = 1e-9;
    EXPECT_LE(std::hypot(v.vx_mps, v.vy_mps), lim_.max_speed_mps + tol);
    EXPECT_LE(std::abs(v.wz_radps), lim_.max_wz_radps + tol);
    for (double w : kin_.inverse(v)) EXPECT_LE(std::abs(w), base_.max_wheel_radps + tol);
    const BodyTwist a{(v.vx_mps - prev_v_.vx_mps) / dt, (v.vy_mps - prev_v_.vy_mps) / dt,
                      (v.wz_radps - prev_v_.wz_radps) / dt};
    EXPECT_LE(std::hypot(a.vx_mps, a.vy_mps), lim_.max_accel_mps2 * (1 + 1e-6) + tol);
    EXPECT_LE(std::abs(a.wz_radps), lim_.max_alpha_radps2 * (1 + 1e-6) + tol);
    const double jx = (a.vx_mps - prev_a_.vx_mps) / dt;
    const double jy = (a.vy_mps - prev_a_.vy_mps) / dt;
    const double jz = (a.wz_radps - prev_a_.wz_radps) / dt;
    EXPECT_LE(std::hypot(jx, jy), lim_.max_jerk_mps3 * (1 + 1e-6) + 1e-6);
    EXPECT_LE(std::abs(jz), lim_.max_angular_jerk_radps3 * (1 + 1e-6) + 1e-6);
    max_speed_seen = std::max(max_speed_seen, std::hypot(v.vx_mps, v.vy_mps));
    max_accel_seen = std::max(max_accel_seen, std::hypot(a.vx_mps, a.vy_mps));
    max_jerk_seen = std::max(max_jerk_seen, std::hypot(jx, jy));
    prev_v_ = v;
    prev_a_ = a;
  }
  // After a cut (e-stop, fault) the motion restarts from rest; after a resync, from the
  // measured twist at zero acceleration.
  void restart(const BodyTwist& v = {}) {
    prev_v_ = v;
    prev_a_ = {};
  }
  double max_speed_seen = 0.0;
  double max_accel_seen = 0.0;
  double max_jerk_seen = 0.0;

 private:
  LimitsConfig lim_;
  BaseConfig base_;
  MecanumKinematics kin_;
  BodyTwist prev_v_{};
  BodyTwist prev_a_{};
};

}  // namespace canefollow
