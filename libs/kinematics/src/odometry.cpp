#include "canefollow/kinematics/odometry.hpp"

#include <cmath>

namespace canefollow {

void Odometry::reset() noexcept {
  pose_ = {};
  started_ = false;
  head_ = size_ = 0;
}

void Odometry::integrate(double t_s, const BodyTwist& twist) noexcept {
  if (started_ && t_s > t_s_ && is_finite(twist)) {
    const double dt = t_s - t_s_;
    // Exact SE(2) integration of a constant body twist over dt.
    const double dth = twist.wz_radps * dt;
    double a, b;  // sin(dth)/dth and (1 - cos(dth))/dth
    if (std::abs(dth) < 1e-9) {
      a = 1.0;
      b = 0.5 * dth;
    } else {
      a = std::sin(dth) / dth;
      b = (1.0 - std::cos(dth)) / dth;
    }
    const double dx = (a * twist.vx_mps - b * twist.vy_mps) * dt;
    const double dy = (b * twist.vx_mps + a * twist.vy_mps) * dt;
    pose_ = compose(pose_, Pose2{dx, dy, dth});
  }
  if (!started_ || t_s > t_s_) {
    t_s_ = t_s;
    started_ = true;
    ring_[head_] = {t_s, pose_};
    head_ = (head_ + 1) % kHistory;
    if (size_ < kHistory) ++size_;
  }
}

Pose2 Odometry::pose_at(double t_s) const noexcept {
  if (size_ == 0) return pose_;
  // Walk back from the newest entry.
  const auto at = [&](std::size_t k) -> const Stamped& {  // k = 0 newest
    return ring_[(head_ + kHistory - 1 - k) % kHistory];
  };
  if (t_s >= at(0).t_s) return at(0).pose;
  for (std::size_t k = 1; k < size_; ++k) {
    const Stamped& older = at(k);
    if (older.t_s <= t_s) {
      const Stamped& newer = at(k - 1);
      const double span = newer.t_s - older.t_s;
      const double w = span > 0.0 ? (t_s - older.t_s) / span : 1.0;
      return {older.pose.x + w * (newer.pose.x - older.pose.x),
              older.pose.y + w * (newer.pose.y - older.pose.y),
              wrap_angle(older.pose.theta + w * wrap_angle(newer.pose.theta - older.pose.theta))};
    }
  }
  return at(size_ - 1).pose;
}

}  // namespace canefollow
