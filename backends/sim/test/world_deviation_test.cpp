// The world against the robot's belief: the drawn calibration errors have the configured
// spread, the ideal world is the belief, a seed gives one world, the true config and the
// attachments' placement reach the world, and the scenario's `world:` section.
#include "canefollow/sim/world_deviation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "canefollow/sim/world.hpp"

namespace canefollow::sim {
namespace {

const std::string kScenarios = std::string(CANEFOLLOW_SOURCE_DIR) + "/scenarios";

double sample_sd(const std::vector<double>& v) {
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

TEST(WorldDeviation, DrawsHaveTheConfiguredSpread) {
  const Config belief = default_config();
  const CalibrationErrorMagnitudes m;
  // 2000 seeds: the sample sd of a Gaussian is within 1/sqrt(2 N) = 1.6 % of sigma (1 sd),
  // so the 10 % band is six of its standard errors wide.
  constexpr int kSeeds = 2000;
  std::vector<WorldDeviation> draws;
  for (int s = 0; s < kSeeds; ++s) draws.push_back(draw_world_deviation(belief, 1000 + s, "P1", m));
  auto check = [&](const char* what, double sigma,
                   const std::function<double(const WorldDeviation&)>& get) {
    std::vector<double> v;
    for (const WorldDeviation& d : draws) v.push_back(get(d));
    EXPECT_NEAR(sample_sd(v), sigma, 0.10 * sigma) << what;
  };
  ASSERT_GE(belief.cameras.size(), 2u);
  for (std::size_t c = 0; c < belief.cameras.size(); ++c) {
    check("fx_rel", m.focal_rel, [c](const WorldDeviation& d) { return d.cameras[c].fx_rel; });
    check("fy_rel", m.focal_rel, [c](const WorldDeviation& d) { return d.cameras[c].fy_rel; });
    check("cx_px", m.principal_point_px,
          [c](const WorldDeviation& d) { return d.cameras[c].cx_px; });
    check("cy_px", m.principal_point_px,
          [c](const WorldDeviation& d) { return d.cameras[c].cy_px; });
    for (std::size_t k = 0; k < 4; ++k) {
      check("distortion", m.distortion[k],
            [c, k](const WorldDeviation& d) { return d.cameras[c].distortion[k]; });
    }
    for (int k = 0; k < 3; ++k) {
      check("mount xyz", m.mount_translation_m,
            [c, k](const WorldDeviation& d) { return d.cameras[c].xyz_m(k); });
      check("mount rpy", m.mount_rotation_deg,
            [c, k](const WorldDeviation& d) { return d.cameras[c].rpy_deg(k); });
    }
  }
  check("tag size", m.tag_size_rel, [](const WorldDeviation& d) { return d.tag_size_rel; });
  for (std::size_t leg = 0; leg < 2; ++leg) {
    check("along calf", m.attachment_along_calf_m,
          [leg](const WorldDeviation& d) { return d.attachments[leg].along_calf_m; });
    check("about calf", m.attachment_about_calf_deg,
          [leg](const WorldDeviation& d) { return d.attachments[leg].about_calf_deg; });
    check("tilt x", m.attachment_tilt_deg,
          [leg](const WorldDeviation& d) { return d.attachments[leg].tilt_x_deg; });
    check("tilt y", m.attachment_tilt_deg,
          [leg](const WorldDeviation& d) { return d.attachments[leg].tilt_y_deg; });
  }
  check("wheel radius", m.wheel_radius_rel,
        [](const WorldDeviation& d) { return d.wheel_radius_rel; });
  check("a + b", m.a_plus_b_m, [](const WorldDeviation& d) { return d.a_plus_b_m; });
  check("calf tape", m.calf_radius_tape_m,
        [](const WorldDeviation& d) { return d.calf_radius_tape_m; });
  check("ankle tape", m.ankle_below_tag_tape_m,
        [](const WorldDeviation& d) { return d.ankle_below_tag_tape_m; });
  // k3 is not perturbed (sigma 0): exactly zero.
  EXPECT_EQ(draws[0].cameras[0].distortion[4], 0.0);
}

TEST(WorldDeviation, TheIdealWorldIsTheBelief) {
  const Config belief = default_config();
  const WorldDeviation d = ideal_world_deviation(belief);
  EXPECT_FALSE(d.applied);
  const Config w = d.world_config(belief);
  ASSERT_EQ(w.cameras.size(), belief.cameras.size());
  for (std::size_t i = 0; i < w.cameras.size(); ++i) {
    EXPECT_EQ(w.cameras[i].fx, belief.cameras[i].fx);
    EXPECT_EQ(w.cameras[i].fy, belief.cameras[i].fy);
    EXPECT_EQ(w.cameras[i].cx, belief.cameras[i].cx);
    EXPECT_EQ(w.cameras[i].cy, belief.cameras[i].cy);
    EXPECT_EQ(w.cameras[i].distortion, belief.cameras[i].distortion);
    EXPECT_EQ(w.cameras[i].xyz_m, belief.cameras[i].xyz_m);
    EXPECT_EQ(w.cameras[i].rpy_deg, belief.cameras[i].rpy_deg);
  }
  EXPECT_EQ(w.tags.size_m, belief.tags.size_m);
  EXPECT_EQ(w.base.wheel_radius_m, belief.base.wheel_radius_m);
  EXPECT_EQ(w.base.a_plus_b_m, belief.base.a_plus_b_m);
  EXPECT_EQ(d.calf_radius_tape_m, 0.0);
  EXPECT_EQ(d.ankle_below_tag_tape_m, 0.0);
  for (const Pose3& X : d.X_leg_placed()) EXPECT_TRUE(X.isApprox(Pose3::Identity(), 0.0));
}

TEST(WorldDeviation, OneSeedOneWorldWhateverTheMethod) {
  Config paper = default_config();
  paper.method = Method::kPaper;
  Config improved = default_config();
  improved.method = Method::kImproved;
  const WorldDeviation a = draw_world_deviation(paper, 7, "P1");
  const WorldDeviation b = draw_world_deviation(improved, 7, "P1");
  const WorldDeviation c = draw_world_deviation(paper, 8, "P1");
  EXPECT_EQ(a.tag_size_rel, b.tag_size_rel);
  EXPECT_NE(a.tag_size_rel, c.tag_size_rel);
  EXPECT_EQ(a.attachments[1].along_calf_m, b.attachments[1].along_calf_m);
  EXPECT_EQ(a.cameras[0].fx_rel, b.cameras[0].fx_rel);
  EXPECT_NE(a.cameras[0].fx_rel, c.cameras[0].fx_rel);
  // Another subject on the same robot: the robot's calibration is the same, the user's
  // attachments and tape measurements are their own.
  const WorldDeviation p2 = draw_world_deviation(paper, 7, "P2");
  EXPECT_EQ(p2.cameras[3].rpy_deg, a.cameras[3].rpy_deg);
  EXPECT_EQ(p2.wheel_radius_rel, a.wheel_radius_rel);
  EXPECT_NE(p2.calf_radius_tape_m, a.calf_radius_tape_m);
  EXPECT_NE(p2.attachments[1].about_calf_deg, a.attachments[1].about_calf_deg);
}

TEST(WorldDeviation, TheWorldConfigCarriesTheDraw) {
  const Config belief = default_config();
  const WorldDeviation d = draw_world_deviation(belief, 3, "P1");
  const Config w = d.world_config(belief);
  for (std::size_t i = 0; i < w.cameras.size(); ++i) {
    const CameraConfig& b = belief.cameras[i];
    const CameraConfig& t = w.cameras[i];
    const CameraDeviation& e = d.cameras[i];
    EXPECT_DOUBLE_EQ(t.fx, b.fx * (1.0 + e.fx_rel));
    EXPECT_DOUBLE_EQ(t.cy, b.cy + e.cy_px);
    EXPECT_DOUBLE_EQ(t.distortion[0], b.distortion[0] + e.distortion[0]);
    EXPECT_TRUE(t.xyz_m.isApprox(b.xyz_m + e.xyz_m, 1e-15));
    // The mount turned in the camera's frame: R_true = R_belief R(delta), through the
    // config's roll-pitch-yaw (round trip to 1e-12).
    const Mat3 expected = b.X_body_cam().linear() * rotation_from_rpy(deg_to_rad(e.rpy_deg.x()),
                                                                      deg_to_rad(e.rpy_deg.y()),
                                                                      deg_to_rad(e.rpy_deg.z()));
    EXPECT_LT((t.X_body_cam().linear() - expected).norm(), 1e-12);
    // The angle between the believed and the true optical axes: about sqrt(2) x 0.3 deg
    // (two axes tilt it); bounded well inside 5 sigma.
    const double axis_deg = rad_to_deg(std::acos(
        std::clamp(b.X_body_cam().linear().col(2).dot(t.X_body_cam().linear().col(2)), -1.0, 1.0)));
    EXPECT_LT(axis_deg, 5.0 * 0.3 * std::sqrt(2.0));
  }
  EXPECT_DOUBLE_EQ(w.tags.size_m, belief.tags.size_m * (1.0 + d.tag_size_rel));
  EXPECT_DOUBLE_EQ(w.base.wheel_radius_m, belief.base.wheel_radius_m * (1.0 + d.wheel_radius_rel));
  EXPECT_DOUBLE_EQ(w.base.a_plus_b_m, belief.base.a_plus_b_m + d.a_plus_b_m);
}

TEST(WorldDeviation, AnAttachmentTurnedAboutTheCalfStaysOnIt) {
  AttachmentDeviation a;
  a.about_calf_deg = 10.0;
  a.along_calf_m = 0.004;
  const Pose3 X = a.X_leg_placed();
  // A point on the calf's surface (radius 5 cm, in front) moves round the calf by 10 deg
  // and up by 4 mm: its distance from the axis stays 5 cm.
  const Vec3 p = X * Vec3(0.05, 0.0, 0.0);
  EXPECT_NEAR(std::hypot(p.x(), p.y()), 0.05, 1e-12);
  EXPECT_NEAR(rad_to_deg(std::atan2(p.y(), p.x())), 10.0, 1e-9);
  EXPECT_NEAR(p.z(), 0.004, 1e-12);
}

TEST(WorldDeviation, TheWorldWearsTheTagsWherePlaced) {
  const Config cfg = default_config();
  const Scenario sc = load_scenario("straight", kScenarios);
  const Subject& p1 = subject_by_name("P1");
  SimWorld plain(cfg, sc, p1, Ground::kAsphalt, 5);
  SimParameters params;
  AttachmentDeviation up;
  up.along_calf_m = 0.01;
  params.X_leg_placed = std::array<Pose3, 2>{up.X_leg_placed(), Pose3::Identity()};
  SimWorld placed(cfg, sc, p1, Ground::kAsphalt, 5, params);
  const WheelSpeeds still{};
  for (int i = 0; i < 1500; ++i) {  // 3 s: the person is walking
    plain.step(0.002, still);
    placed.step(0.002, still);
  }
  const SceneSnapshot& a = plain.scene_history().at_or_before(plain.time_s());
  const SceneSnapshot& b = placed.scene_history().at_or_before(placed.time_s());
  ASSERT_EQ(a.n_tags, 4);
  ASSERT_EQ(b.n_tags, 4);
  const Vec3 z_left = plain.person()->state().legs[0].X_world_leg.linear().col(2);
  for (int k = 0; k < 4; ++k) {
    const Vec3 d = b.tags[static_cast<std::size_t>(k)].X_world_tag.translation() -
                   a.tags[static_cast<std::size_t>(k)].X_world_tag.translation();
    if (k < 2) {  // left: 1 cm up its calf
      EXPECT_LT((d - 0.01 * z_left).norm(), 1e-9) << k;
    } else {  // right: where eqs. 3-4 put it
      EXPECT_LT(d.norm(), 1e-12) << k;
    }
  }
}

TEST(ScenarioWorld, TheSectionSetsTheSwitches) {
  const std::string walk = "path:\n  - {name: a, type: line, length_m: 5}\n";
  EXPECT_TRUE(scenario_from_yaml_string(walk, "t.yaml").world.any());
  const Scenario ideal = scenario_from_yaml_string(walk + "world: ideal\n", "t.yaml");
  EXPECT_FALSE(ideal.world.any());
  const Scenario some = scenario_from_yaml_string(
      walk + "world: {calibration_errors: false, outliers: false}\n", "t.yaml");
  EXPECT_FALSE(some.world.calibration_errors);
  EXPECT_FALSE(some.world.outliers);
  EXPECT_TRUE(some.world.gait_variability);
  EXPECT_TRUE(some.world.image_effects);
  EXPECT_TRUE(scenario_from_yaml_string(walk + "world: realistic\n", "t.yaml").world.any());
}

TEST(ScenarioWorld, BadInputIsNamed) {
  const std::string walk = "path:\n  - {name: a, type: line, length_m: 5}\n";
  auto message = [&](const std::string& world) {
    try {
      scenario_from_yaml_string(walk + world, "t.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message("world: perfect\n"),
            "scenario t.yaml: world = 'perfect' (allowed: ideal, realistic, or a map of switches)");
  EXPECT_EQ(message("world: {lens: true}\n"),
            "scenario t.yaml: world.lens unknown key (allowed here: calibration_errors, "
            "gait_variability, outliers, image_effects)");
  EXPECT_EQ(message("world: {outliers: maybe}\n"),
            "scenario t.yaml: world.outliers = 'maybe' is not a switch (allowed: true, false)");
}

}  // namespace
}  // namespace canefollow::sim
