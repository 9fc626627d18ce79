#include "canefollow/control/safety_supervisor.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>

#include "canefollow/config/validated_config.hpp"

namespace canefollow {
namespace {

/// validate() of `cfg` (libs/config, the parameter table) throws ConfigError with `message`.
void expect_table_refuses(const Config& cfg, const std::string& message) {
  EXPECT_THAT([&cfg] { (void)validate(cfg); },
              testing::ThrowsMessage<ConfigError>(testing::StrEq(message)));
}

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

// Checks that the e-stop is cut, with the WHEEL_CMD e-stop flag set (the MCU stays latched).
void expect_cut_and_latched(const SafetyDecision& d) {
  EXPECT_EQ(d.state, SafetyState::kEstop);
  EXPECT_EQ(d.action, SafetyAction::kCut);
  EXPECT_FALSE(d.enable);
  EXPECT_TRUE(d.estop);
}

// ISO 13850: an e-stop, once released, holds until a separate reset; a reset while it is
// still engaged does nothing. Under the old rule the release itself went to stopped and the
// robot followed again 0.5 s later.
TEST(SafetySupervisor, OperatorEstopLatchesUntilAResetAfterTheRelease) {
  SafetySupervisor s = following();
  SafetyInputs in = seen_both();
  in.operator_estop = true;
  const SafetyDecision d = s.step(0.6, in);
  expect_cut_and_latched(d);
  EXPECT_STREQ(d.event.cause, "operator e-stop");
  expect_cut_and_latched(s.step(0.7, in));
  // Released: still estop, cut and latched, with one event; then 10 s of steady detections
  // (20 times reacquire_s) change nothing.
  const SafetyDecision rel = s.step(0.8, seen_both());
  expect_cut_and_latched(rel);
  ASSERT_TRUE(rel.has_event);
  EXPECT_EQ(rel.event.from, SafetyState::kEstop);
  EXPECT_EQ(rel.event.to, SafetyState::kEstop);
  EXPECT_STREQ(rel.event.cause, "e-stop released (awaiting reset)");
  const std::size_t events = s.total_events();
  for (int k = 1; k <= 1200; ++k) expect_cut_and_latched(s.step(0.8 + k * kDt, seen_both()));
  EXPECT_EQ(s.total_events(), events);
  // The reset: stopped (enabled zero commands clear the MCU's latch), with a resync.
  SafetyInputs reset = seen_both();
  reset.operator_reset = true;
  const SafetyDecision r = s.step(11.0, reset);
  EXPECT_EQ(r.state, SafetyState::kStopped);
  EXPECT_TRUE(r.enable);
  EXPECT_FALSE(r.estop);
  EXPECT_TRUE(r.resync);
  EXPECT_STREQ(r.event.cause, "e-stop reset");
  // Then the normal rule: a steady run that starts after the reset, reacquire_s = 0.5 s long
  // (the run starts on the tick after the reset, at 11.0 + kDt).
  run(s, 11.0 + kDt, 11.5 + kDt - 1e-6, reset);
  EXPECT_EQ(s.state(), SafetyState::kStopped);
  const SafetyDecision f = s.step(11.5 + kDt + 1e-9, seen_both());
  EXPECT_EQ(f.state, SafetyState::kFollowing);
  EXPECT_STREQ(f.event.cause, "person reacquired");
}

TEST(SafetySupervisor, AResetWhileTheEstopIsEngagedIsIgnoredAndLoggedOncePerPress) {
  SafetySupervisor s = following();
  SafetyInputs engaged = seen_both();
  engaged.operator_estop = true;
  s.step(0.6, engaged);
  SafetyInputs engaged_reset = engaged;
  engaged_reset.operator_reset = true;
  // A reset held for 0.5 s while engaged: one event, still estop.
  const std::size_t events = s.total_events();
  const SafetyDecision d = s.step(0.7, engaged_reset);
  expect_cut_and_latched(d);
  EXPECT_STREQ(d.event.cause, "reset ignored (e-stop engaged)");
  run(s, 0.7 + kDt, 1.2, engaged_reset);
  EXPECT_EQ(s.total_events(), events + 1);
  // Released with the reset still held: the held reset is not a new press.
  SafetyInputs held_reset = seen_both();
  held_reset.operator_reset = true;
  run(s, 1.2, 2.0, held_reset);
  EXPECT_EQ(s.state(), SafetyState::kEstop);
  // Let go and pressed again: reset.
  s.step(2.0, seen_both());
  EXPECT_EQ(s.step(2.1, held_reset).state, SafetyState::kStopped);
}

TEST(SafetySupervisor, AResetInTheTickOfTheReleaseIsDropped) {
  SafetySupervisor s = following();
  SafetyInputs engaged = seen_both();
  engaged.remote_stop = true;
  s.step(0.6, engaged);
  SafetyInputs reset = seen_both();
  reset.operator_reset = true;
  EXPECT_STREQ(s.step(0.7, reset).event.cause, "e-stop released (awaiting reset)");
  EXPECT_EQ(s.step(0.8, seen_both()).state, SafetyState::kEstop);
  EXPECT_EQ(s.step(0.9, reset).state, SafetyState::kStopped);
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
  // Nothing engaged on the host (the remote is not pressed): released at once, awaiting the
  // reset; the MCU's flag stays latched by our e-stop commands meanwhile.
  EXPECT_STREQ(s2.step(0.7, mcu).event.cause, "e-stop released (awaiting reset)");
  EXPECT_EQ(s2.step(0.8, mcu).state, SafetyState::kEstop);
  // After the reset the latched flag alone does not hold the state (only its rising edge
  // counts: our enabled commands clear it).
  SafetyInputs reset = mcu;
  reset.operator_reset = true;
  EXPECT_EQ(s2.step(0.9, reset).state, SafetyState::kStopped);
  EXPECT_EQ(s2.step(1.0, mcu).state, SafetyState::kStopped);
}

// The remote stop released without a reset stays stopped (cut), however steady the person.
TEST(SafetySupervisor, ARemoteStopReleasedWithoutAResetNeverResumes) {
  SafetySupervisor s = following();
  SafetyInputs remote = seen_both();
  remote.remote_stop = true;
  remote.estop_active = true;
  run(s, 0.6, 1.0, remote);
  SafetyInputs released = seen_both();
  released.estop_active = true;  // latched by our e-stop commands
  run(s, 1.0, 30.0, released);
  EXPECT_EQ(s.state(), SafetyState::kEstop);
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
  const SafetyDecision c = s.step(0.7, seen_both());
  EXPECT_EQ(c.state, SafetyState::kStopped);
  EXPECT_STREQ(c.event.cause, "fault cleared");
  EXPECT_TRUE(c.resync);
  SafetySupervisor s2 = following();
  SafetyInputs mf = seen_both();
  mf.motor_fault = true;
  EXPECT_STREQ(s2.step(0.6, mf).event.cause, "motor fault");
}

// After a fault (a 0.5 s link stall while the person is seen all along) following resumes
// only after a steady run that starts after the fault cleared, reacquire_s = 0.5 s long. The
// run that ran through the fault made it resume one tick after "fault cleared" before.
TEST(SafetySupervisor, AfterAFaultFollowingNeedsASteadyRunStartedAfterIt) {
  SafetySupervisor s = following();
  SafetyInputs lost_link = seen_both();
  lost_link.link_ok = false;
  run(s, 0.6, 1.1, lost_link);
  ASSERT_EQ(s.state(), SafetyState::kFault);
  EXPECT_STREQ(s.step(1.1, seen_both()).event.cause, "fault cleared");
  // The run restarts on the next tick, 1.1 + kDt: still stopped until 1.6 + kDt.
  run(s, 1.1 + kDt, 1.6 + kDt - 1e-6, seen_both());
  EXPECT_EQ(s.state(), SafetyState::kStopped);
  EXPECT_EQ(s.step(1.6 + kDt + 1e-9, seen_both()).state, SafetyState::kFollowing);
}

TEST(SafetySupervisor, WatchdogFlagAtStartIsNotATrip) {
  // The MCU reports the flag until our first enabled command has reached it: no event, and
  // no following while it is set (the MCU does not take our commands yet).
  SafetySupervisor s = make();
  SafetyInputs tripped = seen_both();
  tripped.watchdog_tripped = true;
  run(s, 0.0, 1.0, tripped);
  EXPECT_EQ(s.state(), SafetyState::kIdle);
  EXPECT_EQ(s.total_events(), 0u);
  EXPECT_EQ(s.step(1.0, seen_both()).state, SafetyState::kFollowing);
}

// A watchdog trip (the flag rising after it had cleared) while following: stopping from the
// measured motion (resync), and following again only after the flag has cleared and a fresh
// steady run. Before, the host ignored the flag.
TEST(SafetySupervisor, WatchdogTripWhileFollowingStopsAndNeedsAFreshSteadyRun) {
  SafetySupervisor s = following();
  SafetyInputs tripped = seen_both();
  tripped.watchdog_tripped = true;
  tripped.at_rest = false;
  const SafetyDecision d = s.step(0.6, tripped);
  EXPECT_EQ(d.state, SafetyState::kStopping);
  EXPECT_EQ(d.action, SafetyAction::kStop);
  EXPECT_TRUE(d.enable);  // the enabled stop command clears the trip
  EXPECT_TRUE(d.resync);
  EXPECT_STREQ(d.event.cause, "mcu watchdog tripped");
  // The flag still set on the next STATUS: no second event.
  EXPECT_FALSE(s.step(0.6 + kDt, tripped).has_event);
  SafetyInputs moving = seen_both();
  moving.at_rest = false;
  run(s, 0.6 + 2 * kDt, 0.8, moving);
  EXPECT_EQ(s.step(0.8, seen_both()).state, SafetyState::kStopped);
  // The run restarted at 0.6 + kDt (the tick after the trip): following at 1.1 + kDt.
  run(s, 0.8 + kDt, 1.1 + kDt - 1e-6, seen_both());
  EXPECT_EQ(s.state(), SafetyState::kStopped);
  EXPECT_EQ(s.step(1.1 + kDt + 1e-9, seen_both()).state, SafetyState::kFollowing);
}

TEST(SafetySupervisor, LoopStallStopsFromFollowingAndIsLoggedWhenStopped) {
  SafetySupervisor s = following();
  SafetyInputs stall = seen_both();
  stall.loop_stalled = true;
  stall.at_rest = false;
  const SafetyDecision d = s.step(0.8, stall);
  EXPECT_EQ(d.state, SafetyState::kStopping);
  EXPECT_TRUE(d.resync);
  EXPECT_STREQ(d.event.cause, "loop stall");
  run(s, 0.8 + kDt, 1.0, seen_both());
  ASSERT_EQ(s.state(), SafetyState::kStopped);
  // Stopped: a self-transition event, and the steady run starts afresh.
  const SafetyDecision e = s.step(1.0, stall);
  EXPECT_EQ(e.event.from, SafetyState::kStopped);
  EXPECT_EQ(e.event.to, SafetyState::kStopped);
  EXPECT_STREQ(e.event.cause, "loop stall");
  run(s, 1.0 + kDt, 1.5 + kDt - 1e-6, seen_both());
  EXPECT_EQ(s.state(), SafetyState::kStopped);
  EXPECT_EQ(s.step(1.5 + kDt + 1e-9, seen_both()).state, SafetyState::kFollowing);
}

TEST(SafetySupervisor, HandleOverloadBrakesHoldsAndResumesAfterRelease) {
  SafetySupervisor s = following();
  SafetyInputs in = seen_both();
  in.at_rest = false;
  // |(fx, fy, fz)| = hypot(96, 72, 0) = 120 N: at the limit, not beyond it.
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

// Leaning on the cane, the stated purpose of the hold, is a vertical load: fz alone beyond
// the limit (120 N) brakes and holds; below the release force (60 N) for reacquire_s (0.5 s)
// following resumes by itself.
TEST(SafetySupervisor, VerticalLoadAloneBrakesHoldsAndResumesAfterRelease) {
  SafetySupervisor s = following();
  SafetyInputs in = seen_both();
  in.at_rest = false;
  in.force_z_n = -120.0;  // pushing down: at the limit, not beyond it
  EXPECT_EQ(s.step(0.6, in).state, SafetyState::kFollowing);
  in.force_z_n = -121.0;
  const SafetyDecision d = s.step(0.61, in);
  EXPECT_EQ(d.state, SafetyState::kStopping);
  EXPECT_EQ(d.action, SafetyAction::kBrake);
  EXPECT_DOUBLE_EQ(d.decel_mps2, LimitsConfig{}.max_accel_mps2);
  EXPECT_STREQ(d.event.cause, "handle overload");
  in.at_rest = true;
  EXPECT_EQ(s.step(0.7, in).state, SafetyState::kStopped);
  // Held at 80 N (between release and limit) for 1.8 s.
  in.force_z_n = -80.0;
  run(s, 0.71, 2.5, in);
  EXPECT_EQ(s.state(), SafetyState::kStopped);
  in.force_z_n = -59.0;  // below the release force from t = 2.5
  s.step(2.5, in);
  run(s, 2.5 + kDt, 3.0 - 1e-6, in);
  EXPECT_EQ(s.state(), SafetyState::kStopped);
  EXPECT_EQ(s.step(3.0, in).state, SafetyState::kFollowing);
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
  SafetyInputs r = unseen();
  r.operator_reset = true;
  double t = 1.0;
  // Each cycle: estop, released (awaiting reset), reset (stopped): 3 events.
  for (int i = 0; i < 200; ++i) {
    s.step(t, e);
    t += kDt;
    s.step(t, unseen());
    t += kDt;
    s.step(t, r);
    t += kDt;
  }
  EXPECT_EQ(s.total_events(), 601u);  // 1 (acquired) + 600
  ASSERT_EQ(s.retained_events(), SafetySupervisor::kEventCapacity);
  const SafetyEvent& newest = s.event(s.retained_events() - 1);
  EXPECT_EQ(newest.to, SafetyState::kStopped);
  EXPECT_STREQ(newest.cause, "e-stop reset");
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

// The supervisor's ranges are the parameter table's (the constructor only asserts them): a
// release force not below the limit is refused there (libs/config/src/config_params_safety.cpp).
TEST(SafetySupervisor, TheTableRefusesAReleaseForceNotBelowTheLimit) {
  Config cfg = default_config();
  cfg.safety.handle_force_release_n = 200.0;  // the default limit is 120 N
  expect_table_refuses(cfg,
                       "config: safety.handle_force_release_n = 200 must be below "
                       "safety.handle_force_limit_n = 120 N");
  cfg.safety.handle_force_release_n = 120.0;
  expect_table_refuses(cfg,
                       "config: safety.handle_force_release_n = 120 must be below "
                       "safety.handle_force_limit_n = 120 N");
}

}  // namespace
}  // namespace canefollow
