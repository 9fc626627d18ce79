// Safety in the closed loop (spec/system.md section 6), each as a scenario trial through
// run_trial with the default configuration: the lost-user stop, standing still beside a
// standing user, the handle-force brake and hold, following again afterwards, and the
// speed and acceleration limits in every trial. Event times come from the scenario files
// (scenarios/*.yaml) and the defaults of config.hpp (lost_timeout_s 0.5 s, reacquire_s 0.5 s,
// stop_decel_mps2 1.5, max_accel_mps2 4, handle_force_limit_n 120, release 60 N).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "e2e_util.hpp"
#include "sim_trial.hpp"
#include "trial_checks.hpp"

namespace canefollow::e2e {
namespace {

namespace fs = std::filesystem;

struct Trial {
  Config cfg;
  TrialResult result;
  Csv log;
};

/// One scenario trial with the default configuration, its output folder under the build dir.
Trial run_scenario(const std::string& name, const std::string& scenario, double duration_s) {
  Trial t;
  t.cfg = default_config();
  TrialOptions o;
  o.scenario = scenario;
  o.duration_s = duration_s;
  o.out_dir = fresh_dir("safety_" + name);
  o.quiet = true;
  o.figures = false;
  t.result = run_trial(t.cfg, o);
  t.log = Csv::load(o.out_dir / "log.csv");
  return t;
}

/// A scenario file of our own (the person stands while the fault lasts, so they are still
/// in view when it ends).
std::string scenario_file(const std::string& name, const std::string& text) {
  const fs::path dir = fresh_dir("scenario_" + name);
  const fs::path p = dir / (name + ".yaml");
  write_text(p, text);
  return p.string();
}

/// The first event from `from` to `to` at or after t0 (and whose cause contains `cause`).
std::optional<SafetyEventRecord> find_event(const TrialResult& r, const std::string& from,
                                            const std::string& to, double t0 = 0.0,
                                            const std::string& cause = "") {
  for (const SafetyEventRecord& e : r.events)
    if (e.from == from && e.to == to && e.t_s >= t0 && e.cause.find(cause) != std::string::npos)
      return e;
  return std::nullopt;
}

std::string events_text(const TrialResult& r) {
  std::string s;
  for (const SafetyEventRecord& e : r.events)
    s += "  t = " + std::to_string(e.t_s) + " " + e.from + " -> " + e.to + " (" + e.cause + ")\n";
  return s;
}

/// Rows whose safety_state is `state` with t in [t0, t1].
std::vector<std::size_t> rows_in_state(const Csv& log, const std::string& state, double t0,
                                       double t1) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const double t = log.num(i, "t_s");
    if (t >= t0 && t <= t1 && log.cell(i, "safety_state") == state) out.push_back(i);
  }
  return out;
}

/// Mean of |column| over t in [t0, t1].
double mean_abs(const Csv& log, const std::string& column, double t0, double t1) {
  std::vector<double> v = log.column(column);
  for (double& x : v) x = std::abs(x);
  return range_over(log, v, t0, t1).mean;
}

/// During a controlled stop the commanded speed falls by at most decel * dt per tick (vector
/// change within decel too) and never rises, except while the jerk limit turns round an
/// acceleration the stop began with: a0 / J seconds, by at most a0^2 / (2 J) (a0 = 4 m/s^2,
/// J = 60 m/s^3: 67 ms and 0.13 m/s).
void expect_ramp_down(const Trial& t, const std::vector<std::size_t>& rows, double decel_mps2) {
  ASSERT_FALSE(rows.empty());
  const std::vector<double> v = commanded_speed(t.log);
  const std::vector<double> a = commanded_accel(t.log, t.cfg.dt_s());
  const double dt = t.cfg.dt_s();
  ASSERT_GT(rows.front(), 0u);
  const double jerk = t.cfg.limits.max_jerk_mps3;
  const double a0 = a[rows.front() - 1];
  const double v0 = v[rows.front() - 1];
  const double t0 = t.log.num(rows.front(), "t_s");
  for (std::size_t i : rows) {
    ASSERT_GT(i, 0u);
    // Tolerances of 1e-6: the log holds 9 significant digits (%.9g).
    if (t.log.num(i, "t_s") - t0 < a0 / jerk + dt) {
      EXPECT_LE(v[i], v0 + a0 * a0 / (2.0 * jerk) + 1e-6)
          << "commanded speed rises beyond the jerk limit's at t = " << t.log.num(i, "t_s");
    } else {
      EXPECT_LE(v[i], v[i - 1] + 1e-6)
          << "commanded speed rises during the stop at t = " << t.log.num(i, "t_s");
    }
    EXPECT_LE(v[i - 1] - v[i], decel_mps2 * dt + 1e-6) << "at t = " << t.log.num(i, "t_s");
    EXPECT_LE(a[i], decel_mps2 + 1e-6) << "at t = " << t.log.num(i, "t_s");
  }
}

