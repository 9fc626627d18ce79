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
    in.base.link_ok = u01(rng) > 0.0005;
    in.base.motor_fault = u01(rng) < 0.0002;
    in.base.force_x_n = garbage(force);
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

}  // namespace
}  // namespace canefollow
