#include "canefollow/kinematics/mecanum.hpp"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "canefollow/config/config.hpp"

namespace canefollow {
namespace {

constexpr double kR = 0.076;
constexpr double kK = 0.40;  // a + b
constexpr int kRR = index(Wheel::kRearRight);
constexpr int kRL = index(Wheel::kRearLeft);
constexpr int kFL = index(Wheel::kFrontLeft);
constexpr int kFR = index(Wheel::kFrontRight);

// ros2_controllers mecanum_drive_controller (quoted in spec/system.md section 4):
// FL = vx - vy - (a+b) wz, FR = vx + vy + (a+b) wz, RL = vx + vy - (a+b) wz,
// RR = vx - vy + (a+b) wz, all over r.
WheelSpeeds ros2_formulas(double vx, double vy, double wz) {
  WheelSpeeds w{};
  w[kFL] = (vx - vy - kK * wz) / kR;
  w[kFR] = (vx + vy + kK * wz) / kR;
  w[kRL] = (vx + vy - kK * wz) / kR;
  w[kRR] = (vx - vy + kK * wz) / kR;
  return w;
}

TEST(Mecanum, ForwardVelocityTurnsAllWheelsAtOneOverR) {
  const MecanumKinematics k(kR, kK);
  const WheelSpeeds w = k.inverse({1.0, 0.0, 0.0});
  // Eq. 12 with [1, 0, 0]: every row is 1/r = 1/0.076 = 13.157894736842 rad/s.
  for (double wi : w) EXPECT_NEAR(wi, 13.157894736842, 1e-9);
}

TEST(Mecanum, LeftVelocityMatchesEq12Column2) {
  const MecanumKinematics k(kR, kK);
  const WheelSpeeds w = k.inverse({0.0, 1.0, 0.0});
  // Eq. 12 column 2 is [-1, 1, -1, 1] / r: RR and FL backwards, RL and FR forwards.
  EXPECT_NEAR(w[kRR], -13.157894736842, 1e-9);
  EXPECT_NEAR(w[kRL], 13.157894736842, 1e-9);
  EXPECT_NEAR(w[kFL], -13.157894736842, 1e-9);
  EXPECT_NEAR(w[kFR], 13.157894736842, 1e-9);
}

TEST(Mecanum, CounterClockwiseTurnDrivesRightWheelsForward) {
  const MecanumKinematics k(kR, kK);
  const WheelSpeeds w = k.inverse({0.0, 0.0, 1.0});
  // Eq. 12 column 3 is (a+b) [1, -1, -1, 1] / r = 0.40 / 0.076 = 5.263157894737 rad/s:
  // the right wheels (RR, FR) roll forward, the left ones backward: counter-clockwise.
  EXPECT_NEAR(w[kRR], 5.263157894737, 1e-9);
  EXPECT_NEAR(w[kRL], -5.263157894737, 1e-9);
  EXPECT_NEAR(w[kFL], -5.263157894737, 1e-9);
  EXPECT_NEAR(w[kFR], 5.263157894737, 1e-9);
}

TEST(Mecanum, RowsAreTheRos2ControllersWheelsForAnyTwist) {
  const MecanumKinematics k(kR, kK);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 100; ++i) {
    const double vx = u(rng), vy = u(rng), wz = u(rng);
    const WheelSpeeds w = k.inverse({vx, vy, wz});
    const WheelSpeeds ref = ros2_formulas(vx, vy, wz);
    for (int j = 0; j < kNumWheels; ++j) EXPECT_NEAR(w[j], ref[j], 1e-12);
  }
}

TEST(Mecanum, ForwardKinematicsRecoversTheSignsOfEachMotion) {
  const MecanumKinematics k(kR, kK);
  // All wheels forward at 1/r: the robot moves forward at 1 m/s.
  const BodyTwist fwd = k.forward({1.0 / kR, 1.0 / kR, 1.0 / kR, 1.0 / kR});
  EXPECT_NEAR(fwd.vx_mps, 1.0, 1e-12);
  EXPECT_NEAR(fwd.vy_mps, 0.0, 1e-12);
  EXPECT_NEAR(fwd.wz_radps, 0.0, 1e-12);
  // ros2_controllers' pattern for vy = +1 (left) is recovered as +1.
  EXPECT_NEAR(k.forward(ros2_formulas(0.0, 1.0, 0.0)).vy_mps, 1.0, 1e-12);
  // Right wheels forward, left wheels backward: counter-clockwise (wz > 0).
  WheelSpeeds turn{};
  turn[kRR] = turn[kFR] = 1.0;
  turn[kRL] = turn[kFL] = -1.0;
  // wz = r / (4 (a+b)) * 4 = 0.076 / 0.40 = 0.19 rad/s.
  EXPECT_NEAR(k.forward(turn).wz_radps, 0.19, 1e-12);
}

TEST(Mecanum, ForwardMatrixIsThePseudoInverseOfEq12) {
  const MecanumKinematics k(kR, kK);
  const Eigen::Matrix<double, 3, 4> pinv =
      k.ik_matrix().completeOrthogonalDecomposition().pseudoInverse();
  EXPECT_LT((k.fk_matrix() - pinv).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Mecanum, ForwardOfInverseIsIdentity) {
  const MecanumKinematics k(kR, kK);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 100; ++i) {
    const BodyTwist v{u(rng), u(rng), u(rng)};
    const BodyTwist back = k.forward(k.inverse(v));
    EXPECT_NEAR(back.vx_mps, v.vx_mps, 1e-12);
    EXPECT_NEAR(back.vy_mps, v.vy_mps, 1e-12);
    EXPECT_NEAR(back.wz_radps, v.wz_radps, 1e-12);
  }
}

TEST(Mecanum, SaturationScalesAllWheelsByOneFactorKeepingDirection) {
  const MecanumKinematics k(kR, kK);
  // vx = 2, vy = 1, wz = 2: RR = (2 - 1 + 0.8) / 0.076 = 23.684 rad/s,
  // FR = (2 + 1 + 0.8) / 0.076 = 50.0 rad/s, the fastest; a 25 rad/s limit halves all.
  const BodyTwist v{2.0, 1.0, 2.0};
  const SaturatedCommand s = k.saturate(v, 25.0);
  EXPECT_NEAR(s.scale, 0.5, 1e-12);
  EXPECT_NEAR(s.twist.vx_mps, 1.0, 1e-12);
  EXPECT_NEAR(s.twist.vy_mps, 0.5, 1e-12);
  EXPECT_NEAR(s.twist.wz_radps, 1.0, 1e-12);
  EXPECT_NEAR(s.wheels[kFR], 25.0, 1e-9);
  const WheelSpeeds unsat = k.inverse(v);
  for (int j = 0; j < kNumWheels; ++j) EXPECT_NEAR(s.wheels[j], 0.5 * unsat[j], 1e-9);
  // The logged twist is exactly the one whose inverse kinematics is sent.
  const WheelSpeeds ik = k.inverse(s.twist);
  for (int j = 0; j < kNumWheels; ++j) EXPECT_DOUBLE_EQ(s.wheels[j], ik[j]);
}

TEST(Mecanum, SaturationLeavesFeasibleCommandsAlone) {
  const MecanumKinematics k(kR, kK);
  const SaturatedCommand s = k.saturate({0.5, -0.2, 0.3}, 48.0);
  EXPECT_EQ(s.scale, 1.0);
  EXPECT_EQ(s.twist.vx_mps, 0.5);
  EXPECT_EQ(s.twist.vy_mps, -0.2);
  EXPECT_EQ(s.twist.wz_radps, 0.3);
}

TEST(Mecanum, NonFiniteOrOverflowingInputsGiveZeroWheels) {
  const MecanumKinematics k(kR, kK);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const BodyTwist& v : {BodyTwist{nan, 0, 0}, BodyTwist{0, inf, 0}, BodyTwist{0, 0, -inf},
                             BodyTwist{1e308, -1e308, -1e308}}) {
    const SaturatedCommand s = k.saturate(v, 48.0);
    for (double wi : s.wheels) EXPECT_EQ(wi, 0.0);
    EXPECT_TRUE(is_finite(s.twist));
  }
  for (double wi : k.inverse({nan, 0, 0})) EXPECT_EQ(wi, 0.0);
}

TEST(Mecanum, RejectsNonPositiveGeometryNamingTheField) {
  EXPECT_THROW(MecanumKinematics(0.0, kK), std::invalid_argument);
  try {
    MecanumKinematics bad(kR, -1.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("base.a_plus_b_m"), std::string::npos);
  }
}

TEST(Mecanum, ConfigDefaultsArePaperRobot) {
  const MecanumKinematics k(BaseConfig{});
  EXPECT_EQ(k.wheel_radius_m(), 0.076);
  EXPECT_EQ(k.a_plus_b_m(), 0.40);
}

}  // namespace
}  // namespace canefollow