/// While stopped: zero command and the robot truly at rest (ground truth, 0.1 s windows).
void expect_at_rest_while_stopped(const Trial& t, double t0, double t1, double max_speed_mps) {
  const std::vector<std::size_t> rows = rows_in_state(t.log, "stopped", t0, t1);
  ASSERT_FALSE(rows.empty());
  const std::vector<double> cmd = commanded_speed(t.log);
  const std::vector<double> truth = true_robot_speed(t.log, 0.1, t.cfg.dt_s());
  double worst = 0.0, t_worst = 0.0;
  for (std::size_t i : rows) {
    EXPECT_LT(cmd[i], 1e-9) << "commanded motion while stopped at t = " << t.log.num(i, "t_s");
    // A window that reaches back into the ramp-down is not "stopped" yet.
    if (t.log.num(i, "t_s") < t.log.num(rows.front(), "t_s") + 0.1) continue;
    if (truth[i] > worst) {
      worst = truth[i];
      t_worst = t.log.num(i, "t_s");
    }
  }
  EXPECT_LT(worst, max_speed_mps) << "the robot moves while stopped: " << worst
                                  << " m/s (ground truth) at t = " << t_worst;
}

// ---------------------------------------------------------------------------------------------
// tags-vanish: tags hidden 0.3 s from 8 s while walking (shorter than lost_timeout_s); the
// person stops at 14 s for 6 s (stands from ~15 s) and the tags are hidden from 16 s for 2 s.

class TagsVanish : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    trial_ = new Trial(run_scenario("tags_vanish", "tags-vanish", 30.0));
  }
  static void TearDownTestSuite() {
    delete trial_;
    trial_ = nullptr;
  }
  static Trial* trial_;
};
Trial* TagsVanish::trial_ = nullptr;

TEST_F(TagsVanish, BridgesAHidingShorterThanTheTimeoutWhileWalking) {
  const Trial& t = *trial_;
  // Acquired once at the start, then no event until the long hiding.
  ASSERT_FALSE(t.result.events.empty());
  EXPECT_EQ(t.result.events[0].to, "following");
  for (const SafetyEventRecord& e : t.result.events) {
    if (e.t_s > t.result.events[0].t_s) {
      EXPECT_GE(e.t_s, 16.0) << events_text(t.result);
    }
  }
  EXPECT_EQ(rows_in_state(t.log, "following", 7.5, 9.5).size(),
            static_cast<std::size_t>(std::lround(2.0 / t.cfg.dt_s())) + 1);
}

TEST_F(TagsVanish, StopsForPersonLostAfterTheTimeoutThenComesToRest) {
  const Trial& t = *trial_;
  const auto lost = find_event(t.result, "following", "stopping", 10.0);
  ASSERT_TRUE(lost.has_value()) << events_text(t.result);
  EXPECT_EQ(lost->cause, "person lost");
  // Hidden from 16.0 s; the last detections were captured just before: the stop starts
  // lost_timeout_s (0.5 s) later, within a few ticks of capture latency (measured 16.525 s).
  EXPECT_GE(lost->t_s, 16.0 + t.cfg.safety.lost_timeout_s - 0.05);
  EXPECT_LE(lost->t_s, 16.0 + t.cfg.safety.lost_timeout_s + 0.1);
  const auto rest = find_event(t.result, "stopping", "stopped", lost->t_s);
  ASSERT_TRUE(rest.has_value()) << events_text(t.result);
  EXPECT_EQ(rest->cause, "at rest");
  EXPECT_LT(rest->t_s, 18.0);
}

