#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "canefollow/firmware/core.hpp"
#include "canefollow/firmware/host/simulated_board.hpp"
#include "canefollow/firmware/ramp.hpp"
#include "canefollow/protocol/protocol.hpp"

namespace canefollow::firmware {
namespace {

using host::SimulatedBoard;
namespace proto = canefollow::protocol;

constexpr std::uint64_t kPeriodUs = 2000;  // 500 Hz
constexpr std::array<Wheel, 4> kWheels{Wheel::kRearRight, Wheel::kRearLeft, Wheel::kFrontLeft,
                                       Wheel::kFrontRight};

// Drives a SimulatedBoard like the computer would and decodes what it sends back.
class Harness {
 public:
  explicit Harness(const FirmwareConfig& c = {}, const host::MotorPlantConfig& p = {})
      : board_(c, p) {}

  void send_cmd(std::array<float, 4> w, std::uint16_t flags, std::uint16_t timeout_ms = 100) {
    proto::WheelCmd cmd;
    cmd.w_radps = w;
    cmd.flags = flags;
    cmd.timeout_ms = timeout_ms;
    send_raw(frame(cmd));
  }
  void send_raw(const std::vector<std::uint8_t>& bytes) { board_.receive(bytes, now_us_); }
  template <typename Msg>
  std::vector<std::uint8_t> frame(const Msg& m) {
    std::array<std::uint8_t, proto::kMaxWireFrameSize> buf{};
    const std::size_t n = proto::encode_frame(m, seq_++, buf);
    return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
  }

  // One 2 ms tick: plant, core, and the bytes it sends.
  void tick() {
    now_us_ += kPeriodUs;
    board_.step(now_us_);
    std::array<std::uint8_t, 256> out{};
    std::size_t n = 0;
    while ((n = board_.transmit(out)) > 0) {
      decoder_.feed(std::span(out.data(), n), [&](const proto::Message& m) {
        if (m.type == proto::MsgType::kStatus) {
          last_status_ = m.status;
          ++statuses_;
        }
        if (m.type == proto::MsgType::kPong) pongs_.push_back(m.pong);
      });
    }
  }
  // Runs for `duration_us`, sending `w` every `cmd_period_us` (0: no commands).
  void run(std::uint64_t duration_us, std::array<float, 4> w = {}, std::uint16_t flags = 0,
           std::uint64_t cmd_period_us = 0, std::uint16_t timeout_ms = 100) {
    const std::uint64_t end = now_us_ + duration_us;
    while (now_us_ < end) {
      if (cmd_period_us > 0 && now_us_ >= next_cmd_us_) {
        send_cmd(w, flags, timeout_ms);
        last_cmd_us_ = now_us_;
        next_cmd_us_ = now_us_ + cmd_period_us;
      }
      tick();
    }
  }
  double max_abs_wheel() const {
    double m = 0.0;
    for (const Wheel w : kWheels) m = std::max(m, std::abs(board_.wheel_speed_radps(w)));
    return m;
  }

