#pragma once
// A test and benchmark helper, not a controller of the project: wheel speeds that hold the
// robot at the following target using the world's ground truth (a proportional law on the
// true pelvis pose with the person's velocity as feedforward), so the world can be driven
// without the perception and control libraries.
#include <algorithm>
#include <cmath>

#include "canefollow/sim/world.hpp"

namespace canefollow::sim::testing {

inline WheelSpeeds truth_follower(const SimWorld& world, const Config& cfg) {
  const WorldTruth& t = world.truth();
  const Pose2 target = cfg.target_body();
  const double gain = 4.0;  // 1/s
  Vec3 twist = Vec3::Zero();
  if (t.person_present) {
    // The person's velocity expressed in the body frame, plus the pose error.
    const PersonState* ps = world.person() ? &world.person()->state() : nullptr;
    Vec2 v_person = Vec2::Zero();
    if (ps != nullptr) {
      const double c = std::cos(t.X_world_body.theta);
      const double s = std::sin(t.X_world_body.theta);
      v_person = Vec2(c * ps->v_world_pelvis.x() + s * ps->v_world_pelvis.y(),
                      -s * ps->v_world_pelvis.x() + c * ps->v_world_pelvis.y());
    }
    twist.x() = v_person.x() + gain * (t.body_pelvis.x - target.x);
    twist.y() = v_person.y() + gain * (t.body_pelvis.y - target.y);
    twist.z() = gain * wrap_angle(t.body_pelvis.theta - target.theta);
  } else {
    twist = world.bench_command(world.time_s());
  }
  const MecanumKinematics k(cfg.base);
  return k.inverse({twist.x(), twist.y(), twist.z()});
}

}  // namespace canefollow::sim::testing
