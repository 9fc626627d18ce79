#include "canefollow/control/command_limiter.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "canefollow/geometry/expects.hpp"

namespace canefollow {

namespace {

// Scales (x, y) so that its norm is at most `limit`.
void clamp_norm(double& x, double& y, double limit) {
  const double n = std::hypot(x, y);
  if (n > limit) {
    const double s = limit / n;
    x *= s;
    y *= s;
  }
}

// The largest acceleration magnitude towards a velocity gap `gap` (>= 0) from which the
// acceleration can still be ramped to zero at jerk `j` before the gap closes, and that does
// not close it within one tick.
double approach_accel(double gap, double j, double dt) {
  if (gap <= 0.0) return 0.0;
  const double ramp = j * (-dt + std::sqrt(dt * dt + 2.0 * gap / j));
  return std::min(ramp, gap / dt);
}

// Relative slack on the velocity limits, so rounding never makes the safe choice look
// infeasible (1e-12 of the limit).
constexpr double kSlack = 1.0 + 1e-12;

}  // namespace

CommandLimiter::CommandLimiter(const LimitsConfig& limits, const BaseConfig& base)
    : lim_(limits), kin_(base), max_wheel_radps_(base.max_wheel_radps) {
  // The parameter table's ranges of limits.* and base.max_wheel_radps (validate()).
  CF_EXPECTS(limits.max_speed_mps > 0.0 && limits.max_wz_radps > 0.0, "limits: speeds > 0");
  CF_EXPECTS(limits.max_accel_mps2 > 0.0 && limits.max_alpha_radps2 > 0.0,
             "limits: accelerations > 0");
  CF_EXPECTS(limits.max_jerk_mps3 > 0.0 && limits.max_angular_jerk_radps3 > 0.0,
             "limits: jerks > 0");
  CF_EXPECTS(limits.stop_decel_mps2 > 0.0 && limits.stop_decel_mps2 <= limits.max_accel_mps2,
             "limits.stop_decel_mps2 in (0, limits.max_accel_mps2]");
  CF_EXPECTS(base.max_wheel_radps > 0.0, "base.max_wheel_radps > 0");
}

void CommandLimiter::reset() noexcept {
  v_ = {};
  a_ = {};
}

void CommandLimiter::resync(const BodyTwist& measured) noexcept {
  BodyTwist v = is_finite(measured) ? measured : BodyTwist{};
  clamp_norm(v.vx_mps, v.vy_mps, lim_.max_speed_mps);
  v.wz_radps = std::clamp(v.wz_radps, -lim_.max_wz_radps, lim_.max_wz_radps);
  v_ = kin_.saturate(v, max_wheel_radps_).twist;
  a_ = {};
}

bool CommandLimiter::at_rest(double tol) const noexcept {
  return std::abs(v_.vx_mps) <= tol && std::abs(v_.vy_mps) <= tol && std::abs(v_.wz_radps) <= tol &&
         std::abs(a_.vx_mps) <= tol && std::abs(a_.vy_mps) <= tol && std::abs(a_.wz_radps) <= tol;
}

BodyTwist CommandLimiter::step(const BodyTwist& request, double dt_s) noexcept {
  return advance(request, lim_.max_accel_mps2, lim_.max_alpha_radps2, dt_s);
}

BodyTwist CommandLimiter::stop(double decel_mps2, double dt_s) noexcept {
  double decel = std::isfinite(decel_mps2) && decel_mps2 > 0.0 ? decel_mps2 : lim_.stop_decel_mps2;
  decel = std::min(decel, lim_.max_accel_mps2);
  return advance({}, decel, lim_.max_alpha_radps2 * decel / lim_.max_accel_mps2, dt_s);
}

bool CommandLimiter::feasible(const BodyTwist& v_new, const BodyTwist& a_new) const noexcept {
  // Velocity change while the acceleration is ramped to zero at the jerk limit: a |a| / 2J.
  const double n_xy = std::hypot(a_new.vx_mps, a_new.vy_mps);
  const double dx = a_new.vx_mps * n_xy / (2.0 * lim_.max_jerk_mps3);
  const double dy = a_new.vy_mps * n_xy / (2.0 * lim_.max_jerk_mps3);
  const double dz =
      a_new.wz_radps * std::abs(a_new.wz_radps) / (2.0 * lim_.max_angular_jerk_radps3);
  const double vmax = lim_.max_speed_mps * kSlack;
  const double wmax = lim_.max_wz_radps * kSlack;
  const double wheel_max = max_wheel_radps_ * kSlack;
  for (int corner = 0; corner < 4; ++corner) {
    const double cxy = (corner & 1) ? 1.0 : 0.0;
    const double cz = (corner & 2) ? 1.0 : 0.0;
    const BodyTwist c{v_new.vx_mps + cxy * dx, v_new.vy_mps + cxy * dy, v_new.wz_radps + cz * dz};
    if (!(std::hypot(c.vx_mps, c.vy_mps) <= vmax) || !(std::abs(c.wz_radps) <= wmax)) {
      return false;
    }
    for (double w : kin_.inverse(c)) {
      if (!(std::abs(w) <= wheel_max)) return false;
    }
  }
  return true;
}

BodyTwist CommandLimiter::advance(const BodyTwist& request_in, double accel_xy, double alpha,
                                  double dt) noexcept {
  if (!std::isfinite(dt) || dt <= 0.0) return v_;
  // The request: zero when unusable, then inside the velocity limits (wheels included).
  BodyTwist r = is_finite(request_in) ? request_in : BodyTwist{};
  clamp_norm(r.vx_mps, r.vy_mps, lim_.max_speed_mps);
  r.wz_radps = std::clamp(r.wz_radps, -lim_.max_wz_radps, lim_.max_wz_radps);
  r = kin_.saturate(r, max_wheel_radps_).twist;

  const double j_xy = lim_.max_jerk_mps3;
  const double j_z = lim_.max_angular_jerk_radps3;

  // Desired accelerations: towards the request with the jerk-limited approach profile.
  const double ex = r.vx_mps - v_.vx_mps;
  const double ey = r.vy_mps - v_.vy_mps;
  const double gap_xy = std::hypot(ex, ey);
  double ad_x = 0.0;
  double ad_y = 0.0;
  if (gap_xy > 0.0) {
    const double m = std::min(accel_xy, approach_accel(gap_xy, j_xy, dt));
    ad_x = m * ex / gap_xy;
    ad_y = m * ey / gap_xy;
  }
  const double ez = r.wz_radps - v_.wz_radps;
  const double ad_z = std::copysign(std::min(alpha, approach_accel(std::abs(ez), j_z, dt)), ez);

  // Candidate: the desired acceleration, within the jerk window and the acceleration bound.
  double dax = ad_x - a_.vx_mps;
  double day = ad_y - a_.vy_mps;
  clamp_norm(dax, day, j_xy * dt);
  BodyTwist cand{a_.vx_mps + dax, a_.vy_mps + day, 0.0};
  clamp_norm(cand.vx_mps, cand.vy_mps, lim_.max_accel_mps2);
  cand.wz_radps = std::clamp(a_.wz_radps + std::clamp(ad_z - a_.wz_radps, -j_z * dt, j_z * dt),
                             -lim_.max_alpha_radps2, lim_.max_alpha_radps2);

  // Safe choice: every group's acceleration shrunk by J dt towards zero (keeps the invariant).
  const double n_xy = std::hypot(a_.vx_mps, a_.vy_mps);
  const double s_xy = n_xy > j_xy * dt ? 1.0 - j_xy * dt / n_xy : 0.0;
  const double n_z = std::abs(a_.wz_radps);
  const double s_z = n_z > j_z * dt ? 1.0 - j_z * dt / n_z : 0.0;
  const BodyTwist safe{s_xy * a_.vx_mps, s_xy * a_.vy_mps, s_z * a_.wz_radps};

  auto blend = [&](double lambda) {
    return BodyTwist{safe.vx_mps + lambda * (cand.vx_mps - safe.vx_mps),
                     safe.vy_mps + lambda * (cand.vy_mps - safe.vy_mps),
                     safe.wz_radps + lambda * (cand.wz_radps - safe.wz_radps)};
  };
  auto velocity_after = [&](const BodyTwist& a) {
    return BodyTwist{v_.vx_mps + a.vx_mps * dt, v_.vy_mps + a.vy_mps * dt,
                     v_.wz_radps + a.wz_radps * dt};
  };

  BodyTwist a_new = cand;
  if (!feasible(velocity_after(cand), cand)) {
    // Bisection on the blend factor; lambda = 0 (the safe choice) is feasible by the invariant.
    double lo = 0.0;
    double hi = 1.0;
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (feasible(velocity_after(blend(mid)), blend(mid))) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    a_new = blend(lo);
  }
  const BodyTwist v_new = velocity_after(a_new);
  if (!is_finite(v_new) || !is_finite(a_new)) {
    // Unreachable for finite state and dt; kept so that nothing non-finite can leave.
    return v_;
  }
  v_ = v_new;
  a_ = a_new;
  return v_;
}

}  // namespace canefollow