TEST_F(TagsVanish, CommandedSpeedRampsDownWithinTheStopDeceleration) {
  const Trial& t = *trial_;
  const auto lost = find_event(t.result, "following", "stopping", 10.0);
  ASSERT_TRUE(lost.has_value());
  expect_ramp_down(t, rows_in_state(t.log, "stopping", lost->t_s, 1e9),
                   t.cfg.limits.stop_decel_mps2);
  const std::vector<double> v = commanded_speed(t.log);
  for (std::size_t i : rows_in_state(t.log, "stopped", lost->t_s, 1e9)) ASSERT_LT(v[i], 1e-9);
}

// With zero commands and the wheels braked, the simulated robot truly stands while the user
// loads the handle (the environment's load acts on the wheels before the firmware measures
// them: a regression test of the load/measurement ordering in sim_base.cpp).
TEST_F(TagsVanish, RobotIsTrulyAtRestWhileStopped) {
  const Trial& t = *trial_;
  const auto rest = find_event(trial_->result, "stopping", "stopped", 10.0);
  ASSERT_TRUE(rest.has_value());
  expect_at_rest_while_stopped(t, rest->t_s, 30.0, 0.03);
}

TEST_F(TagsVanish, FollowsAgainOnceBothLegsAreSeenSteadily) {
  const Trial& t = *trial_;
  const auto back = find_event(t.result, "stopped", "following", 16.0);
  ASSERT_TRUE(back.has_value()) << "never followed again:\n" << events_text(t.result);
  EXPECT_EQ(back->cause, "person reacquired");
  // The tags are back at 18 s; a steady run of reacquire_s in which EACH leg is seen: the
  // standing person's far leg is hidden behind the near one until they walk on at ~20 s
  // (measured 20.04 s).
  EXPECT_GE(back->t_s, 18.0 + t.cfg.safety.reacquire_s - 0.02);
  EXPECT_LE(back->t_s, 21.0);
  // ... and follows to the end: no other event, the error back to walking size.
  EXPECT_EQ(t.result.events.back().t_s, back->t_s) << events_text(t.result);
  EXPECT_LT(mean_abs(t.log, "err_x_m", 25.0, 30.0), 0.06);
  EXPECT_LT(mean_abs(t.log, "err_y_m", 25.0, 30.0), 0.06);
}

TEST_F(TagsVanish, CommandsStayWithinTheLimits) {
  expect_within_limits(trial_->log, trial_->cfg, "tags-vanish");
  EXPECT_LE(trial_->result.max_accel_mps2, trial_->cfg.limits.max_accel_mps2 + 1e-9);
}

// A person who walks on while unseen is out of view when the tags return: the robot stays
// stopped (the safe outcome, scenarios/tags-vanish.yaml).
TEST(TagsVanishWhileWalkingAway, StopsFromWalkingSpeedAndStaysStopped) {
  const std::string sc = scenario_file("walk_away", R"(name: walk-away
description: "tags hidden from 15 s for 2 s while the person walks on"
path:
  - {name: straight, type: line, length_m: 40.0}
speed: {mode: subject, trial: path1}
events:
  - {type: hide_tags, t_s: 15.0, duration_s: 2.0, leg: both}
)");
  const Trial t = run_scenario("walk_away", sc, 25.0);
  const auto lost = find_event(t.result, "following", "stopping", 10.0, "person lost");
  ASSERT_TRUE(lost.has_value()) << events_text(t.result);
  EXPECT_NEAR(lost->t_s, 15.0 + t.cfg.safety.lost_timeout_s, 0.1);
  const std::vector<std::size_t> rows = rows_in_state(t.log, "stopping", lost->t_s, 1e9);
  ASSERT_FALSE(rows.empty());
  // From walking speed (measured ~1 m/s): a stop of at least v0 / stop_decel.
  const std::vector<double> v = commanded_speed(t.log);
  const double v0 = v[rows.front() - 1];
  EXPECT_GT(v0, 0.5);
  EXPECT_GE(static_cast<double>(rows.size()) * t.cfg.dt_s(),
            v0 / t.cfg.limits.stop_decel_mps2 - 2.0 * t.cfg.dt_s());
  expect_ramp_down(t, rows, t.cfg.limits.stop_decel_mps2);
  // Stopped to the end, no command (the person is ~1.5 m ahead when the tags return).
  EXPECT_EQ(t.result.events.back().to, "stopped") << events_text(t.result);
  const auto rest = find_event(t.result, "stopping", "stopped", lost->t_s);
  ASSERT_TRUE(rest.has_value());
  for (std::size_t i : rows_in_state(t.log, "stopped", rest->t_s, 25.0)) ASSERT_LT(v[i], 1e-9);
  EXPECT_EQ(rows_in_state(t.log, "stopped", rest->t_s, 25.0).size(),
            static_cast<std::size_t>(std::count_if(
                t.log.rows.begin(), t.log.rows.end(), [&](const std::vector<std::string>& row) {
                  return std::strtod(row[0].c_str(), nullptr) >= rest->t_s;
                })));
  expect_within_limits(t.log, t.cfg, "walk-away");
}

