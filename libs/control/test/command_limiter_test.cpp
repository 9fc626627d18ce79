#include "canefollow/control/command_limiter.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "canefollow/config/validated_config.hpp"
#include "limit_checker.hpp"

namespace canefollow {
namespace {

/// validate() of `cfg` (libs/config, the parameter table) throws ConfigError with `message`.
void expect_table_refuses(const Config& cfg, const std::string& message) {
  EXPECT_THAT([&cfg] { (void)validate(cfg); },
              testing::ThrowsMessage<ConfigError>(testing::StrEq(message)));
}

constexpr double kDt = 1.0 / 120.0;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(CommandLimiter, ReachesAFeasibleRequestWithoutOvershoot) {
  const LimitsConfig lim;
  CommandLimiter l(lim, BaseConfig{});
  LimitChecker chk(lim, BaseConfig{});
  double peak = 0.0;
  BodyTwist v{};
  for (int k = 0; k < 240; ++k) {
    v = l.step({1.0, 0.0, 0.0}, kDt);
    chk.check(v, kDt);
    peak = std::max(peak, v.vx_mps);
  }
  EXPECT_NEAR(v.vx_mps, 1.0, 1e-9);
  EXPECT_LE(peak, 1.0 + 1e-9);
  // From rest to 1 m/s with a <= 4 m/s^2 and j <= 60 m/s^3 takes at least
  // 1/4 + 4/60 = 0.317 s (ramp-up and ramp-down of the acceleration): 38 ticks at 120 Hz.
  CommandLimiter l2(lim, BaseConfig{});
  int ticks = 0;
  while (l2.step({1.0, 0.0, 0.0}, kDt).vx_mps < 1.0 - 1e-9 && ticks < 1000) ++ticks;
  EXPECT_GE(ticks, 38);
  EXPECT_LE(ticks, 60);
}

TEST(CommandLimiter, ClampsSpeedAndTurnRate) {
  const LimitsConfig lim;
  CommandLimiter l(lim, BaseConfig{});
  BodyTwist v{};
  for (int k = 0; k < 600; ++k) v = l.step({30.0, 40.0, 0.0}, kDt);
  // Direction (0.6, 0.8) kept, norm limited to 2 m/s.
  EXPECT_NEAR(v.vx_mps, 1.2, 1e-6);
  EXPECT_NEAR(v.vy_mps, 1.6, 1e-6);
  CommandLimiter l2(lim, BaseConfig{});
  for (int k = 0; k < 600; ++k) v = l2.step({0.0, 0.0, -100.0}, kDt);
  EXPECT_NEAR(v.wz_radps, -2.5, 1e-6);
}

TEST(CommandLimiter, KeepsWheelsWithinTheirLimit) {
  // vx = 1.4, vy = 1.4, wz = 2.5: FR = (1.4 + 1.4 + 1.0) / 0.076 = 50 > 48 rad/s.
  LimitsConfig lim;
  const BaseConfig base;
  CommandLimiter l(lim, base);
  LimitChecker chk(lim, base);
  BodyTwist v{};
  for (int k = 0; k < 600; ++k) {
    v = l.step({1.4, 1.4, 2.5}, kDt);
    chk.check(v, kDt);
  }
  const MecanumKinematics kin(base);
  EXPECT_NEAR(kin.inverse(v)[index(Wheel::kFrontRight)], 48.0, 1e-6);
}

TEST(CommandLimiter, NonFiniteRequestDeceleratesWithinLimits) {
  const LimitsConfig lim;
  CommandLimiter l(lim, BaseConfig{});
  LimitChecker chk(lim, BaseConfig{});
  for (int k = 0; k < 120; ++k) chk.check(l.step({1.5, 0.0, 1.0}, kDt), kDt);
  ASSERT_NEAR(l.velocity().vx_mps, 1.5, 1e-6);
  BodyTwist v{};
  for (int k = 0; k < 240; ++k) {
    v = l.step({kNan, 0.0, kInf}, kDt);
    chk.check(v, kDt);
  }
  EXPECT_NEAR(v.vx_mps, 0.0, 1e-9);
  EXPECT_NEAR(v.wz_radps, 0.0, 1e-9);
  EXPECT_TRUE(l.at_rest());
}

TEST(CommandLimiter, StopDeceleratesAtTheStopRate) {
  LimitsConfig lim;
  CommandLimiter l(lim, BaseConfig{});
  for (int k = 0; k < 240; ++k) l.step({1.5, 0.0, 0.0}, kDt);
  ASSERT_NEAR(l.velocity().vx_mps, 1.5, 1e-9);
  int ticks = 0;
  double max_decel = 0.0;
  double prev = l.velocity().vx_mps;
  while (!l.at_rest() && ticks < 2000) {
    const double v = l.stop(lim.stop_decel_mps2, kDt).vx_mps;
    max_decel = std::max(max_decel, (prev - v) / kDt);
    prev = v;
    ++ticks;
  }
  // 1.5 m/s at 1.5 m/s^2: 1 s, plus the jerk ramps 1.5 / 60 = 0.025 s: about 123 ticks.
  EXPECT_NEAR(max_decel, 1.5, 1e-6);
  EXPECT_GE(ticks, 120);
  EXPECT_LE(ticks, 130);
  // Braking at max_accel (4 m/s^2) is faster: 1.5 / 4 + 4 / 60 = 0.44 s, about 53 ticks.
  CommandLimiter b(lim, BaseConfig{});
  for (int k = 0; k < 240; ++k) b.step({1.5, 0.0, 0.0}, kDt);
  int brake_ticks = 0;
  while (!b.at_rest() && brake_ticks < 2000) {
    b.stop(lim.max_accel_mps2, kDt);
    ++brake_ticks;
  }
  EXPECT_LT(brake_ticks, 60);
  EXPECT_GT(brake_ticks, 45);
}

TEST(CommandLimiter, BadDtLeavesTheOutputUnchanged) {
  CommandLimiter l(LimitsConfig{}, BaseConfig{});
  for (int k = 0; k < 10; ++k) l.step({1.0, 0.0, 0.0}, kDt);
  const BodyTwist before = l.velocity();
  for (double dt : {0.0, -1.0, kNan, kInf}) {
    const BodyTwist v = l.step({-2.0, 0.0, 0.0}, dt);
    EXPECT_EQ(v.vx_mps, before.vx_mps);
  }
}

TEST(CommandLimiter, SeededGarbageNeverBreaksALimit) {
  const LimitsConfig lim;
  const BaseConfig base;
  CommandLimiter l(lim, base);
  LimitChecker chk(lim, base);
  std::mt19937 rng(20230817);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_real_distribution<double> dt_jitter(0.5, 2.0);
  const double specials[] = {kNan, kInf, -kInf, 1e308, -1e308, 0.0};
  auto value = [&]() {
    switch (kind(rng)) {
      case 0:
        return specials[static_cast<std::size_t>(rng() % 6)];
      case 1:
      case 2:
        return 50.0 * u(rng);  // jumps of metres per second
      default:
        return 2.5 * u(rng);
    }
  };
  // A request held for random stretches (about half a second), with garbage mixed in.
  BodyTwist held{};
  for (int k = 0; k < 20000; ++k) {
    const double dt = kDt * dt_jitter(rng);  // the caller's dt jitters
    if (rng() % 60 == 0) held = {value(), value(), value()};
    BodyTwist request = held;
    if (kind(rng) == 0) request.vx_mps = specials[static_cast<std::size_t>(rng() % 6)];
    BodyTwist v;
    if (rng() % 200 == 0) {
      v = l.stop(value(), dt);
    } else {
      v = l.step(request, dt);
    }
    chk.check(v, dt);
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "first failure at tick " << k;
      break;
    }
  }
  // It did move: the limits were reached, not avoided by standing still.
  EXPECT_GT(chk.max_speed_seen, 1.5);
  EXPECT_GT(chk.max_accel_seen, 3.0);
  EXPECT_GT(chk.max_jerk_seen, 30.0);
  std::printf("[ limits   ] max seen: speed %.3f m/s, accel %.3f m/s^2, jerk %.2f m/s^3\n",
              chk.max_speed_seen, chk.max_accel_seen, chk.max_jerk_seen);
}

// The limiter's ranges are the parameter table's (the constructor only asserts them): a jerk
// cap of 0 and a stop deceleration above the acceleration cap are refused there, naming the
// key, the value and the allowed range (libs/config/src/config_params_control.cpp).
TEST(CommandLimiter, TheTableRefusesAZeroJerkCapAndAStopHarderThanTheAccelerationCap) {
  Config cfg = default_config();
  cfg.limits.max_jerk_mps3 = 0.0;
  expect_table_refuses(cfg, "config: limits.max_jerk_mps3 = 0 must be in [0.1, 1000]");
  cfg = default_config();
  cfg.limits.stop_decel_mps2 = 10.0;  // the default max_accel_mps2 is 4
  expect_table_refuses(cfg,
                       "config: limits.stop_decel_mps2 = 10 must be <= limits.max_accel_mps2 = 4");
}

}  // namespace
}  // namespace canefollow
