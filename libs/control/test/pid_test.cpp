#include "canefollow/control/pid.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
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

PidAxisConfig gains(double kp, double ki, double kd, double d_cutoff_hz, double i_limit,
                    double out_limit) {
  return {kp, ki, kd, d_cutoff_hz, i_limit, out_limit};
}

TEST(Pid, ProportionalTermIsKpTimesError) {
  Pid pid(gains(2.0, 0.0, 0.0, 10.0, 0.0, 10.0));
  // e = 1.0 - 0.25 = 0.75, u = 2 * 0.75 = 1.5.
  EXPECT_DOUBLE_EQ(pid.update(1.0, 0.25, 0.01), 1.5);
}

TEST(Pid, IntegralAccumulatesKiErrorDt) {
  Pid pid(gains(0.0, 4.0, 0.0, 10.0, 1.0, 10.0));
  // Each tick adds ki e dt = 4 * 0.5 * 0.1 = 0.2: 0.2, 0.4, 0.6.
  EXPECT_NEAR(pid.update(0.5, 0.0, 0.1), 0.2, 1e-12);
  EXPECT_NEAR(pid.update(0.5, 0.0, 0.1), 0.4, 1e-12);
  EXPECT_NEAR(pid.update(0.5, 0.0, 0.1), 0.6, 1e-12);
}

TEST(Pid, IntegralIsClampedToILimit) {
  Pid pid(gains(0.0, 4.0, 0.0, 10.0, 0.3, 10.0));
  // 0.2, then 0.4 clamped to i_limit = 0.3, then stays at 0.3.
  pid.update(0.5, 0.0, 0.1);
  EXPECT_NEAR(pid.update(0.5, 0.0, 0.1), 0.3, 1e-12);
  EXPECT_NEAR(pid.update(0.5, 0.0, 0.1), 0.3, 1e-12);
  EXPECT_NEAR(pid.integral(), 0.3, 1e-12);
}

TEST(Pid, OutputIsClampedToOutLimit) {
  Pid pid(gains(10.0, 0.0, 0.0, 10.0, 0.0, 2.0));
  EXPECT_DOUBLE_EQ(pid.update(1.0, 0.0, 0.01), 2.0);    // 10 clamped to 2
  EXPECT_DOUBLE_EQ(pid.update(-1.0, 0.0, 0.01), -2.0);  // -10 clamped to -2
}

TEST(Pid, NoIntegrationWhileOutputSaturatesInTheSameDirection) {
  // kp e = 3 * 1 = 3 > out_limit 2: the integrator must not grow while saturated.
  Pid pid(gains(3.0, 1.0, 0.0, 10.0, 5.0, 2.0));
  for (int i = 0; i < 100; ++i) pid.update(1.0, 0.0, 0.01);
  EXPECT_EQ(pid.integral(), 0.0);
  // When the error reverses, the integrator is free again: e = -0.5,
  // u = 3 * -0.5 + 0 = -1.5 (not saturated), so I = 1 * -0.5 * 0.01 = -0.005.
  EXPECT_NEAR(pid.update(-0.5, 0.0, 0.01), -1.505, 1e-12);
  EXPECT_NEAR(pid.integral(), -0.005, 1e-12);
}

TEST(Pid, RefusalAtTheLimitDoesNotFlipIntegratorSign) {
  // Integrator charged positive, then a large negative error saturates the output low:
  // the integral may unwind (it moves towards the error), never wind further.
  Pid pid(gains(1.0, 10.0, 0.0, 10.0, 0.5, 1.0));
  for (int i = 0; i < 10; ++i) pid.update(0.1, 0.0, 0.1);
  ASSERT_NEAR(pid.integral(), 0.5, 1e-12);
  // e = -5: u = -5 + 0.5 = -4.5 <= -1 and e < 0: no integration.
  EXPECT_DOUBLE_EQ(pid.update(-5.0, 0.0, 0.1), -1.0);
  EXPECT_NEAR(pid.integral(), 0.5, 1e-12);
}

