#include "canefollow/control/following_controller.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <string>

#include "canefollow/config/validated_config.hpp"

namespace canefollow {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The gains these tests were worked out with, independent of the defaults (which are tuned in
// the simulator): the integrator is capped at 0.3 m/s (i_limit), so the PID alone cannot carry
// a walking speed and the steady error shows what each improved-method switch contributes.
// The comparisons of the two methods use the defaults instead (defaults_for below).
Config config_for(Method m) {
  Config cfg;
  cfg.method = m;
  cfg.control.pid_x = {3.0, 0.5, 0.05, 10.0, 0.3, 2.0};
  cfg.control.pid_y = {3.0, 0.5, 0.05, 10.0, 0.3, 1.5};
  cfg.control.pid_theta = {3.0, 0.3, 0.05, 10.0, 0.5, 2.5};
  cfg.control.latency_s = 0.060;
  return cfg;
}

// A controller that is proportional only (kp = 1) on every axis, so one tick shows the sign.
Config proportional_only(Method m) {
  Config cfg = config_for(m);
  cfg.control.pid_x = {1.0, 0.0, 0.0, 10.0, 0.0, 10.0};
  cfg.control.pid_y = {1.0, 0.0, 0.0, 10.0, 0.0, 10.0};
  cfg.control.pid_theta = {1.0, 0.0, 0.0, 10.0, 0.0, 10.0};
  return cfg;
}

FollowingInputs at(double x, double y, double theta) {
  FollowingInputs in;
  in.est_phc = {x, y, theta};
  return in;
}

TEST(FollowingController, PersonAheadOfTargetDrivesForward) {
  FollowingController c(proportional_only(Method::kPaper));
  // x_hc = 0.45 > x_target = 0.35: e_x = -0.1, vx = -kp e_x = +0.1.
  const BodyTwist v = c.step(0.01, at(0.45, 0.45, 0.0));
  EXPECT_NEAR(v.vx_mps, 0.1, 1e-12);
  EXPECT_NEAR(v.vy_mps, 0.0, 1e-12);
  EXPECT_NEAR(v.wz_radps, 0.0, 1e-12);
}

TEST(FollowingController, PersonFurtherLeftThanTargetDrivesLeft) {
  FollowingController c(proportional_only(Method::kPaper));
  // y_hc = 0.55 > y_target = 0.45: e_y = -0.1, vy = +0.1 (left).
  const BodyTwist v = c.step(0.01, at(0.35, 0.55, 0.0));
  EXPECT_NEAR(v.vx_mps, 0.0, 1e-12);
  EXPECT_NEAR(v.vy_mps, 0.1, 1e-12);
}

TEST(FollowingController, PersonTurnedLeftTurnsRobotCounterClockwise) {
  FollowingController c(proportional_only(Method::kPaper));
  // theta_hc = 0.2 > 0: e_theta = -0.2, wz = +0.2 (counter-clockwise).
  const BodyTwist v = c.step(0.01, at(0.35, 0.45, 0.2));
  EXPECT_NEAR(v.wz_radps, 0.2, 1e-12);
}

TEST(FollowingController, SideLeftMirrorsTheTargetY) {
  Config cfg = proportional_only(Method::kPaper);
  cfg.side = Side::kLeft;
  FollowingController c(cfg);
  EXPECT_DOUBLE_EQ(c.target().y, -0.45);
  // The person exactly at the mirrored target: no command.
  const BodyTwist v = c.step(0.01, at(0.35, -0.45, 0.0));
  EXPECT_NEAR(v.vy_mps, 0.0, 1e-12);
}

TEST(FollowingController, HeadingErrorIsWrappedAcrossPi) {
  Config cfg = proportional_only(Method::kPaper);
  cfg.control.target.theta_deg = 179.0;
  FollowingController c(cfg);
  // Person at -179 deg is 2 deg counter-clockwise of a 179 deg target: wz = +2 deg/s * kp.
  const BodyTwist v = c.step(0.01, at(0.35, 0.45, deg_to_rad(-179.0)));
  EXPECT_NEAR(v.wz_radps, deg_to_rad(2.0), 1e-9);
}

TEST(FollowingController, PaperMethodIgnoresRateAndOdometry) {
  FollowingController c(proportional_only(Method::kPaper));
  FollowingInputs in = at(0.35, 0.45, 0.0);
  in.phc_rate_body = {1.0, 1.0, 1.0};
  in.robot_twist_meas = {1.0, 0.0, 0.5};
  const BodyTwist v = c.step(0.01, in);
  EXPECT_NEAR(v.vx_mps, 0.0, 1e-12);
  EXPECT_NEAR(v.vy_mps, 0.0, 1e-12);
  EXPECT_NEAR(v.wz_radps, 0.0, 1e-12);
}

TEST(FollowingController, FeedforwardIsThePersonsGroundVelocityInTheBodyFrame) {
  Config cfg = proportional_only(Method::kImproved);
  cfg.control.latency_compensation = Switch::kOff;
  cfg.control.turn_coupling = Switch::kOff;
  FollowingController c(cfg);
  FollowingInputs in = at(0.35, 0.45, 0.0);  // on target: PID gives 0
  in.phc_rate_body = {0.1, -0.2, 0.05};
  in.robot_twist_meas = {1.0, 0.3, 0.5};
  const BodyTwist v = c.step(0.01, in);
  // u = rate + v_meas + wz x p: ux = 0.1 + 1.0 - 0.5 * 0.45 = 0.875,
  // uy = -0.2 + 0.3 + 0.5 * 0.35 = 0.275, w_p = 0.05 + 0.5 = 0.55.
  EXPECT_NEAR(v.vx_mps, 0.875, 1e-12);
  EXPECT_NEAR(v.vy_mps, 0.275, 1e-12);
  EXPECT_NEAR(v.wz_radps, 0.55, 1e-12);
}

TEST(FollowingController, TurnCouplingMovesTheOriginAroundTheTarget) {
  Config cfg = proportional_only(Method::kImproved);
  cfg.control.feedforward = Switch::kOff;
  cfg.control.latency_compensation = Switch::kOff;
  FollowingController c(cfg);
  // Person on target in x, y, turned 0.2 rad: wz = 0.2; coupling adds
  // (wz y*, -wz x*) = (0.2 * 0.45, -0.2 * 0.35) = (0.09, -0.07).
  const BodyTwist v = c.step(0.01, at(0.35, 0.45, 0.2));
  EXPECT_NEAR(v.wz_radps, 0.2, 1e-12);
  EXPECT_NEAR(v.vx_mps, 0.09, 1e-12);
  EXPECT_NEAR(v.vy_mps, -0.07, 1e-12);
}

TEST(FollowingController, LatencyCompensationPredictsWithTheRate) {
  Config cfg = proportional_only(Method::kImproved);
  cfg.control.feedforward = Switch::kOff;
  cfg.control.turn_coupling = Switch::kOff;
  cfg.control.latency_s = 0.1;
  FollowingController c(cfg);
  FollowingInputs in = at(0.35, 0.45, 0.0);
  in.phc_rate_body = {1.0, -0.5, 0.0};
  const BodyTwist v = c.step(0.01, in);
  // Predicted x = 0.35 + 0.1 * 1.0 = 0.45: vx = 0.1; y = 0.45 - 0.05: vy = -0.05.
  EXPECT_NEAR(v.vx_mps, 0.1, 1e-12);
  EXPECT_NEAR(v.vy_mps, -0.05, 1e-12);
  EXPECT_NEAR(c.last_controlled_pose().x, 0.45, 1e-12);
}

TEST(FollowingController, NonFiniteInputsGiveFiniteCommands) {
  FollowingController c(config_for(Method::kImproved));
  EXPECT_TRUE(is_finite(c.step(0.01, FollowingInputs{})));
  FollowingInputs in = at(0.5, 0.4, 0.0);
  in.phc_rate_body = {kNan, 0.0, 0.0};
  in.robot_twist_meas = {std::numeric_limits<double>::infinity(), 0.0, 0.0};
  const BodyTwist v = c.step(0.01, in);
  EXPECT_TRUE(is_finite(v));
  // Without a usable rate or twist it is the PID alone: vx = kp * 0.15 + ki * 0.15 * dt.
  EXPECT_NEAR(v.vx_mps, 3.0 * 0.15 + 0.5 * 0.15 * 0.01, 1e-9);
  EXPECT_TRUE(is_finite(c.step(kNan, in)));
}

// control.latency_s's range is the parameter table's (the constructor only asserts it).
TEST(FollowingController, TheTableRefusesANegativeOrTooLongLatency) {
  Config cfg = default_config();
  cfg.control.latency_s = -0.01;
  EXPECT_THAT([&cfg] { (void)validate(cfg); },
              testing::ThrowsMessage<ConfigError>(
                  testing::StrEq("config: control.latency_s = -0.01 must be in [0, 1]")));
  cfg.control.latency_s = 1.5;
  EXPECT_THAT([&cfg] { (void)validate(cfg); },
              testing::ThrowsMessage<ConfigError>(
                  testing::StrEq("config: control.latency_s = 1.5 must be in [0, 1]")));
}

// ---------------------------------------------------------------------------------------
// Closed loop with a tiny ideal kinematic robot: the commanded body twist reaches the robot
// through a first-order lag (50 ms), the robot pose integrates the actual twist, and the
// controller sees the true relative pose delayed by latency_s, with its rate as the finite
// difference of that delayed estimate, and the robot's actual (current) twist as odometry.

struct PersonTrack {
  // World pose of the person at time t: position (m) and heading (rad).
  std::function<Pose2(double)> pose;
};

struct TrialResult {
  double mean_pos_err_m = 0.0;  // mean Euclidean position error over the steady window
  double mean_theta_err_rad = 0.0;
  double max_abs_cmd = 0.0;
  bool finite = true;
};

constexpr double kDt = 1.0 / 120.0;
constexpr double kLagS = 0.050;

TrialResult run_trial(const Config& cfg, const PersonTrack& person, double duration_s,
                      double steady_from_s) {
  FollowingController c(cfg);
  const Pose2 target = cfg.target_body();
  // The robot starts with the person exactly at the target pose.
  const Pose2 person0 = person.pose(0.0);
  Pose2 X_world_body = compose(person0, inverse(target));
  BodyTwist v_act{};
  const int delay_ticks = static_cast<int>(std::lround(cfg.control.latency_s / kDt));
  std::deque<Pose2> history;  // true relative poses, newest at the back
  Pose2 prev_est{kNan, kNan, kNan};
  TrialResult res;
  int n = 0;
  const int ticks = static_cast<int>(duration_s / kDt);
  for (int k = 0; k <= ticks; ++k) {
    const double t = k * kDt;
    const Pose2 X_world_person = person.pose(t);
    Pose2 rel = compose(inverse(X_world_body), X_world_person);
    if (!history.empty()) rel.theta = unwrap_near(rel.theta, history.back().theta);
    history.push_back(rel);
    if (static_cast<int>(history.size()) > delay_ticks + 1) history.pop_front();
    const Pose2 est = history.front();  // latency_s old (or the oldest at the start)

    FollowingInputs in;
    in.est_phc = est;
    if (is_finite(prev_est)) {
      in.phc_rate_body = {(est.x - prev_est.x) / kDt, (est.y - prev_est.y) / kDt,
                          (est.theta - prev_est.theta) / kDt};
    }
    in.robot_twist_meas = v_act;
    prev_est = est;
    const BodyTwist cmd = c.step(kDt, in);
    res.finite = res.finite && is_finite(cmd);
    res.max_abs_cmd = std::max({res.max_abs_cmd, std::abs(cmd.vx_mps), std::abs(cmd.vy_mps)});

    if (t >= steady_from_s) {
      res.mean_pos_err_m += std::hypot(rel.x - target.x, rel.y - target.y);
      res.mean_theta_err_rad += std::abs(wrap_angle(rel.theta - target.theta));
      ++n;
    }
    // Plant: first-order lag on the twist, then integrate the pose (midpoint heading).
    const double a = 1.0 - std::exp(-kDt / kLagS);
    v_act.vx_mps += a * (cmd.vx_mps - v_act.vx_mps);
    v_act.vy_mps += a * (cmd.vy_mps - v_act.vy_mps);
    v_act.wz_radps += a * (cmd.wz_radps - v_act.wz_radps);
    const double th = X_world_body.theta + 0.5 * v_act.wz_radps * kDt;
    X_world_body.x += (std::cos(th) * v_act.vx_mps - std::sin(th) * v_act.vy_mps) * kDt;
    X_world_body.y += (std::sin(th) * v_act.vx_mps + std::cos(th) * v_act.vy_mps) * kDt;
    X_world_body.theta = wrap_angle(X_world_body.theta + v_act.wz_radps * kDt);
  }
  res.mean_pos_err_m /= n;
  res.mean_theta_err_rad /= n;
  return res;
}

// Straight line along world x at 1.2 m/s (a step from standing at t = 0).
PersonTrack straight_walk() {
  return {[](double t) { return Pose2{1.2 * t, 0.0, 0.0}; }};
}
// Counter-clockwise circle of radius 5 m at 1 m/s (the robot, on the person's right, walks
// the outside of the turn), starting at the origin heading +x.
PersonTrack circle_walk() {
  return {[](double t) {
    const double w = 1.0 / 5.0;
    return Pose2{5.0 * std::sin(w * t), 5.0 - 5.0 * std::cos(w * t), w * t};
  }};
}

// Speed varying as the paper's Test 1 sinusoids, 1.0 +- 0.5 m/s at 0.5 Hz, straight along x:
// x(t) = t + 0.5 / (2 pi 0.5) (1 - cos(2 pi 0.5 t)).
PersonTrack sinusoidal_walk() {
  return {[](double t) {
    const double w = 2.0 * kPi * 0.5;
    return Pose2{t + 0.5 / w * (1.0 - std::cos(w * t)), 0.0, 0.0};
  }};
}

Config with_switches(Switch ff, Switch lat, Switch turn) {
  Config cfg = config_for(Method::kImproved);
  cfg.control.feedforward = ff;
  cfg.control.latency_compensation = lat;
  cfg.control.turn_coupling = turn;
  return cfg;
}

void report(const char* name, const TrialResult& r) {
  std::printf("[ trial    ] %-34s mean |e_p| = %7.2f mm  mean |e_theta| = %6.3f deg\n", name,
              1e3 * r.mean_pos_err_m, rad_to_deg(r.mean_theta_err_rad));
}

constexpr double kDurationS = 20.0;
constexpr double kSteadyFromS = 10.0;

// The two methods as configured by default (the same gains for both: pid_x's integrator may
// carry 2 m/s), not the fixture above, whose 0.3 m/s integrator cap handicaps the paper's PID.
Config defaults_for(Method m) {
  Config cfg = default_config();
  cfg.method = m;
  return cfg;
}

// With the default gains the paper's PI carries a constant walking speed, so after 10 s both
// methods are at zero error on a constant-velocity track (measured: straight 4.6e-6 mm against
// 1.0e-7 mm, circle 0.088 mm against 8.5e-5 mm, the remains of the start transient); what the
// improved method changes there is how fast it catches up after the person sets off from
// standing at t = 0. So these two compare the mean error over the whole trial. Measured
// (deterministic, no random input): straight 14.99 mm against 1.18 mm (12.7 x), circle
// 14.49 mm against 0.99 mm (14.6 x); the bound, 8 x, leaves a margin of 1.6 and 1.8. The
// harness has no command limiter: the improved method's start peaks at 3.15 m/s; with the
// pipeline's 2 m/s speed cap the ratios measured 8.5 x and 10.7 x, still above the bound.
constexpr double kWholeTrialFromS = 0.0;

TEST(FollowingControllerClosedLoop, ImprovedBeatsPaperOnStraightWalk) {
  const TrialResult paper =
      run_trial(defaults_for(Method::kPaper), straight_walk(), kDurationS, kWholeTrialFromS);
  const TrialResult improved =
      run_trial(defaults_for(Method::kImproved), straight_walk(), kDurationS, kWholeTrialFromS);
  report("straight 1.2 m/s, paper", paper);
  report("straight 1.2 m/s, improved", improved);
  ASSERT_TRUE(paper.finite && improved.finite);
  EXPECT_LT(improved.mean_pos_err_m, paper.mean_pos_err_m / 8.0);
  // The reason for the whole-trial window: the paper's default PI has no steady error at
  // constant speed (config.hpp); 0.01 mm is 1/1000 of the whole-trial error above.
  EXPECT_LT(run_trial(defaults_for(Method::kPaper), straight_walk(), kDurationS, kSteadyFromS)
                .mean_pos_err_m,
            1e-5);
}

TEST(FollowingControllerClosedLoop, ImprovedBeatsPaperOnCircle) {
  const TrialResult paper =
      run_trial(defaults_for(Method::kPaper), circle_walk(), kDurationS, kWholeTrialFromS);
  const TrialResult improved =
      run_trial(defaults_for(Method::kImproved), circle_walk(), kDurationS, kWholeTrialFromS);
  report("circle r=5 m 1 m/s, paper", paper);
  report("circle r=5 m 1 m/s, improved", improved);
  ASSERT_TRUE(paper.finite && improved.finite);
  EXPECT_LT(improved.mean_pos_err_m, paper.mean_pos_err_m / 8.0);
}

double steady_error(const PersonTrack& track, Switch ff, Switch lat, Switch turn) {
  const TrialResult r = run_trial(with_switches(ff, lat, turn), track, kDurationS, kSteadyFromS);
  EXPECT_TRUE(r.finite);
  return r.mean_pos_err_m;
}

constexpr Switch kOn = Switch::kOn;
constexpr Switch kOff = Switch::kOff;

TEST(FollowingControllerClosedLoop, FeedforwardReducesTheErrorOnEveryTrack) {
  for (const PersonTrack& track : {straight_walk(), circle_walk(), sinusoidal_walk()}) {
    // Against the paper PID alone, and removed from the full improved controller.
    EXPECT_LT(steady_error(track, kOn, kOff, kOff), 0.2 * steady_error(track, kOff, kOff, kOff));
    EXPECT_LT(steady_error(track, kOn, kOn, kOn), 0.2 * steady_error(track, kOff, kOn, kOn));
  }
}

TEST(FollowingControllerClosedLoop, TurnCouplingReducesTheErrorOnTheCircle) {
  const PersonTrack track = circle_walk();
  EXPECT_LT(steady_error(track, kOff, kOff, kOn), steady_error(track, kOff, kOff, kOff));
  EXPECT_LT(steady_error(track, kOn, kOn, kOn), 0.5 * steady_error(track, kOn, kOn, kOff));
}

TEST(FollowingControllerClosedLoop, LatencyCompensationReducesTheErrorWhenSpeedVaries) {
  // On constant-velocity tracks the relative pose is constant in steady state, so the
  // prediction has nothing to do there; with varying speed it does.
  const PersonTrack track = sinusoidal_walk();
  EXPECT_LT(steady_error(track, kOn, kOn, kOn), steady_error(track, kOn, kOff, kOn));
}

// Each switch of the method table (README "The two methods") alone against the paper (all off)
// and removed from the full improved controller, on the fixture's gains (config_for), whose
// 0.3 m/s integrator cap makes the PID's steady error derivable: kp e + i_limit = v, so
// e = (v - 0.3) / 3 for a body speed v the PID has to supply. The table's claims: feedforward
// removes the lag of the PID alone; latency compensation predicts with the rate, so it has
// nothing to act on where the relative pose is constant (constant-velocity tracks) and helps
// where it changes; turn coupling acts only while turning (on tracks that do not turn wz is
// exactly 0, so the error is identical to the last bit).
// The runs are deterministic (no random input). A "reduces" bound is the measured ratio with a
// margin of 1.3-2 (it fails if a switch loses about half its effect); a "nothing to act on"
// bound is 2-4 times the largest measured difference, which is the tail of the start
// transient the fixture's slow integrator (ki / kp = 1/6 /s) leaves in the 10-20 s window.
struct SwitchErrors {
  double paper, ff_alone, lat_alone, turn_alone;  // all off; one switch on
  double improved, no_ff, no_lat, no_turn;        // all on; one switch off
};

SwitchErrors switch_errors(const PersonTrack& track) {
  return {steady_error(track, kOff, kOff, kOff), steady_error(track, kOn, kOff, kOff),
          steady_error(track, kOff, kOn, kOff),  steady_error(track, kOff, kOff, kOn),
          steady_error(track, kOn, kOn, kOn),    steady_error(track, kOff, kOn, kOn),
          steady_error(track, kOn, kOff, kOn),   steady_error(track, kOn, kOn, kOff)};
}

// Largest change a switch may make where it has nothing to act on: alone (measured <= 2.7e-6
// m) and removed from the full controller (measured <= 5.8e-5 m, latency on the circle).
constexpr double kNoEffectAloneM = 1e-5;
constexpr double kNoEffectRemovedM = 1e-4;

TEST(FollowingControllerClosedLoop, EachSwitchAloneAndRemovedOnStraightWalk) {
  const SwitchErrors e = switch_errors(straight_walk());
  // v = 1.2 m/s: e = (1.2 - 0.3) / 3 = 0.300 m (measured 0.300000).
  EXPECT_NEAR(e.paper, 0.300, 1e-4);
  // Feedforward carries the speed: measured 0.345 mm, 0.00115 of the PID alone.
  EXPECT_LT(e.ff_alone, 0.002 * e.paper);
  EXPECT_LT(e.improved, 0.002 * e.no_ff);  // measured 0.00116
  // Constant relative pose, so the rate and the prediction are 0 (measured 5e-15, 3.1e-6 m).
  EXPECT_NEAR(e.lat_alone, e.paper, kNoEffectAloneM);
  EXPECT_NEAR(e.improved, e.no_lat, kNoEffectRemovedM);
  // No turning.
  EXPECT_DOUBLE_EQ(e.turn_alone, e.paper);
  EXPECT_DOUBLE_EQ(e.improved, e.no_turn);
}

TEST(FollowingControllerClosedLoop, EachSwitchAloneAndRemovedOnCircle) {
  const SwitchErrors e = switch_errors(circle_walk());
  // At w = 0.2 rad/s about a centre 5 m left of the person, who is y* = 0.45 m left of the body
  // origin, the body origin moves at vx = w (5 + y*) = 1.09 m/s: e = (1.09 - 0.3) / 3 =
  // 0.2633 m (measured 0.26318).
  EXPECT_NEAR(e.paper, 0.2633, 5e-4);
  // Feedforward: measured 0.0120 alone, 0.00150 removed.
  EXPECT_LT(e.ff_alone, 0.02 * e.paper);
  EXPECT_LT(e.improved, 0.003 * e.no_ff);
  // Constant relative pose in steady state (measured differences -2.7e-6 and 5.8e-5 m).
  EXPECT_NEAR(e.lat_alone, e.paper, kNoEffectAloneM);
  EXPECT_NEAR(e.improved, e.no_lat, kNoEffectRemovedM);
  // Turn coupling supplies w y* = 0.09 m/s of vx, so the PID's error drops by
  // 0.09 / 3 = 30 mm (measured 30.1 mm); removed from the full set: measured ratio 0.093.
  EXPECT_NEAR(e.paper - e.turn_alone, 0.030, 5e-4);
  EXPECT_LT(e.improved, 0.15 * e.no_turn);
}

TEST(FollowingControllerClosedLoop, EachSwitchAloneAndRemovedWhenSpeedVaries) {
  const SwitchErrors e = switch_errors(sinusoidal_walk());
  // The speed stays within 0.5-1.5 m/s, above the 0.3 m/s cap, so e > 0 throughout and its
  // mean is set by the mean speed: (1.0 - 0.3) / 3 = 0.2333 m (measured 0.23326).
  EXPECT_NEAR(e.paper, 0.2333, 2e-4);
  // Feedforward: measured 0.0588 alone, 0.0528 removed.
  EXPECT_LT(e.ff_alone, 0.1 * e.paper);
  EXPECT_LT(e.improved, 0.1 * e.no_ff);
  // Alone, the prediction only shifts the oscillation about that mean, which the integrator cap
  // pins (measured difference 2.5e-6 m); with feedforward it lowers the error: measured
  // 12.30 mm against 13.73 mm without, a ratio of 0.897.
  EXPECT_NEAR(e.lat_alone, e.paper, kNoEffectAloneM);
  EXPECT_LT(e.improved, 0.95 * e.no_lat);
  // No turning.
  EXPECT_DOUBLE_EQ(e.turn_alone, e.paper);
  EXPECT_DOUBLE_EQ(e.improved, e.no_turn);
}

}  // namespace
}  // namespace canefollow
