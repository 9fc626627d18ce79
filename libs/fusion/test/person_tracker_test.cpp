// The person tracker (fusion.odom_tracker): a standing person's heading from the calf yaw, and
// which fixes may move it.
#include "canefollow/fusion/person_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace canefollow {
namespace {

constexpr double kDt = 1.0 / 120.0;

// Fixes of a person standing at (1, 2) in the odom frame with calf yaw `yaw_rad`, from t0 for
// `duration_s`; returns the time of the last (pose_at there predicts nothing ahead).
double feed(PersonTracker& tr, double t0, double duration_s, double yaw_rad, bool observed) {
  double t = t0;
  const int n = std::max(1, static_cast<int>(std::lround(duration_s / kDt)));
  for (int i = 0; i < n; ++i) {
    t += kDt;
    tr.update(t, Pose2{1.0, 2.0, yaw_rad}, observed);
  }
  return t;
}

TEST(PersonTracker, AStandingPersonsHeadingIsTheLowPassedCalfYaw) {
  const TrackerConfig cfg;  // yaw_tau_s 0.4 s
  PersonTracker tr(cfg, true);
  double t = feed(tr, 0.0, 1.0, 0.0, true);
  ASSERT_TRUE(tr.valid());
  EXPECT_NEAR(tr.pose_at(t).theta, 0.0, 1e-9);
  // A step of the calf yaw to 0.3 rad: after one time constant the low-pass has covered
  // 1 - 1/e = 63 % of it (0.190 rad), after 2 s (5 time constants) 99.3 %.
  t = feed(tr, t, 0.4, 0.3, true);
  EXPECT_NEAR(tr.pose_at(t).theta, 0.3 * (1.0 - std::exp(-1.0)), 0.005);
  t = feed(tr, t, 1.6, 0.3, true);
  EXPECT_NEAR(tr.pose_at(t).theta, 0.3, 0.003);
}

TEST(PersonTracker, UnobservedYawStartsTheHeadingButCannotMoveAnObservedOne) {
  const TrackerConfig cfg;
  PersonTracker tr(cfg, true);
  // Only single-tag fixes at first: the heading has nothing better and takes them.
  double t = feed(tr, 0.0, 1.0, 0.2, false);
  EXPECT_NEAR(tr.pose_at(t).theta, 0.2, 1e-9);
  // The first observed fix replaces it at once (no low-pass from a value it does not trust),
  // and the jump is not taken for a turn.
  t = feed(tr, t, kDt, -0.1, true);
  EXPECT_NEAR(tr.pose_at(t).theta, -0.1, 1e-9);
  EXPECT_NEAR(tr.heading_rate_radps(), 0.0, 1e-9);
  // From then on single-tag yaws, however far they drift, leave it alone ...
  t = feed(tr, t, 2.0, -0.8, false);
  EXPECT_NEAR(tr.pose_at(t).theta, -0.1, 1e-6);
  // ... and observed ones move it again.
  t = feed(tr, t, 2.0, 0.1, true);
  EXPECT_NEAR(tr.pose_at(t).theta, 0.1, 0.003);
  // A reset forgets the observed state.
  tr.reset();
  t = feed(tr, t, 1.0, 0.5, false);
  EXPECT_NEAR(tr.pose_at(t).theta, 0.5, 1e-9);
}

}  // namespace
}  // namespace canefollow
