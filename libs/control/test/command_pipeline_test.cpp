#include "canefollow/control/command_pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "limit_checker.hpp"

namespace canefollow {
namespace {

constexpr double kDt = 1.0 / 120.0;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

ControlInputs healthy(double x, double y, double theta) {
  ControlInputs in;
  in.est_phc = {x, y, theta};
  in.phc_rate_body = {0.0, 0.0, 0.0};
  in.robot_twist_meas = {0.0, 0.0, 0.0};
  in.left_seen = true;
  in.right_seen = true;
  in.base.valid = true;
  in.base.link_ok = true;
  return in;
}

void expect_wheels_are_ik_of_logged(const CommandPipeline& p, const TickCommand& c) {
  const WheelSpeeds ik = p.kinematics().inverse(c.cmd_body);
  for (int j = 0; j < kNumWheels; ++j) {
    ASSERT_TRUE(std::isfinite(c.w_radps[j]));
    EXPECT_NEAR(c.w_radps[j], ik[j], 1e-9);
    EXPECT_LE(std::abs(c.w_radps[j]), BaseConfig{}.max_wheel_radps + 1e-9);
  }
}

TEST(CommandPipeline, FollowsAfterReacquireThenStopsWhenPersonLost) {
  const Config cfg;
  CommandPipeline p(cfg);
  LimitChecker chk(cfg.limits, cfg.base);
  // The person 0.2 m further ahead than the target: following must drive forward.
  double t = 0.0;
  TickCommand c;
  for (; t < 0.5 - 1e-9; t += kDt) {
    c = p.step(t, kDt, healthy(0.55, 0.45, 0.0));
    EXPECT_EQ(c.state, SafetyState::kIdle);
    EXPECT_EQ(c.cmd_body.vx_mps, 0.0);
  }
  for (int k = 0; k < 60; ++k, t += kDt) {
    c = p.step(t, kDt, healthy(0.55, 0.45, 0.0));
    chk.check(c.cmd_body, kDt);
    expect_wheels_are_ik_of_logged(p, c);
  }
  EXPECT_EQ(c.state, SafetyState::kFollowing);
  EXPECT_GT(c.cmd_body.vx_mps, 0.3);
  EXPECT_TRUE(c.enable);
  for (double w : c.w_radps) EXPECT_GT(w, 0.0);  // forward: every wheel rolls forward
  // Person lost: after lost_timeout_s a controlled stop at stop_decel, then stopped.
  ControlInputs lost = healthy(0.55, 0.45, 0.0);
  lost.left_seen = lost.right_seen = false;
  bool stopped = false;
  for (int k = 0; k < 600 && !stopped; ++k, t += kDt) {
    c = p.step(t, kDt, lost);
    chk.check(c.cmd_body, kDt);
    stopped = c.state == SafetyState::kStopped;
  }
  EXPECT_TRUE(stopped);
  EXPECT_NEAR(c.cmd_body.vx_mps, 0.0, 1e-4);
  EXPECT_EQ(p.supervisor().event(p.supervisor().retained_events() - 2).cause,
            std::string("person lost"));
}

TEST(CommandPipeline, EstopZeroesAtOnce) {
  const Config cfg;
  CommandPipeline p(cfg);
  double t = 0.0;
  for (int k = 0; k < 120; ++k, t += kDt) p.step(t, kDt, healthy(0.7, 0.45, 0.0));
  ControlInputs e = healthy(0.7, 0.45, 0.0);
  e.operator_estop = true;
  const TickCommand c = p.step(t, kDt, e);
  EXPECT_EQ(c.state, SafetyState::kEstop);
  EXPECT_TRUE(c.estop);
  EXPECT_FALSE(c.enable);
  for (double w : c.w_radps) EXPECT_EQ(w, 0.0);
  EXPECT_EQ(c.cmd_body.vx_mps, 0.0);
}

// The wheels' measured speeds for a body twist (what the STATUS reports).
WheelSpeeds wheels_of(const CommandPipeline& p, const BodyTwist& v) {
  return p.kinematics().inverse(v);
}

// Following a person 0.8 m further ahead than the target, the wheels tracking the command,
// until the command is fast: returns the time of the next tick.
double follow_until_fast(CommandPipeline& p, double min_speed_mps, TickCommand& c) {
  double t = 0.0;
  for (int k = 0; k < 600; ++k, t += kDt) {
    ControlInputs in = healthy(1.15, 0.45, 0.0);
    in.robot_twist_meas = c.cmd_body;
    in.base.w_meas_radps = wheels_of(p, c.cmd_body);
    c = p.step(t, kDt, in);
    if (c.state == SafetyState::kFollowing && c.cmd_body.vx_mps > min_speed_mps) break;
  }
  return t + kDt;
}

// A loop stall (the tick comes 0.3 s late; meanwhile the MCU's watchdog ramped the wheels
// down to 0.2 m/s) while following at over 1 m/s: the limiter restarts from the measured
// 0.2 m/s, so the commands from the stall on are one ramp within every limit from there; the
// robot stops, reacquires, and follows again with a ramp. Without the resync the tick after
// the stall commanded the pre-stall speed minus one tick of deceleration (about 1 m/s) to
// wheels turning at 0.2 m/s.
TEST(CommandPipeline, AStallThenResumeIsARampFromTheMeasuredSpeed) {
  const Config cfg;
  CommandPipeline p(cfg);
  TickCommand c;
  double t = follow_until_fast(p, 1.0, c);
  ASSERT_GT(c.cmd_body.vx_mps, 1.0);
  t += 0.3;
  const BodyTwist measured{0.2, 0.0, 0.0};
  ControlInputs in = healthy(1.15, 0.45, 0.0);
  in.loop_stalled = true;
  in.robot_twist_meas = measured;
  in.base.w_meas_radps = wheels_of(p, measured);
  c = p.step(t, 0.1, in);  // the loop clamps dt to 0.1 s
  EXPECT_EQ(c.state, SafetyState::kStopping);
  EXPECT_STREQ(c.event.cause, "loop stall");
  ASSERT_TRUE(c.resynced);
  EXPECT_NEAR(c.resync_body.vx_mps, 0.2, 1e-9);
  // The first command after the stall: one period's step of the stop from 0.2 (the ramp
  // starts at the resync, not 0.1 s before it).
  EXPECT_LE(c.cmd_body.vx_mps, 0.2);
  EXPECT_GE(c.cmd_body.vx_mps, 0.2 - cfg.limits.max_accel_mps2 * kDt);
  LimitChecker chk(cfg.limits, cfg.base);
  chk.restart(c.resync_body);
  chk.check(c.cmd_body, kDt);
  bool stopped = false;
  bool following = false;
  double max_speed_after = 0.0;
  for (int k = 0; k < 360; ++k) {
    t += kDt;
    ControlInputs next = healthy(1.15, 0.45, 0.0);
    next.robot_twist_meas = c.cmd_body;
    next.base.w_meas_radps = wheels_of(p, c.cmd_body);
    c = p.step(t, kDt, next);
    ASSERT_FALSE(c.resynced) << k;
    chk.check(c.cmd_body, kDt);
    stopped = stopped || c.state == SafetyState::kStopped;
    following = following || (stopped && c.state == SafetyState::kFollowing);
    max_speed_after = std::max(max_speed_after, c.cmd_body.vx_mps);
  }
  EXPECT_TRUE(stopped);
  EXPECT_TRUE(following);
  EXPECT_GT(max_speed_after, 0.5);  // it did follow again, through the same limits
}

// After a stop (the person lost for 1.5 s), following resumes with the person 0.8 m further
// ahead than the target, walking at 0.8 m/s all along: for safety.resume_window_s (3 s) and
// then until the controller's request first fits within it (caught up), the command's speed
// stays at or below 0.8 + catchup_margin_mps (0.5) = 1.3 m/s (the estimated speed is exact
// here, so its low-pass is too). The gap closes at about 0.5 m/s, in 0.8 / 0.5 = 1.6 s plus
// the ramp and the controller's settling, so the cap lifts soon after the 3 s; after it lifts the
// robot walks at the person's pace, never a sprint: the whole resume stays within 1.3 m/s. Without
// the cap the resumed command ran to the speed limit at once (seen: 1.99 m/s to catch 25 cm); with
// a cap lifted on time alone, to the 2 m/s limit at its end.
TEST(CommandPipeline, CatchUpAfterAResumeIsBoundedByThePersonsSpeedPlusTheMargin) {
  const Config cfg;
  ASSERT_DOUBLE_EQ(cfg.safety.resume_window_s, 3.0);
  ASSERT_DOUBLE_EQ(cfg.safety.catchup_margin_mps, 0.5);
  CommandPipeline p(cfg);
  const double u_person = 0.8;
  double t = 0.0;
  TickCommand c;
  // The person at (x, 0.45) in the body frame walking straight ahead at u_person, seen from
  // the robot moving at the last command: the apparent rate d/dt p = u - v - wz x p.
  double x_person = 0.35;  // body frame, integrated from the relative motion
  auto walking = [&](double x, bool seen) {
    ControlInputs in = healthy(x, 0.45, 0.0);
    const BodyTwist v = c.cmd_body;
    in.robot_twist_meas = v;
    in.base.w_meas_radps = wheels_of(p, v);
    in.phc_rate_body = {u_person - v.vx_mps + v.wz_radps * 0.45, -v.vy_mps - v.wz_radps * x,
                        -v.wz_radps};
    in.left_seen = in.right_seen = seen;
    return in;
  };
  // At the target: idle -> following (no cap from idle), then lost for 1.5 s.
  for (; t < 1.0; t += kDt) c = p.step(t, kDt, walking(0.35, true));
  ASSERT_EQ(c.state, SafetyState::kFollowing);
  for (const double t_end = t + 1.5; t < t_end; t += kDt) c = p.step(t, kDt, walking(0.35, false));
  ASSERT_EQ(c.state, SafetyState::kStopped);
  x_person = 1.15;
  double t_resume = -1.0;
  double t_lifted = -1.0;
  double max_capped = 0.0;
  double max_resumed = 0.0;
  for (const double t_end = t + 8.0; t < t_end; t += kDt) {
    c = p.step(t, kDt, walking(x_person, true));
    // The person's position in the new body frame: it walks u_person, the robot cmd_body.
    x_person += (u_person - c.cmd_body.vx_mps) * kDt;
    if (c.has_event && c.event.to == SafetyState::kFollowing) {
      EXPECT_EQ(c.event.from, SafetyState::kStopped);
      t_resume = t;
    }
    if (t_resume < 0.0) continue;
    const double speed = std::hypot(c.cmd_body.vx_mps, c.cmd_body.vy_mps);
    max_resumed = std::max(max_resumed, speed);
    if (std::isfinite(c.speed_cap_mps)) {
      EXPECT_LT(t_lifted, 0.0) << "the cap came back after it lifted";
      EXPECT_NEAR(c.speed_cap_mps, 1.3, 1e-9);
      max_capped = std::max(max_capped, speed);
    } else if (t_lifted < 0.0) {
      t_lifted = t;
    }
  }
  ASSERT_GT(t_resume, 0.0);
  ASSERT_GT(t_lifted, t_resume);
  EXPECT_GE(t_lifted - t_resume, 3.0 - 1e-6);  // the window
  EXPECT_LT(t_lifted - t_resume, 5.0);         // and soon after it, caught up
  EXPECT_GT(max_capped, 1.25);                 // it does catch up at the capped speed
  EXPECT_LE(max_resumed, 1.3 + 1e-9);          // and never sprints, before or after the cap lifts
  EXPECT_NEAR(x_person, 0.35, 0.05);           // back at the target
}

TEST(CommandPipeline, SeededGarbageKeepsEveryLimitAndNoNan) {
  const Config cfg;
  CommandPipeline p(cfg);
  LimitChecker chk(cfg.limits, cfg.base);
  std::mt19937 rng(424242);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double specials[] = {kNan, kInf, -kInf, 1e300, -1e300};
  auto garbage = [&](double v) {
    const double r = u01(rng);
    if (r < 0.003) return specials[rng() % 5];
    if (r < 0.03) return v + 5.0 * u(rng);  // jumps of metres
    return v;
  };
  int cut_ticks = 0;
  int follow_ticks = 0;
  int events = 0;
  double t = 0.0;
  // The person wanders around the target; the inputs are corrupted now and then.
  Pose2 person{0.35, 0.45, 0.0};
  bool visible = true;
  bool estop = false;
  double force = 0.0;
  for (int k = 0; k < 30000; ++k, t += kDt) {
    person.x = std::clamp(person.x + 0.01 * u(rng), -0.5, 1.5);
    person.y = std::clamp(person.y + 0.01 * u(rng), -0.5, 1.5);
    person.theta += 0.01 * u(rng);
    if (u01(rng) < (visible ? 0.002 : 0.01)) visible = !visible;
    if (u01(rng) < (estop ? 0.01 : 0.0005)) estop = !estop;
    if (u01(rng) < 0.002) force = 200.0 * u01(rng);
    ControlInputs in = healthy(garbage(person.x), garbage(person.y), garbage(person.theta));
    in.phc_rate_body = {garbage(0.0), garbage(0.0), garbage(0.0)};
    in.robot_twist_meas = {garbage(p.limiter().velocity().vx_mps), garbage(0.0), garbage(0.0)};
    in.left_seen = visible && u01(rng) < 0.9;
    in.right_seen = visible && u01(rng) < 0.9;
    in.operator_estop = estop;
    in.operator_reset = u01(rng) < 0.01;
    in.base.watchdog_tripped = u01(rng) < 0.0005;
    in.loop_stalled = u01(rng) < 0.0005;
    in.base.link_ok = u01(rng) > 0.0005;
    in.base.motor_fault = u01(rng) < 0.0002;
    in.base.force_n.x() = garbage(force);
    in.base.w_meas_radps = {garbage(0.0), garbage(0.0), garbage(0.0), garbage(0.0)};
    const TickCommand c = p.step(t, kDt, in);
    events += c.has_event ? 1 : 0;
    if (c.action == SafetyAction::kCut) {
      // The one intended exception to the ramps: zero at once, motion disabled.
      ++cut_ticks;
      EXPECT_FALSE(c.enable);
      for (double w : c.w_radps) EXPECT_EQ(w, 0.0);
      chk.restart();
      continue;
    }
    follow_ticks += c.action == SafetyAction::kFollow ? 1 : 0;
    if (c.resynced) chk.restart(c.resync_body);  // the wheels were at resync_body
    chk.check(c.cmd_body, kDt);
    expect_wheels_are_ik_of_logged(p, c);
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "first failure at tick " << k;
      break;
    }
  }
  std::printf("[ garbage  ] follow ticks %d, cut ticks %d, events %d, max speed %.3f m/s\n",
              follow_ticks, cut_ticks, events, chk.max_speed_seen);
  // The scenario exercised following, cuts and many transitions.
  EXPECT_GT(follow_ticks, 3000);
  EXPECT_GT(cut_ticks, 100);
  EXPECT_GT(events, 20);
}

// The motion envelope (control.envelope). Person at the target (0.35, 0.45), |p*| = 0.5701 m.
TEST(MotionEnvelope, CapsTheSpeedToThePersonsPlusTheTurnAboutTheTargetPlusTheMargin) {
  // Robot at 1.0 m/s, the person's apparent rate -0.2 m/s: the person walks at u = 0.8 m/s,
  // not turning (w_p = 0). A request of 2.0 m/s turning at 0.3 rad/s: |wz| <= 0 + 0.5 keeps
  // it; |v| <= 0.8 + 0.3 * 0.5701 + 0.5 = 1.47103 m/s.
  BodyTwist request{2.0, 0.0, 0.3};
  const double r = std::hypot(0.35, 0.45);
  EXPECT_TRUE(apply_motion_envelope(request, {0.35, 0.45, 0.0}, {-0.2, 0.0, 0.0}, {1.0, 0.0, 0.0},
                                    r, 0.5, 0.5));
  EXPECT_NEAR(request.vx_mps, 0.8 + 0.3 * r + 0.5, 1e-12);
  EXPECT_NEAR(request.vx_mps, 1.47103, 1e-5);
  EXPECT_EQ(request.vy_mps, 0.0);
  EXPECT_EQ(request.wz_radps, 0.3);
  // The direction is kept: (1.2, -1.6) (|v| = 2) to the same cap, scaled by 1.47103 / 2.
  BodyTwist diag{1.2, -1.6, 0.3};
  apply_motion_envelope(diag, {0.35, 0.45, 0.0}, {-0.2, 0.0, 0.0}, {1.0, 0.0, 0.0}, r, 0.5, 0.5);
  EXPECT_NEAR(diag.vx_mps, 1.2 * 1.47103 / 2.0, 1e-5);
  EXPECT_NEAR(diag.vy_mps, -1.6 * 1.47103 / 2.0, 1e-5);
}

TEST(MotionEnvelope, NoSpinOrReversalBeyondWhatThePersonsMotionExplains) {
  // A standing person (u = 0) turning at 0.2 rad/s (rate 0.2, robot still): a request to spin
  // at -2.0 rad/s is held to |wz| <= 0.2 + 0.5 = 0.7; a reversal at 1.8 m/s to
  // 0 + 0.7 * 0.5701 + 0.5 = 0.8991 m/s.
  const double r = std::hypot(0.35, 0.45);
  BodyTwist request{-1.8, 0.0, -2.0};
  EXPECT_TRUE(apply_motion_envelope(request, {0.35, 0.45, 0.0}, {0.0, 0.0, 0.2}, {0.0, 0.0, 0.0}, r,
                                    0.5, 0.5));
  EXPECT_NEAR(request.wz_radps, -0.7, 1e-12);
  EXPECT_NEAR(request.vx_mps, -(0.7 * r + 0.5), 1e-12);
  // Within the envelope nothing changes; unknown motion (NaN rate) leaves the request as it is.
  BodyTwist small{0.3, 0.1, 0.1};
  EXPECT_FALSE(apply_motion_envelope(small, {0.35, 0.45, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, r,
                                     0.5, 0.5));
  EXPECT_EQ(small.vx_mps, 0.3);
  BodyTwist unknown{3.0, 0.0, 3.0};
  EXPECT_FALSE(apply_motion_envelope(unknown, {0.35, 0.45, 0.0}, {kNan, kNan, kNan},
                                     {0.0, 0.0, 0.0}, r, 0.5, 0.5));
  EXPECT_EQ(unknown.vx_mps, 3.0);
}

TEST(MotionEnvelope, TheImprovedPipelineCapsAndThePapersDoesNot) {
  // A standing person 0.6 m further ahead than the target: the PID asks for 4 * 0.6 = 2.4 m/s
  // and more; the improved method's envelope holds the request to 0 + 0 + 0.5 m/s (the wheels
  // then ramp to it), the paper's method has no envelope and reaches the 2.0 m/s limit.
  for (const Method m : {Method::kImproved, Method::kPaper}) {
    Config cfg;
    cfg.method = m;
    CommandPipeline p(cfg);
    double t = 0.0;
    TickCommand c;
    for (int k = 0; k < 240; ++k, t += kDt) c = p.step(t, kDt, healthy(0.95, 0.45, 0.0));
    ASSERT_EQ(c.state, SafetyState::kFollowing);
    if (m == Method::kImproved) {
      EXPECT_TRUE(c.envelope_capped);
      EXPECT_NEAR(std::hypot(c.cmd_body.vx_mps, c.cmd_body.vy_mps), 0.5, 1e-6);
    } else {
      EXPECT_FALSE(c.envelope_capped);
      EXPECT_NEAR(std::hypot(c.cmd_body.vx_mps, c.cmd_body.vy_mps), cfg.limits.max_speed_mps, 1e-6);
    }
  }
}

}  // namespace
}  // namespace canefollow