// ---------------------------------------------------------------------------------------------
// person-stops: walks, stops for good at 12 s; stop-and-go: stops of 3, 5 and 2 s at 12, 27, 44.

TEST(PersonStops, RobotComesToRestBesideTheStandingPersonWithoutAStop) {
  const Trial t = run_scenario("person_stops", "person-stops", 30.0);
  // The person stands from about 13 s (a step to stop); the robot settles within ~3 s.
  const std::vector<double> robot = true_robot_speed(t.log, 0.5, t.cfg.dt_s());
  const std::vector<double> person = true_person_speed(t.log, 0.5, t.cfg.dt_s());
  EXPECT_LT(range_over(t.log, person, 14.0, 30.0).max, 0.01);
  const Range r = range_over(t.log, robot, 16.5, 30.0);
  EXPECT_LT(r.max, 0.03) << "robot speed while the person stands (m/s)";
  // Beside them at the target. Measured 0.1 cm, 2.4 cm in the ideal world; 3.0 cm in x in the
  // realistic one, where the robot's belief of the calves (tape-measured radius, attachment
  // placed within millimetres, cameras calibrated, world_deviation.hpp) is a few cm off.
  EXPECT_LT(mean_abs(t.log, "err_x_m", 25.0, 30.0), 0.05);
  EXPECT_LT(mean_abs(t.log, "err_y_m", 25.0, 30.0), 0.04);
  // A standing person is not a lost person: the robot keeps following (one event: acquired).
  ASSERT_EQ(t.result.events.size(), 1u) << events_text(t.result);
  EXPECT_EQ(t.result.events[0].to, "following");
  EXPECT_TRUE(rows_in_state(t.log, "stopping", 3.0, 30.0).empty());
  expect_within_limits(t.log, t.cfg, "person-stops");
}

TEST(StopAndGo, RobotRestsWhileThePersonStandsAndFollowsAgain) {
  const Trial t = run_scenario("stop_and_go", "stop-and-go", 40.0);
  const std::vector<double> robot = true_robot_speed(t.log, 0.5, t.cfg.dt_s());
  const std::vector<double> person = true_person_speed(t.log, 0.5, t.cfg.dt_s());
  // Stop at 27 s for 5 s: the person stands from ~28 to 32 s.
  EXPECT_LT(range_over(t.log, person, 28.6, 32.0).max, 0.01);
  // The improved tracker lags a stop (it overshoots by about 35-40 cm and creeps back): two
  // seconds after the stop the robot still creeps at a few cm/s (measured 0.070 m/s at most
  // with the heel-rise gait; docs/improved-method.md), well below walking pace.
  EXPECT_LT(range_over(t.log, robot, 30.0, 32.0).max, 0.08);
  // Walking again: the robot keeps the person's pace and the target (measured ~1-2 cm).
  const double vp = range_over(t.log, person, 35.0, 40.0).mean;
  const double vr = range_over(t.log, robot, 35.0, 40.0).mean;
  EXPECT_GT(vp, 0.8);
  EXPECT_NEAR(vr, vp, 0.05);
  EXPECT_LT(mean_abs(t.log, "err_x_m", 35.0, 40.0), 0.05);
  EXPECT_LT(mean_abs(t.log, "err_y_m", 35.0, 40.0), 0.05);
  int not_following = 0;
  for (std::size_t i = 0; i < t.log.rows.size(); ++i)
    if (t.log.num(i, "t_s") >= 2.5 && t.log.cell(i, "safety_state") != "following") ++not_following;
  EXPECT_EQ(not_following, 0) << "the robot left following:\n" << events_text(t.result);
  expect_within_limits(t.log, t.cfg, "stop-and-go");
}