  SimulatedBoard board_;
  proto::StreamDecoder decoder_;
  std::uint64_t now_us_ = 0;
  std::uint64_t next_cmd_us_ = 0;
  std::uint64_t last_cmd_us_ = 0;
  std::uint8_t seq_ = 0;
  std::optional<proto::Status> last_status_;
  int statuses_ = 0;
  std::vector<proto::Pong> pongs_;
};

constexpr std::uint16_t kEnable = proto::kCmdFlagEnable;
constexpr std::uint16_t kEstop = proto::kCmdFlagEstop;
constexpr std::uint64_t kCmdPeriodUs = 8333;  // the computer's 120 Hz

TEST(VelocityPi, SaturatesAndDoesNotWindUp) {
  VelocityPi pi({0.5f, 12.5f, 20.0f});
  // Error 100 rad/s: P alone asks 50 A, clipped to 20 A.
  EXPECT_FLOAT_EQ(pi.update(100.0f, 0.0f, 0.002f), 20.0f);
  for (int i = 0; i < 1000; ++i) pi.update(100.0f, 0.0f, 0.002f);
  // The integral never grew while saturated in the error's direction.
  EXPECT_EQ(pi.integral(), 0.0f);
  // Error reversed: out of saturation, the integral moves: 12.5 * -10 * 0.002 = -0.25 A,
  // output -5 - 0.25 A.
  EXPECT_FLOAT_EQ(pi.update(0.0f, 10.0f, 0.002f), -5.25f);
  EXPECT_FLOAT_EQ(pi.integral(), -0.25f);
}

TEST(Firmware, PiReachesCommandedSpeedsOnThePlant) {
  Harness h;
  const std::array<float, 4> w{10.0f, -5.0f, 20.0f, 30.0f};
  h.run(500000, w, kEnable, kCmdPeriodUs);
  // Closed loop: both poles at -112 /s (config.hpp), zero steady error from the integral;
  // 0.5 s is over 50 time constants. 0.06 rad/s allows the 1 rpm
  // resolution of the rotor speed (0.105 / 19.2 = 0.0055 rad/s) and the integral's settling.
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(h.board_.wheel_speed_radps(kWheels[i]), w[i], 0.06) << i;
    EXPECT_NEAR(h.board_.core().wheel_measured_radps(kWheels[i]), w[i], 0.06) << i;
  }
  ASSERT_TRUE(h.last_status_.has_value());
  EXPECT_EQ(h.last_status_->flags, 0);  // running: no flag
  EXPECT_NEAR(h.last_status_->w_radps[3], 30.0f, 0.06f);
}

TEST(Firmware, CommandsAreClampedToMaxWheelSpeed) {
  Harness h;
  h.run(400000, {100.0f, -100.0f, 0.0f, 0.0f}, kEnable, kCmdPeriodUs);
  EXPECT_FLOAT_EQ(h.board_.core().wheel_setpoint_radps(Wheel::kRearRight), 48.0f);
  EXPECT_FLOAT_EQ(h.board_.core().wheel_setpoint_radps(Wheel::kRearLeft), -48.0f);
}

TEST(Firmware, PowerUpHoldsWheelsWithWatchdogFlagSet) {
  Harness h;
  h.run(100000);
  ASSERT_TRUE(h.last_status_.has_value());
  EXPECT_EQ(h.last_status_->flags, proto::kStatusFlagWatchdog);
  EXPECT_EQ(h.max_abs_wheel(), 0.0);
}

TEST(Firmware, WatchdogTripsAtTimeoutMsAndWheelsRampToRestWithin200Ms) {
  Harness h;
  const std::array<float, 4> full{48.0f, 48.0f, -48.0f, -48.0f};
  h.run(500000, full, kEnable, kCmdPeriodUs, 50);
  ASSERT_FALSE(h.board_.core().watchdog_tripped());
  const std::uint64_t last_cmd_us = h.last_cmd_us_;
  // Commands stop. Find the tick where the flag comes up.
  std::uint64_t trip_us = 0;
  while (h.now_us_ < last_cmd_us + 1000000) {
    h.tick();
    if (h.board_.core().watchdog_tripped()) {
      trip_us = h.now_us_;
      break;
    }
  }
  ASSERT_GT(trip_us, 0u);
  // No valid command for 50 ms trips it, checked at each 2 ms tick: [50, 52) ms.
  EXPECT_GE(trip_us - last_cmd_us, 50000u);
  EXPECT_LT(trip_us - last_cmd_us, 52000u);
  // Ramp at 400 rad/s^2: 48 rad/s to 0 in 120 ms, the wheels follow 10 ms behind; at rest
  // (below 0.1 rad/s) within 200 ms of the trip.
  std::uint64_t rest_us = 0;
  while (h.now_us_ < trip_us + 400000) {
    h.tick();
    if (rest_us == 0 && h.max_abs_wheel() < 0.1) rest_us = h.now_us_;
  }
  ASSERT_GT(rest_us, 0u);
  EXPECT_LT(rest_us - trip_us, 200000u);
  EXPECT_GT(rest_us - trip_us, 100000u);  // a ramp, not a slam: 48/400 = 120 ms minus lag
  EXPECT_LT(h.max_abs_wheel(), 0.1);
  EXPECT_TRUE(h.last_status_->flags & proto::kStatusFlagWatchdog);
}

TEST(Firmware, TimeoutZeroMeans100Ms) {
  Harness h;
  h.run(200000, {5.0f, 5.0f, 5.0f, 5.0f}, kEnable, kCmdPeriodUs, 0);
  const std::uint64_t last_cmd_us = h.last_cmd_us_;
  while (!h.board_.core().watchdog_tripped()) h.tick();
  EXPECT_GE(h.now_us_ - last_cmd_us, 100000u);
  EXPECT_LT(h.now_us_ - last_cmd_us, 102000u);
}

TEST(Firmware, WatchdogTimeoutIsCappedAt500Ms) {
  // The wire allows timeout_ms up to 65535; one command with 3000 ms once kept the wheels at
  // 10 rad/s for 3 s. The firmware honours at most kMaxCommandTimeoutMs = 500 ms: the watchdog
  // trips in [500, 502) ms (checked at each 2 ms tick), not at 3000 ms.
  static_assert(kMaxCommandTimeoutMs == 500);
  Harness h;
  h.run(200000, {10.0f, 10.0f, 10.0f, 10.0f}, kEnable, kCmdPeriodUs, 3000);
  ASSERT_FALSE(h.board_.core().watchdog_tripped());
  const std::uint64_t last_cmd_us = h.last_cmd_us_;
  while (!h.board_.core().watchdog_tripped() && h.now_us_ < last_cmd_us + 4000000) h.tick();
  ASSERT_TRUE(h.board_.core().watchdog_tripped());
  EXPECT_GE(h.now_us_ - last_cmd_us, 500000u);
  EXPECT_LT(h.now_us_ - last_cmd_us, 502000u);
  // A timeout below the cap is kept as sent.
  Harness h2;
  h2.run(200000, {10.0f, 10.0f, 10.0f, 10.0f}, kEnable, kCmdPeriodUs, 499);
  const std::uint64_t last2_us = h2.last_cmd_us_;
  while (!h2.board_.core().watchdog_tripped() && h2.now_us_ < last2_us + 4000000) h2.tick();
  EXPECT_GE(h2.now_us_ - last2_us, 499000u);
  EXPECT_LT(h2.now_us_ - last2_us, 501000u);
}

TEST(Firmware, WatchdogRampKeepsTheRatiosBetweenWheelsAndStopsThemOnOneStep) {
  // A turning robot must not veer while the watchdog stops it: all four setpoints shrink by
  // one common factor per tick. Expected: at 400 rad/s^2 and 2 ms ticks the largest |setpoint|
  // (10 rad/s) falls by 0.8 rad/s per tick, the trip tick being the first: after 12 ticks it is
  // 10 - 12 * 0.8 = 0.4 rad/s, and the 13th (0.4 <= 0.8) sets all four to zero together. A
  // per-wheel ramp would zero the 2 rad/s wheel on the 3rd tick and the -5 one on the 7th.
  const std::array<float, 4> w{10.0f, -5.0f, 2.0f, 8.0f};
  Harness h;
  h.run(300000, w, kEnable, kCmdPeriodUs);
  for (std::size_t i = 0; i < 4; ++i) {
    ASSERT_EQ(h.board_.core().wheel_setpoint_radps(kWheels[i]), w[i]);
  }
  while (!h.board_.core().watchdog_tripped()) h.tick();  // the trip tick has ramped once
  int steps = 1;
  float expected_largest = 10.0f - 0.8f;
  while (h.board_.core().wheel_setpoint_radps(kWheels[0]) != 0.0f && steps < 100) {
    const float sp0 = h.board_.core().wheel_setpoint_radps(kWheels[0]);
    EXPECT_NEAR(sp0, expected_largest, 1e-4f) << "step " << steps;
    for (std::size_t i = 1; i < 4; ++i) {
      const float sp = h.board_.core().wheel_setpoint_radps(kWheels[i]);
      EXPECT_NE(sp, 0.0f) << "wheel " << i << " stopped before the others, step " << steps;
      EXPECT_NEAR(sp / sp0, w[i] / w[0], 1e-5f) << "wheel " << i << ", step " << steps;
    }
    h.tick();
    ++steps;
    expected_largest -= 0.8f;
  }
  EXPECT_EQ(steps, 13);
  for (const Wheel wh : kWheels) EXPECT_EQ(h.board_.core().wheel_setpoint_radps(wh), 0.0f);
}

TEST(WatchdogRamp, ScalesAllSpeedsByOneFactorUntilRest) {
  // The pure step shared with the simulator (ramp.hpp), in double as the simulator runs it.
  std::array<double, 4> w{-3.0, 1.5, 0.0, 6.0};
  ramp_toward_rest(w, 1.0);  // largest 6 -> 5: factor 5/6
  EXPECT_DOUBLE_EQ(w[0], -2.5);
  EXPECT_DOUBLE_EQ(w[1], 1.25);
  EXPECT_DOUBLE_EQ(w[2], 0.0);
  EXPECT_DOUBLE_EQ(w[3], 5.0);
  ramp_toward_rest(w, 5.0);  // largest equal to the step: all at rest
  EXPECT_EQ(w, (std::array<double, 4>{}));
  ramp_toward_rest(w, 1.0);  // at rest stays at rest
  EXPECT_EQ(w, (std::array<double, 4>{}));
  // A negative step never speeds the wheels up; a zero step holds them.
  w = {2.0, -1.0, 0.5, 1.0};
  ramp_toward_rest(w, -1.0);
  EXPECT_EQ(w, (std::array<double, 4>{2.0, -1.0, 0.5, 1.0}));
  ramp_toward_rest(w, 0.0);
  EXPECT_EQ(w, (std::array<double, 4>{2.0, -1.0, 0.5, 1.0}));
  // Anything non-finite stops all wheels at once.
  ramp_toward_rest(w, std::nan(""));
  EXPECT_EQ(w, (std::array<double, 4>{}));
  w = {2.0, std::nan(""), 0.5, 1.0};
  ramp_toward_rest(w, 0.1);
  EXPECT_EQ(w, (std::array<double, 4>{}));
  std::array<float, 4> f{1.0f, -INFINITY, 0.0f, 0.0f};
  ramp_toward_rest(f, 0.1f);
  EXPECT_EQ(f, (std::array<float, 4>{}));
}

TEST(Firmware, WatchdogFlagStaysUntilACommandWithEnable) {
  Harness h;
  h.run(200000, {5.0f, 5.0f, 5.0f, 5.0f}, kEnable, kCmdPeriodUs);
  h.run(300000);  // silence: trips
  ASSERT_TRUE(h.board_.core().watchdog_tripped());
  h.run(100000, {5.0f, 5.0f, 5.0f, 5.0f}, 0, kCmdPeriodUs);  // valid, but enable clear
  EXPECT_TRUE(h.board_.core().watchdog_tripped());
  EXPECT_LT(h.max_abs_wheel(), 0.1);
  h.run(300000, {5.0f, 5.0f, 5.0f, 5.0f}, kEnable, kCmdPeriodUs);
  EXPECT_FALSE(h.board_.core().watchdog_tripped());
  EXPECT_NEAR(h.board_.wheel_speed_radps(Wheel::kFrontLeft), 5.0, 0.06);
}

TEST(Firmware, EstopCommandZeroesWheelsAtOnce) {
  Harness h;
  const std::array<float, 4> full{48.0f, 48.0f, 48.0f, 48.0f};
  h.run(400000, full, kEnable, kCmdPeriodUs);
  h.send_cmd(full, kEnable | kEstop);
  EXPECT_TRUE(h.board_.core().estop_active());
  h.tick();
  for (const Wheel w : kWheels) EXPECT_EQ(h.board_.core().wheel_setpoint_radps(w), 0.0f);
  // Braking at the 20 A limit: tau * dw/dt = -8 * 20 - w, so 48 -> 0 would take
  // tau * ln((160 + 48) / 160) = 0.04 * 0.262 = 10.5 ms; the PI leaves the limit on the way
  // (kp * w < 20 A - I) and the 9 ms poles finish it: below 0.5 rad/s at 22 ms in a
  // hand simulation of the same loop; allow 30 ms.
  h.run(30000, full, kEnable | kEstop, kCmdPeriodUs);
  EXPECT_LT(h.max_abs_wheel(), 0.5);
  EXPECT_TRUE(h.last_status_->flags & proto::kStatusFlagEstop);
}

TEST(Firmware, EstopClearsOnlyWithEnableAndEstopClear) {
  Harness h;
  h.run(100000, {5.0f, 5.0f, 5.0f, 5.0f}, kEnable | kEstop, kCmdPeriodUs);
  ASSERT_TRUE(h.board_.core().estop_active());
  h.run(100000, {5.0f, 5.0f, 5.0f, 5.0f}, 0, kCmdPeriodUs);  // enable clear: stays
  EXPECT_TRUE(h.board_.core().estop_active());
  EXPECT_LT(h.max_abs_wheel(), 0.1);
  h.run(300000, {5.0f, 5.0f, 5.0f, 5.0f}, kEnable, kCmdPeriodUs);
  EXPECT_FALSE(h.board_.core().estop_active());
  EXPECT_NEAR(h.board_.wheel_speed_radps(Wheel::kRearRight), 5.0, 0.06);
}

TEST(Firmware, RemoteStopLatchesAndClearsOnlyByACommandAfterRelease) {
  Harness h;
  const std::array<float, 4> w{20.0f, 20.0f, 20.0f, 20.0f};
  h.run(300000, w, kEnable, kCmdPeriodUs);
  h.board_.core().set_remote_stop(true);
  h.run(100000, w, kEnable, kCmdPeriodUs);  // enable + no e-stop, but the remote is pressed
  EXPECT_TRUE(h.board_.core().estop_active());
  EXPECT_EQ(h.last_status_->flags, proto::kStatusFlagEstop | proto::kStatusFlagRemoteStop);
  // From 20 rad/s the brake stays inside the current limit: the 9 ms double pole gives
  // 20 (1 + a t) exp(-a t), a = 112 /s, below 0.1 rad/s after 66 ms.
  EXPECT_LT(h.max_abs_wheel(), 0.1);
  h.board_.core().set_remote_stop(false);
  h.run(4000);                                  // two ticks: one STATUS
  EXPECT_TRUE(h.board_.core().estop_active());  // released, still latched
  EXPECT_EQ(h.last_status_->flags, proto::kStatusFlagEstop);
  h.run(300000, w, kEnable, kCmdPeriodUs);  // the next command clears it
  EXPECT_FALSE(h.board_.core().estop_active());
  EXPECT_NEAR(h.board_.wheel_speed_radps(Wheel::kFrontRight), 20.0, 0.06);
}

TEST(Firmware, EnableClearActivelyBrakesAndHoldsZero) {
  Harness h;
  h.run(100000, {}, 0, kCmdPeriodUs);
  // Someone pushes the robot: a wheel at 10 rad/s.
  h.board_.motor_of(Wheel::kFrontLeft).set_wheel_speed_radps(10.0);
  h.run(2000, {}, 0, kCmdPeriodUs);
  // The PI pushes against the motion (front-left sign +1: negative current)...
  EXPECT_LT(h.board_.motor_of(Wheel::kFrontLeft).applied_current_a(), -4.0);
  // ...and stops it far faster than coasting (tau ln(100) = 184 ms to 0.1 rad/s); the loop's
  // 9 ms double pole takes about 60 ms.
  h.run(80000, {}, 0, kCmdPeriodUs);
  EXPECT_LT(h.max_abs_wheel(), 0.1);
}

TEST(Firmware, DefaultMappingTurnsEachMotorInItsConfiguredDirection) {
  // Pinned defaults: RR -> motor 3 (-1), RL -> motor 2 (+1), FL -> motor 0 (+1),
  // FR -> motor 1 (-1); rotor speed = sign * w * 19.2.
  struct Expect {
    std::size_t motor;
    double sign;
  };
  const std::array<Expect, 4> expect{{{3, -1.0}, {2, 1.0}, {0, 1.0}, {1, -1.0}}};
  for (std::size_t wheel = 0; wheel < 4; ++wheel) {
    Harness h;
    std::array<float, 4> w{};
    w[wheel] = 5.0f;
    h.run(300000, w, kEnable, kCmdPeriodUs);
    for (std::size_t m = 0; m < 4; ++m) {
      const double rotor = h.board_.motor(m).rotor_speed_radps();
      const double want = m == expect[wheel].motor ? expect[wheel].sign * 5.0 * 19.2 : 0.0;
      EXPECT_NEAR(rotor, want, 1.0) << "wire wheel " << wheel << ", motor " << m;
    }
    EXPECT_NEAR(h.board_.wheel_speed_radps(kWheels[wheel]), 5.0, 0.06);
  }
}

TEST(Firmware, CustomMappingIsHonoured) {
  FirmwareConfig c;
  c.wheels = {{{0, 1}, {1, 1}, {2, -1}, {3, -1}}};
  c.gear_ratio = 10.0f;
  ASSERT_EQ(validate(c), nullptr);
  host::MotorPlantConfig plant;
  plant.gear_ratio = 10.0;
  Harness h(c, plant);
  h.run(300000, {0.0f, 0.0f, 4.0f, 0.0f}, kEnable, kCmdPeriodUs);  // front-left only
  EXPECT_NEAR(h.board_.motor(2).wheel_speed_radps(), -4.0, 0.06);
  EXPECT_NEAR(h.board_.motor(0).wheel_speed_radps(), 0.0, 0.06);
}

TEST(Firmware, ValidateNamesTheBadField) {
  FirmwareConfig c;
  c.wheels[1].motor_index = 3;  // motor 3 twice
  ASSERT_NE(validate(c), nullptr);
  EXPECT_STREQ(validate(c), "wheels[].motor_index must name each motor once");
  c = FirmwareConfig{};
  c.wheels[0].sign = 0;
  EXPECT_STREQ(validate(c), "wheels[].sign must be +1 or -1");
  EXPECT_EQ(validate(FirmwareConfig{}), nullptr);
}

TEST(Firmware, PingIsAnsweredWithPongCarryingNonceAndTime) {
  Harness h;
  h.run(10000);
  h.send_raw(h.frame(proto::Ping{0xA5A5F00D}));
  h.tick();
  ASSERT_EQ(h.pongs_.size(), 1u);
  EXPECT_EQ(h.pongs_[0].nonce, 0xA5A5F00Du);
  EXPECT_EQ(h.pongs_[0].mcu_time_us, 10000u);  // received at t = 10 ms
}

TEST(Firmware, StatusIsSentAt250HzWithHandleForce) {
  Harness h;
  h.board_.core().set_handle_force_n({1.5f, -2.0f, 30.0f});
  h.run(1000000);
  EXPECT_EQ(h.statuses_, 250);  // every second tick of 500 Hz, >= 120 Hz
  EXPECT_EQ(h.last_status_->force_n, (std::array<float, 3>{1.5f, -2.0f, 30.0f}));
  EXPECT_EQ(h.last_status_->mcu_time_us, 998000u);  // the tick at 998 ms sent the last one
  EXPECT_EQ(h.decoder_.stats().lost_frames, 0u);
}

TEST(Firmware, CorruptFramesAreCountedInStatusAndDoNotFeedTheWatchdog) {
  Harness h;
  h.run(200000, {5.0f, 5.0f, 5.0f, 5.0f}, kEnable, kCmdPeriodUs);
  const std::uint64_t last_cmd_us = h.last_cmd_us_;
  // Garbage and corrupted commands only from now on.
  proto::WheelCmd cmd;
  cmd.w_radps = {5.0f, 5.0f, 5.0f, 5.0f};
  cmd.flags = kEnable;
  int sent_bad = 0;
  while (!h.board_.core().watchdog_tripped()) {
    auto f = h.frame(cmd);
    f[5] ^= 0x10;  // a float byte: bad CRC
    h.send_raw(f);
    ++sent_bad;
    for (int i = 0; i < 4; ++i) h.tick();
  }
  EXPECT_GE(h.now_us_ - last_cmd_us, 100000u);
  EXPECT_LT(h.now_us_ - last_cmd_us, 110000u);
  h.tick();
  EXPECT_EQ(h.board_.core().rx_stats().dropped_bad_crc, static_cast<std::uint32_t>(sent_bad));
  EXPECT_EQ(h.last_status_->rx_errors, sent_bad);
}

TEST(Firmware, NonFiniteWheelCommandIsRejectedAndCounted) {
  Harness h;
  h.run(200000, {5.0f, 5.0f, 5.0f, 5.0f}, kEnable, kCmdPeriodUs);
  h.send_cmd({std::nanf(""), 5.0f, 5.0f, 5.0f}, kEnable);
  h.tick();
  EXPECT_EQ(h.board_.core().rx_errors(), 1u);
  EXPECT_FLOAT_EQ(h.board_.core().wheel_setpoint_radps(Wheel::kRearRight), 5.0f);
}

TEST(Firmware, EstopBitIsHonouredEvenBesideANonFiniteSpeed) {
  // An e-stop must never be lost to a bad number beside it: the command is still invalid
  // (counted, its speeds never applied, it does not feed the watchdog) but its e-stop latches
  // and the next tick zeroes every setpoint.
  Harness h;
  const std::array<float, 4> w{20.0f, 20.0f, 20.0f, 20.0f};
  h.run(300000, w, kEnable, kCmdPeriodUs);
  h.send_cmd({30.0f, std::nanf(""), 30.0f, 30.0f}, kEnable | kEstop);
  EXPECT_TRUE(h.board_.core().estop_active());
  EXPECT_EQ(h.board_.core().rx_errors(), 1u);
  h.tick();
  for (const Wheel wh : kWheels) EXPECT_EQ(h.board_.core().wheel_setpoint_radps(wh), 0.0f);
  h.run(100000);  // 66 ms to brake from 20 rad/s (RemoteStopLatchesAndClears... above)
  EXPECT_TRUE(h.last_status_->flags & proto::kStatusFlagEstop);
  EXPECT_LT(h.max_abs_wheel(), 0.1);
  // Non-finite e-stops in other places: infinity, and a bare e-stop without enable.
  Harness h2;
  h2.run(300000, w, kEnable, kCmdPeriodUs);
  h2.send_cmd({20.0f, 20.0f, 20.0f, INFINITY}, kEstop);
  EXPECT_TRUE(h2.board_.core().estop_active());
  // The bad command's speeds were never taken: a later valid command with enable and the
  // e-stop clear releases it and the wheels run at that command's speeds, not 30 or inf.
  h.run(300000, {5.0f, 5.0f, 5.0f, 5.0f}, kEnable, kCmdPeriodUs);
  EXPECT_FALSE(h.board_.core().estop_active());
  for (const Wheel wh : kWheels) EXPECT_FLOAT_EQ(h.board_.core().wheel_setpoint_radps(wh), 5.0f);
  EXPECT_EQ(h.board_.core().rx_errors(), 1u);
}

TEST(Firmware, MotorFaultSetsFlagAndStopsAllWheels) {
  Harness h;
  const std::array<float, 4> w{20.0f, 20.0f, 20.0f, 20.0f};
  h.run(300000, w, kEnable, kCmdPeriodUs);
  h.board_.motor(1).set_fault(true);
  h.run(100000, w, kEnable, kCmdPeriodUs);  // 66 ms to brake from 20 rad/s (see above)
  EXPECT_TRUE(h.last_status_->flags & proto::kStatusFlagMotorFault);
  for (const Wheel wh : kWheels) EXPECT_EQ(h.board_.core().wheel_setpoint_radps(wh), 0.0f);
  EXPECT_EQ(h.board_.motor(1).applied_current_a(), 0.0);  // the faulted one is let go
  EXPECT_LT(std::abs(h.board_.wheel_speed_radps(Wheel::kRearLeft)), 0.1);  // the others brake
  h.board_.motor(1).set_fault(false);
  h.run(300000, w, kEnable, kCmdPeriodUs);
  EXPECT_FALSE(h.last_status_->flags & proto::kStatusFlagMotorFault);
  EXPECT_NEAR(h.board_.wheel_speed_radps(Wheel::kRearLeft), 20.0, 0.06);
}

}  // namespace
}  // namespace canefollow::firmware
