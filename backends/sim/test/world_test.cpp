// The world: robot kinematics with slip, grade tilt, handle force, sensing of the person at
// the following target, determinism.
#include "canefollow/sim/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "follower.hpp"

namespace canefollow::sim {
namespace {

const std::string kScenarios = std::string(CANEFOLLOW_SOURCE_DIR) + "/scenarios";

TEST(SimWorld, RobotIntegratesTheWheelSpeedsThroughTheSlipModel) {
  const Config cfg = default_config();
  SimWorld w(cfg, load_scenario("bench-velocity", kScenarios), subject_by_name("P1"),
             Ground::kAsphalt, 1);
  const MecanumKinematics k(cfg.base);
  const WheelSpeeds wheels = k.inverse({1.0, 0.0, 0.0});
  for (int i = 0; i < 500; ++i) w.step(0.002, wheels);  // 1 s at 1 m/s
  // Asphalt: forward efficiency 0.98, so 0.98 m; the slip noise (2 % rms, correlated over
  // 0.1 s) averages to about 2 % / sqrt(5) over a second: +-2 cm at 3 sigma.
  EXPECT_NEAR(w.truth().X_world_body.x, 0.98, 0.03);  // bench: starts at the origin
  EXPECT_NEAR(w.truth().X_world_body.theta, 0.0, 0.02);
}

TEST(SimWorld, HandleForceVanishesAtTheTargetAndLeansDown) {
  const Config cfg = default_config();
  const Subject& p1 = subject_by_name("P1");
  SimWorld w(cfg, load_scenario("straight", kScenarios), p1, Ground::kAsphalt, 1);
  // At t = 0 the person stands at the target: no horizontal force; 3 % of 65 kg x 9.81
  // = 19.1 N downwards.
  EXPECT_NEAR(w.handle_force_n().x(), 0.0, 1e-9);
  EXPECT_NEAR(w.handle_force_n().y(), 0.0, 1e-9);
  EXPECT_NEAR(w.handle_force_n().z(), -0.03 * 65.0 * 9.81, 1e-9);
  // The true pelvis in the body frame is the target.
  EXPECT_NEAR(w.truth().body_pelvis.x, 0.35, 1e-9);
  EXPECT_NEAR(w.truth().body_pelvis.y, 0.45, 1e-9);
}

TEST(SimWorld, RobotTiltsWithTheGradeAndTheWheelsFeelIt) {
  const Config cfg = default_config();
  SimWorld w(cfg, load_scenario("paper-path", kScenarios), subject_by_name("P1"), Ground::kAsphalt,
             1);
  // Facing up a 4 % grade: the body's x axis rises at atan(0.04) = 2.29 deg.
  const Vec3 x = w.truth().X_world_body3.linear().col(0);
  EXPECT_NEAR(std::asin(x.z()), std::atan(0.04), 1e-9);
  // Standing: gravity pulls back along the slope with m g sin(2.29 deg) = 18 x 9.81 x
  // 0.03997 = 7.06 N, and the user's lean (3 % of 65 kg x 9.81 = 19.13 N, vertical) has a
  // component 19.13 x 0.03997 = 0.765 N along the tilted body x, also backwards; the
  // handle spring is relaxed at the target. Per wheel: -(7.06 + 0.765) x 0.076 / 4
  // = -0.1487 N m.
  for (double tau : w.wheel_load_torque_nm()) EXPECT_NEAR(tau, -0.1487, 0.0005);
}

TEST(SimWorld, DefaultRobotSeesBothLegsMostOfTheTimeAtTheFollowingTarget) {
  const Config cfg = default_config();
  SimWorld w(cfg, load_scenario("straight", kScenarios), subject_by_name("P1"), Ground::kAsphalt,
             1);
  std::vector<CameraFrame> frames;
  int ticks = 0;
  std::array<int, 2> seen{};
  double sum_ex = 0.0, sum_ey = 0.0, worst_ex = 0.0, worst_ey = 0.0;
  for (int i = 1; i <= 9000; ++i) {  // 15 s in steps of 1/600 s, reads at 120 Hz
    w.step(1.0 / 600.0, testing::truth_follower(w, cfg));
    if (i % 5 != 0) continue;
    w.read_cameras(w.time_s(), frames);
    if (w.time_s() < 4.0) continue;
    std::array<bool, 2> leg{};
    for (const CameraFrame& f : frames) {
      for (const TagDetection& d : f.detections) {
        if (d.tag_id == 0 || d.tag_id == 1) leg[0] = true;
        if (d.tag_id == 2 || d.tag_id == 3) leg[1] = true;
      }
    }
    ++ticks;
    seen[0] += leg[0];
    seen[1] += leg[1];
    const double ex = w.truth().body_pelvis.x - 0.35, ey = w.truth().body_pelvis.y - 0.45;
    sum_ex += ex;
    sum_ey += ey;
    worst_ex = std::max(worst_ex, std::abs(ex));
    worst_ey = std::max(worst_ey, std::abs(ey));
  }
  // The robot walks on the person's right, so the right calf is the near one: nothing stands
  // between it and the cameras, and only blur in swing takes it. The left calf is behind the
  // right one for part of every stride. Measured shares of reads (this run; P1, P3, P6 x
  // seeds 1-5): near 0.999 (0.969-0.999), far 0.872 (0.815-0.888). Bounds: near > 0.95; far
  // in [0.75, 0.95], so cameras that saw through the near calf fail as well.
  const double near = static_cast<double>(seen[1]) / ticks;
  const double far = static_cast<double>(seen[0]) / ticks;
  EXPECT_GT(near, 0.95);
  EXPECT_GT(far, 0.75);
  EXPECT_LT(far, 0.95);
  // The follower commands v_person + k e (k = 4 /s) and asphalt delivers eta = 0.98 of it
  // forward, so it settles where eta (v + k e) = v: e_x = v (1 - eta) / (eta k) = 1.0 x 0.02
  // / 3.92 = 5.1 mm (the scenario walks at 1.0 m/s; measured mean 6.0 mm, 4.1-6.2 mm over the
  // 15 runs). The slip noise (2 % of 1.0 m/s + 0.005 m/s rms, correlated over 0.1 s)
  // averages over the 11 s to 0.025 x sqrt(0.2 / 11) = 0.0034 m/s, i.e. 0.9 mm of e_x: +-3 mm
  // is 3.5 of those. Sideways
  // the person's mean velocity is 0, so e_y averages 0 (measured -0.1 mm; noise 0.2 mm rms):
  // +-1 mm. Worst over the window (the gait's sway and the noise): measured 2.0 cm in x and
  // 3.3 mm in y (at most 2.0 cm and 4.6 mm over the 15 runs above); bounds 3 cm and 1 cm.
  EXPECT_NEAR(sum_ex / ticks, 1.0 * 0.02 / (0.98 * 4.0), 0.003);
  EXPECT_NEAR(sum_ey / ticks, 0.0, 0.001);
  EXPECT_LT(worst_ex, 0.03);
  EXPECT_LT(worst_ey, 0.01);
}

TEST(SimWorld, SameSeedSameWorldDifferentSeedDifferent) {
  const Config cfg = default_config();
  auto run = [&](std::uint64_t seed) {
    SimWorld w(cfg, load_scenario("paper-path", kScenarios), subject_by_name("P3"), Ground::kBrick,
               seed);
    std::vector<CameraFrame> frames;
    double checksum = 0.0;
    for (int i = 1; i <= 2500; ++i) {
      w.step(0.002, testing::truth_follower(w, cfg));
      if (i % 4 == 0) {
        w.read_cameras(w.time_s(), frames);
        for (const CameraFrame& f : frames) {
          for (const TagDetection& d : f.detections) checksum += d.corners_px[0].x();
        }
      }
    }
    return std::pair(w.truth().X_world_body.x, checksum);
  };
  const auto a = run(11);
  const auto b = run(11);
  const auto c = run(12);
  EXPECT_EQ(a, b);
  EXPECT_NE(a.first, c.first);
  EXPECT_NE(a.second, c.second);
}

TEST(SimWorld, PaperPathEndsWithThePersonStandingAtTheEnd) {
  const Config cfg = default_config();
  const Subject& p1 = subject_by_name("P1");
  SimWorld w(cfg, load_scenario("paper-path", kScenarios), p1, Ground::kAsphalt, 1);
  // 2 s standing + 176 m / 1.02 m/s = 174.5 s of walking + 2 s end hold.
  while (!w.done()) w.step(0.002, testing::truth_follower(w, cfg));
  EXPECT_NEAR(w.truth().distance_m, 176.0, 0.01);
  EXPECT_NEAR(w.time_s(), 2.0 + 176.0 / 1.02 + 2.0, 3.0);
  EXPECT_STREQ(w.truth().segment_name, "straight");
}

}  // namespace
}  // namespace canefollow::sim