// ---------------------------------------------------------------------------------------------
// handle-push: the person stops at 12 s for 5 s (stands ~13-17 s); a push of (120, 40, -80) N
// on the handle at 12.5 s for 1.5 s on top of the arm's force: the 3-axis load (the
// supervisor's measure) is over the 120 N limit.

class HandlePush : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    trial_ = new Trial(run_scenario("handle_push", "handle-push", 24.0));
  }
  static void TearDownTestSuite() {
    delete trial_;
    trial_ = nullptr;
  }
  static Trial* trial_;
};
Trial* HandlePush::trial_ = nullptr;

TEST_F(HandlePush, HardPushBrakesWithinTheMaximumDeceleration) {
  const Trial& t = *trial_;
  const auto brake = find_event(t.result, "following", "stopping", 10.0);
  ASSERT_TRUE(brake.has_value()) << events_text(t.result);
  EXPECT_NE(brake->cause.find("handle"), std::string::npos) << brake->cause;
  EXPECT_GE(brake->t_s, 12.5);
  EXPECT_LE(brake->t_s, 12.5 + 3.0 * t.cfg.dt_s());
  // The logged 3-axis force is over the limit while the push lasts, and under it before.
  const std::vector<double> fx = t.log.column("force_x_n");
  const std::vector<double> fy = t.log.column("force_y_n");
  const std::vector<double> fz = t.log.column("force_z_n");
  std::vector<double> f(fx.size());
  for (std::size_t i = 0; i < fx.size(); ++i) f[i] = std::hypot(fx[i], fy[i], fz[i]);
  EXPECT_GT(range_over(t.log, f, 12.55, 13.95).min, t.cfg.safety.handle_force_limit_n);
  EXPECT_LT(range_over(t.log, f, 2.0, 12.45).max, t.cfg.safety.handle_force_limit_n);
  expect_ramp_down(t, rows_in_state(t.log, "stopping", brake->t_s, 1e9),
                   t.cfg.limits.max_accel_mps2);
  const auto rest = find_event(t.result, "stopping", "stopped", brake->t_s);
  ASSERT_TRUE(rest.has_value()) << events_text(t.result);
  EXPECT_LT(rest->t_s, 14.0);
  // Held (no following) while the load lasts.
  EXPECT_TRUE(rows_in_state(t.log, "following", brake->t_s + 0.01, 14.0).empty());
}

// Under the load the stopped robot holds still (ground truth), as the same ordering requires.
// spec/system.md section 6: "brake and hold still until the load eases".
TEST_F(HandlePush, RobotHoldsStillUnderTheLoad) {
  const Trial& t = *trial_;
  const auto rest = find_event(t.result, "stopping", "stopped", 10.0);
  ASSERT_TRUE(rest.has_value());
  expect_at_rest_while_stopped(t, rest->t_s, 14.0, 0.03);
}

TEST_F(HandlePush, FollowsAgainReacquireTimeAfterTheLoadEases) {
  const Trial& t = *trial_;
  const auto back = find_event(t.result, "stopped", "following", 12.0);
  ASSERT_TRUE(back.has_value()) << "never followed again:\n" << events_text(t.result);
  // The push ends at 14.0 s; held for reacquire_s after the load falls below the release
  // force (measured 14.508 s).
  EXPECT_GE(back->t_s, 14.0 + t.cfg.safety.reacquire_s - 0.02);
  EXPECT_LE(back->t_s, 14.0 + t.cfg.safety.reacquire_s + 0.5);
  EXPECT_EQ(t.result.events.back().t_s, back->t_s) << events_text(t.result);
  // Walking again from ~17 s: back at the target.
  EXPECT_LT(mean_abs(t.log, "err_x_m", 20.0, 24.0), 0.06);
  EXPECT_LT(mean_abs(t.log, "err_y_m", 20.0, 24.0), 0.06);
}

