#include "canefollow/control/safety_supervisor.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>

namespace canefollow {
namespace {

constexpr double kDt = 1.0 / 120.0;

// Defaults: lost_timeout 0.5 s, reacquire 0.5 s, max gap 0.1 s, force 120 / 60 N.
SafetyInputs seen_both() {
  SafetyInputs in;
  in.left_seen = true;
  in.right_seen = true;
  in.estimate_valid = true;
  in.status_valid = true;
  in.link_ok = true;
  in.at_rest = true;
  return in;
}

SafetyInputs unseen() {
  SafetyInputs in = seen_both();
  in.left_seen = false;
  in.right_seen = false;
  return in;
}

// Runs the supervisor at 120 Hz from t0 (inclusive) to t1 (exclusive) with `in`.
double run(SafetySupervisor& s, double t0, double t1, const SafetyInputs& in) {
  double t = t0;
  for (int k = 0; t0 + k * kDt < t1 - 1e-12; ++k) {
    t = t0 + k * kDt;
    s.step(t, in);
  }
  return t;
}

SafetySupervisor make() {
  return SafetySupervisor(SafetyConfig{}, LimitsConfig{});
}

// Brings a supervisor to following at t = 0.5 s (seen both legs from t = 0).
SafetySupervisor following() {
  SafetySupervisor s = make();
  run(s, 0.0, 0.5, seen_both());
  EXPECT_EQ(s.step(0.5, seen_both()).state, SafetyState::kFollowing);
  return s;
}

TEST(SafetySupervisor, StartsIdleAndFollowsAfterReacquireSeconds) {
  SafetySupervisor s = make();
  EXPECT_EQ(s.state(), SafetyState::kIdle);
  // Seen from t = 0 every tick; reacquire_s = 0.5: still idle at 0.49, following at 0.5.
  for (double t = 0.0; t < 0.49; t += 0.01) {
    const SafetyDecision d = s.step(t, seen_both());
    EXPECT_EQ(d.state, SafetyState::kIdle);
    EXPECT_EQ(d.action, SafetyAction::kStop);
  }
  const SafetyDecision d = s.step(0.5, seen_both());
  EXPECT_EQ(d.state, SafetyState::kFollowing);
  EXPECT_EQ(d.action, SafetyAction::kFollow);
  ASSERT_TRUE(d.has_event);
  EXPECT_EQ(d.event.from, SafetyState::kIdle);
  EXPECT_EQ(d.event.to, SafetyState::kFollowing);
  EXPECT_DOUBLE_EQ(d.event.t_s, 0.5);
  EXPECT_STREQ(d.event.cause, "person acquired");
}

TEST(SafetySupervisor, ReacquireNeedsEachLegInTheRun) {
  SafetySupervisor s = make();
  SafetyInputs left_only = seen_both();
  left_only.right_seen = false;
  run(s, 0.0, 1.0, left_only);
  EXPECT_EQ(s.state(), SafetyState::kIdle);
  // The right leg appears at t = 1.0: the run started at 0.0 now has both legs.
  EXPECT_EQ(s.step(1.0, seen_both()).state, SafetyState::kFollowing);
}

TEST(SafetySupervisor, AlternatingLegsCountAsSteady) {
  SafetySupervisor s = make();
  SafetyInputs l = seen_both();
  l.right_seen = false;
  SafetyInputs r = seen_both();
  r.left_seen = false;
  int k = 0;
  for (; k * kDt < 0.5 - 1e-9; ++k) s.step(k * kDt, (k % 2) ? l : r);
  EXPECT_EQ(s.state(), SafetyState::kIdle);
  EXPECT_EQ(s.step(k * kDt, l).state, SafetyState::kFollowing);
}

TEST(SafetySupervisor, GapLongerThanMaxGapRestartsTheRun) {
  SafetySupervisor s = make();
  s.step(0.0, seen_both());
  s.step(0.1, seen_both());   // gap 0.1 s: run continues
  s.step(0.21, seen_both());  // gap 0.11 s > 0.1: run restarts at 0.21
  EXPECT_EQ(s.step(0.6, seen_both()).state, SafetyState::kIdle);  // gap 0.39: restart at 0.6
  // Then every 0.05 s (gaps within the tolerance): following at 0.6 + 0.5 = 1.1.
  for (int k = 1; k < 10; ++k) {
    EXPECT_EQ(s.step(0.6 + 0.05 * k, seen_both()).state, SafetyState::kIdle) << k;
  }
  EXPECT_EQ(s.step(1.1, seen_both()).state, SafetyState::kFollowing);
}

TEST(SafetySupervisor, NoFollowingBeforeTheBaseReports) {
  SafetySupervisor s = make();
  SafetyInputs in = seen_both();
  in.status_valid = false;
  in.link_ok = false;
  run(s, 0.0, 2.0, in);
  EXPECT_EQ(s.state(), SafetyState::kIdle);  // not a fault either: no STATUS yet
}

TEST(SafetySupervisor, PersonLostAtTheTimeoutStopsThenRests) {
  SafetySupervisor s = following();
  s.step(1.0, seen_both());  // last detection at t = 1.0
  SafetyInputs moving = unseen();
  moving.at_rest = false;
  EXPECT_EQ(s.step(1.49, moving).state, SafetyState::kFollowing);
  const SafetyDecision d = s.step(1.5, moving);  // 1.5 - 1.0 = lost_timeout_s
  EXPECT_EQ(d.state, SafetyState::kStopping);
  EXPECT_EQ(d.action, SafetyAction::kStop);
  EXPECT_DOUBLE_EQ(d.decel_mps2, LimitsConfig{}.stop_decel_mps2);
  EXPECT_STREQ(d.event.cause, "person lost");
  EXPECT_EQ(s.step(1.6, moving).state, SafetyState::kStopping);
  const SafetyDecision rest = s.step(1.7, unseen());
  EXPECT_EQ(rest.state, SafetyState::kStopped);
  EXPECT_STREQ(rest.event.cause, "at rest");
}

TEST(SafetySupervisor, ResumesOnlyAfterSteadyReacquire) {
  SafetySupervisor s = following();
  run(s, 0.5, 1.5, unseen());
  ASSERT_EQ(s.state(), SafetyState::kStopped);
  EXPECT_EQ(s.step(2.0, seen_both()).state, SafetyState::kStopped);
  run(s, 2.0, 2.5, seen_both());
  EXPECT_EQ(s.state(), SafetyState::kStopped);
  const SafetyDecision d = s.step(2.5, seen_both());
  EXPECT_EQ(d.state, SafetyState::kFollowing);
  EXPECT_STREQ(d.event.cause, "person reacquired");
}

TEST(SafetySupervisor, OperatorEstopCutsAtOnceAndReleasesToStopped) {
  SafetySupervisor s = following();
  SafetyInputs in = seen_both();
  in.operator_estop = true;
  const SafetyDecision d = s.step(0.6, in);
  EXPECT_EQ(d.state, SafetyState::kEstop);
  EXPECT_EQ(d.action, SafetyAction::kCut);
  EXPECT_FALSE(d.enable);
  EXPECT_TRUE(d.estop);
  EXPECT_STREQ(d.event.cause, "operator e-stop");
  EXPECT_EQ(s.step(0.7, in).state, SafetyState::kEstop);
  const SafetyDecision rel = s.step(0.8, seen_both());
  EXPECT_EQ(rel.state, SafetyState::kStopped);
  EXPECT_TRUE(rel.enable);  // the enabled zero command clears the MCU's e-stop latch
}

TEST(SafetySupervisor, RemoteStopAndMcuEstopFlagCutAtOnce) {
  SafetySupervisor s = following();
  SafetyInputs in = seen_both();
  in.remote_stop = true;
  EXPECT_STREQ(s.step(0.6, in).event.cause, "remote stop");
  SafetySupervisor s2 = following();
  SafetyInputs mcu = seen_both();
  mcu.estop_active = true;
  const SafetyDecision d = s2.step(0.6, mcu);
  EXPECT_EQ(d.state, SafetyState::kEstop);
  EXPECT_STREQ(d.event.cause, "mcu e-stop active");
  // The latched flag alone does not hold the state (only its rising edge counts).
  EXPECT_EQ(s2.step(0.7, mcu).state, SafetyState::kStopped);
  EXPECT_EQ(s2.step(0.8, mcu).state, SafetyState::kStopped);
}

TEST(SafetySupervisor, LostLinkAndMotorFaultCutMotion) {
  SafetySupervisor s = following();
  SafetyInputs in = seen_both();
  in.link_ok = false;
  const SafetyDecision d = s.step(0.6, in);
  EXPECT_EQ(d.state, SafetyState::kFault);
  EXPECT_FALSE(d.enable);
  EXPECT_FALSE(d.estop);
  EXPECT_STREQ(d.event.cause, "link lost");
  EXPECT_EQ(s.step(0.7, seen_both()).state, SafetyState::kStopped);
  SafetySupervisor s2 = following();
  SafetyInputs mf = seen_both();
  mf.motor_fault = true;
  EXPECT_STREQ(s2.step(0.6, mf).event.cause, "motor fault");
}

TEST(SafetySupervisor, HandleOverloadBrakesHoldsAndResumesAfterRelease) {
  SafetySupervisor s = following();
  SafetyInputs in = seen_both();
  in.at_rest = false;
  // |(fx, fy)| = hypot(96, 72) = 120 N: at the limit, not beyond it.
  in.force_x_n = 96.0;
  in.force_y_n = 72.0;
  EXPECT_EQ(s.step(0.6, in).state, SafetyState::kFollowing);
  in.force_x_n = 96.1;  // just beyond
  const SafetyDecision d = s.step(0.61, in);
  EXPECT_EQ(d.state, SafetyState::kStopping);
  EXPECT_EQ(d.action, SafetyAction::kBrake);
  EXPECT_DOUBLE_EQ(d.decel_mps2, LimitsConfig{}.max_accel_mps2);
  EXPECT_STREQ(d.event.cause, "handle overload");
  in.at_rest = true;
  EXPECT_EQ(s.step(0.7, in).state, SafetyState::kStopped);
  // Easing to 60 N (the release force) does not release; below it does, at t = 1.0.
  in.force_x_n = 60.0;
  in.force_y_n = 0.0;
  run(s, 0.71, 1.0, in);
  EXPECT_EQ(s.state(), SafetyState::kStopped);
  in.force_x_n = 59.9;
  s.step(1.0, in);
  // Then held reacquire_s (0.5 s) more, with the person seen steadily all along.
  run(s, 1.0, 1.5, in);
  EXPECT_EQ(s.state(), SafetyState::kStopped);
  EXPECT_EQ(s.step(1.5, in).state, SafetyState::kFollowing);
}

TEST(SafetySupervisor, NonFiniteForceIsAnOverload) {
  SafetySupervisor s = following();
  SafetyInputs in = seen_both();
  in.at_rest = false;
  in.force_y_n = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s.step(0.6, in).action, SafetyAction::kBrake);
}

TEST(SafetySupervisor, InvalidEstimateStopsFollowing) {
  SafetySupervisor s = following();
  SafetyInputs in = seen_both();
  in.estimate_valid = false;
  in.at_rest = false;
  const SafetyDecision d = s.step(0.6, in);
  EXPECT_EQ(d.state, SafetyState::kStopping);
  EXPECT_STREQ(d.event.cause, "estimate invalid");
}

TEST(SafetySupervisor, EventRingKeepsTheNewestInOrder) {
  SafetySupervisor s = following();
  SafetyInputs e = seen_both();
  e.operator_estop = true;
  double t = 1.0;
  // Each cycle: estop, then released (stopped), 2 events.
  for (int i = 0; i < 200; ++i) {
    s.step(t, e);
    t += kDt;
    s.step(t, unseen());
    t += kDt;
  }
  EXPECT_EQ(s.total_events(), 401u);  // 1 (acquired) + 400
  ASSERT_EQ(s.retained_events(), SafetySupervisor::kEventCapacity);
  const SafetyEvent& newest = s.event(s.retained_events() - 1);
  EXPECT_EQ(newest.to, SafetyState::kStopped);
  EXPECT_STREQ(newest.cause, "e-stop released");
  for (std::size_t i = 1; i < s.retained_events(); ++i) {
    EXPECT_LT(s.event(i - 1).t_s, s.event(i).t_s);
  }
}

TEST(SafetySupervisor, StateNamesMatchTheLogColumn) {
  EXPECT_STREQ(to_string(SafetyState::kIdle), "idle");
  EXPECT_STREQ(to_string(SafetyState::kFollowing), "following");
  EXPECT_STREQ(to_string(SafetyState::kStopping), "stopping");
  EXPECT_STREQ(to_string(SafetyState::kStopped), "stopped");
  EXPECT_STREQ(to_string(SafetyState::kEstop), "estop");
  EXPECT_STREQ(to_string(SafetyState::kFault), "fault");
}

TEST(SafetySupervisor, RejectsReleaseAboveLimit) {
  SafetyConfig cfg;
  cfg.handle_force_release_n = 200.0;
  EXPECT_THROW(SafetySupervisor(cfg, LimitsConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace canefollow