TEST(Pid, DerivativeActsOnTheMeasurementWithFirstOrderFilter) {
  // kd = 1, fc = 10 Hz, dt = 0.01 s: alpha = 1 - exp(-2 pi 10 0.01) = 0.466512.
  Pid pid(gains(0.0, 0.0, 1.0, 10.0, 0.0, 100.0));
  EXPECT_DOUBLE_EQ(pid.update(0.0, 0.0, 0.01), 0.0);  // first sample: no derivative
  // Measurement steps 0 -> 0.01: raw rate 1.0; filtered 0.466512; D = -0.466512.
  const double alpha = 1.0 - std::exp(-2.0 * kPi * 10.0 * 0.01);
  EXPECT_NEAR(alpha, 0.466512, 1e-6);
  EXPECT_NEAR(pid.update(0.0, 0.01, 0.01), -alpha, 1e-12);
  // Held at 0.01: raw rate 0; filtered alpha (1 - alpha); D = -0.248878.
  EXPECT_NEAR(pid.update(0.0, 0.01, 0.01), -alpha * (1.0 - alpha), 1e-12);
}

TEST(Pid, SetpointStepGivesNoDerivativeKick) {
  Pid pid(gains(0.0, 0.0, 1.0, 10.0, 0.0, 100.0));
  pid.update(0.0, 0.0, 0.01);
  EXPECT_DOUBLE_EQ(pid.update(5.0, 0.0, 0.01), 0.0);  // setpoint jumps, measurement does not
}

TEST(Pid, ResetClearsIntegralAndDerivativeHistory) {
  Pid pid(gains(0.0, 1.0, 1.0, 10.0, 1.0, 10.0));
  pid.update(1.0, 0.0, 0.1);
  pid.update(1.0, 0.5, 0.1);
  pid.reset();
  EXPECT_EQ(pid.integral(), 0.0);
  // After reset the first sample has no derivative: u = ki e dt = 1 * 1 * 0.1.
  EXPECT_NEAR(pid.update(1.0, 0.0, 0.1), 0.1, 1e-12);
}

TEST(Pid, NonFiniteInputsReturnZeroAndKeepState) {
  Pid pid(gains(1.0, 1.0, 0.1, 10.0, 1.0, 10.0));
  pid.update(1.0, 0.0, 0.1);
  const double i_before = pid.integral();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(pid.update(nan, 0.0, 0.1), 0.0);
  EXPECT_EQ(pid.update(0.0, inf, 0.1), 0.0);
  EXPECT_EQ(pid.update(0.0, 0.0, nan), 0.0);
  EXPECT_EQ(pid.update(0.0, 0.0, -0.1), 0.0);
  EXPECT_EQ(pid.update(1e308, -1e308, 0.1), 0.0);
  EXPECT_EQ(pid.integral(), i_before);
  EXPECT_TRUE(std::isfinite(pid.update(1e300, 0.0, 1e-300)));
}

// Pid's ranges are the parameter table's (the constructor only asserts them): a negative
// gain, a derivative cutoff of 0 or an output cap of 0 is refused there, naming the key, the
// value and the allowed range (the rows of control.pid_*, libs/config/src/
// config_params_control.cpp).
TEST(Pid, TheTableRefusesANegativeGainAZeroCutoffAndAZeroOutputCap) {
  Config cfg = default_config();
  cfg.control.pid_x.kp = -1.0;
  expect_table_refuses(cfg, "config: control.pid_x.kp = -1 must be in [0, 100]");
  cfg = default_config();
  cfg.control.pid_y.d_cutoff_hz = 0.0;
  expect_table_refuses(cfg, "config: control.pid_y.d_cutoff_hz = 0 must be >= 0.1 Hz");
  cfg = default_config();
  cfg.control.pid_theta.out_limit = 0.0;
  expect_table_refuses(cfg, "config: control.pid_theta.out_limit = 0 must be in [0.01, 10]");
}

}  // namespace
}  // namespace canefollow