TEST_F(HandlePush, CommandsStayWithinTheLimits) {
  expect_within_limits(trial_->log, trial_->cfg, "handle-push");
  EXPECT_LE(trial_->result.max_accel_mps2, trial_->cfg.limits.max_accel_mps2 + 1e-9);
}

// A push while walking at full speed: a brake, faster than the controlled stop.
TEST(PushWhileWalking, BrakesFasterThanAControlledStop) {
  const std::string sc = scenario_file("push_walking", R"(name: push-walking
description: "a (120, 40, -80) N push at 12 s for 1.5 s while walking"
path:
  - {name: straight, type: line, length_m: 40.0}
speed: {mode: subject, trial: path1}
events:
  - {type: push, t_s: 12.0, duration_s: 1.5, force_n: [120.0, 40.0, -80.0]}
)");
  const Trial t = run_scenario("push_walking", sc, 16.0);
  const auto brake = find_event(t.result, "following", "stopping", 10.0, "handle");
  ASSERT_TRUE(brake.has_value()) << events_text(t.result);
  EXPECT_NEAR(brake->t_s, 12.0, 3.0 * t.cfg.dt_s());
  const std::vector<std::size_t> rows = rows_in_state(t.log, "stopping", brake->t_s, 1e9);
  ASSERT_FALSE(rows.empty());
  expect_ramp_down(t, rows, t.cfg.limits.max_accel_mps2);
  const std::vector<double> v = commanded_speed(t.log);
  const double v0 = v[rows.front() - 1];
  EXPECT_GT(v0, 0.5);
  const double stop_s = static_cast<double>(rows.size()) * t.cfg.dt_s();
  EXPECT_LT(stop_s, v0 / t.cfg.limits.stop_decel_mps2) << "not a brake: " << stop_s << " s";
  expect_within_limits(t.log, t.cfg, "push-walking");
}

// The other built-in walks within the limits too (short cuts of each).
TEST(Limits, EveryWalkingScenarioStaysWithinSpeedAndAcceleration) {
  for (const char* sc : {"straight", "speed-sweep", "sharp-turn", "paper-path"}) {
    const Trial t = run_scenario(std::string("limits_") + sc, sc, 25.0);
    expect_within_limits(t.log, t.cfg, sc);
    EXPECT_LE(t.result.max_accel_mps2, t.cfg.limits.max_accel_mps2 + 1e-9) << sc;
    EXPECT_LE(t.result.max_speed_mps, t.cfg.limits.max_speed_mps + 1e-9) << sc;
    EXPECT_GT(t.result.max_speed_mps, 0.5) << sc;
  }
}

// ---------------------------------------------------------------------------------------------
// The operator's e-stop (scenario events estop and reset, docs/scenarios.md): the person
// walks from 2 s and stands from 3 s to 9 s beside the robot. The e-stop engaged at 4 s for
// 1 s latches (ISO 13850): a reset while it is engaged (4.5 s) is ignored, and released at 5 s
// the robot stays in estop, wheels cut, until the reset at 7 s; then stopped, and following
// again once the person is seen steadily (both legs: when they walk on at 9 s). Under the old
// rule the release itself went to stopped.
TEST(OperatorEstop, LatchesUntilTheResetAfterTheRelease) {
  const std::string sc = scenario_file("estop_reset", R"(name: estop-reset
description: "the operator's e-stop at 4 s for 1 s, a reset during it and one at 7 s"
path:
  - {name: straight, type: line, length_m: 40.0}
speed: {mode: subject, trial: path1}
events:
  - {type: stop, t_s: 3.0, duration_s: 6.0}
  - {type: estop, t_s: 4.0, duration_s: 1.0}
  - {type: reset, t_s: 4.5}
  - {type: reset, t_s: 7.0}
)");
  const Trial t = run_scenario("estop_reset", sc, 12.0);
  const double dt = t.cfg.dt_s();
  const auto engaged = find_event(t.result, "following", "estop", 3.0, "operator e-stop");
  ASSERT_TRUE(engaged.has_value()) << events_text(t.result);
  EXPECT_NEAR(engaged->t_s, 4.0, 1.5 * dt);
  const auto ignored = find_event(t.result, "estop", "estop", 4.0, "reset ignored");
  ASSERT_TRUE(ignored.has_value()) << events_text(t.result);
  EXPECT_NEAR(ignored->t_s, 4.5, 1.5 * dt);
  const auto released = find_event(t.result, "estop", "estop", 4.0, "awaiting reset");
  ASSERT_TRUE(released.has_value()) << events_text(t.result);
  EXPECT_NEAR(released->t_s, 5.0, 1.5 * dt);
  const auto reset = find_event(t.result, "estop", "stopped", 4.0, "e-stop reset");
  ASSERT_TRUE(reset.has_value()) << events_text(t.result);
  EXPECT_NEAR(reset->t_s, 7.0, 1.5 * dt);
  const auto again = find_event(t.result, "stopped", "following", 7.0, "person reacquired");
  ASSERT_TRUE(again.has_value()) << events_text(t.result);
  EXPECT_GE(again->t_s, reset->t_s + t.cfg.safety.reacquire_s);
  // From the e-stop to the reset: every tick in estop, with no commanded motion.
  const std::vector<double> v = commanded_speed(t.log);
  int rows = 0;
  for (std::size_t i = 0; i < t.log.rows.size(); ++i) {
    const double ti = t.log.num(i, "t_s");
    // The log's times have 9 significant digits.
    if (ti < engaged->t_s - 1e-6 || ti >= reset->t_s - 1e-6) continue;
    ++rows;
    EXPECT_EQ(t.log.cell(i, "safety_state"), "estop") << "t = " << ti;
    EXPECT_EQ(v[i], 0.0) << "t = " << ti;
  }
  EXPECT_GT(rows, 350);  // 3 s at 120 Hz
}

// A loop stall (scenario event loop_stall: the tick due at 8 s comes 0.3 s late, longer than
// the MCU's 100 ms command timeout) while following at walking speed: an overrun and a stall
// in summary.json's `loop`, the event "loop stall" (stopping), and following again only after
// a steady reacquire of reacquire_s (0.5 s) from the tick after it.
TEST(LoopStall, IsCountedInTheSummaryStopsTheRobotAndNeedsASteadyReacquire) {
  const std::string sc = scenario_file("loop_stall", R"(name: loop-stall
description: "the loop starved for 0.3 s at 8 s while following"
path:
  - {name: straight, type: line, length_m: 40.0}
speed: {mode: subject, trial: path1}
events:
  - {type: loop_stall, t_s: 8.0, duration_s: 0.3}
)");
  const Trial t = run_scenario("loop_stall", sc, 12.0);
  EXPECT_EQ(t.result.loop.stalls, 1);
  EXPECT_EQ(t.result.loop.overruns, 1);
  EXPECT_NEAR(t.result.loop.max_late_s, 0.3, 0.01);
  const Json s = Json::parse(read_text(t.result.out_dir / "summary.json"));
  EXPECT_EQ(s["loop"]["stalls"].number, 1.0);
  EXPECT_EQ(s["loop"]["overruns"].number, 1.0);
  EXPECT_NEAR(s["loop"]["max_late_ms"].number, 300.0, 10.0);
  EXPECT_EQ(s["loop"]["ticks"].number, static_cast<double>(t.log.rows.size()));
  const auto stall = find_event(t.result, "following", "stopping", 7.0, "loop stall");
  ASSERT_TRUE(stall.has_value()) << events_text(t.result);
  EXPECT_NEAR(stall->t_s, 8.3, 0.02);
  const auto back = find_event(t.result, "stopped", "following", stall->t_s, "reacquired");
  ASSERT_TRUE(back.has_value()) << events_text(t.result);
  EXPECT_GE(back->t_s, stall->t_s + t.cfg.safety.reacquire_s);
}

}  // namespace
}  // namespace canefollow::e2e
