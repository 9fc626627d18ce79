// Paths and the scenario loader.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "canefollow/sim/path.hpp"
#include "canefollow/sim/scenario.hpp"

namespace canefollow::sim {
namespace {

using ::testing::HasSubstr;

const std::string kScenarios = std::string(CANEFOLLOW_SOURCE_DIR) + "/scenarios";

TEST(Path, PaperPathIs176MetresInItsThreeNamedSegments) {
  const Scenario sc = load_scenario("paper-path", kScenarios);
  const Path path(sc.segments, sc.start);
  // Paper section III: incline about 46 m, turn about 57 m, straight about 73 m; 176 m.
  EXPECT_NEAR(path.length_m(), 176.0, 1e-3);
  ASSERT_EQ(path.segments().size(), 3u);
  EXPECT_EQ(path.segments()[0].name, "incline");
  EXPECT_EQ(path.segments()[1].name, "turn");
  EXPECT_EQ(path.segments()[2].name, "straight");
  EXPECT_NEAR(path.segments()[0].length_m, 46.0, 1e-9);
  EXPECT_NEAR(path.segments()[1].length_m, 57.0, 1e-3);  // 36.2873 x pi / 2
  EXPECT_NEAR(path.segments()[2].length_m, 73.0, 1e-9);
  EXPECT_EQ(path.segment_at(50.0), 1);
}

TEST(Path, ArcAndGradeGeometry) {
  const Path path({PathSegment{"up", PathSegment::Type::kLine, 46.0, 0, 0, 0.04},
                   PathSegment{"turn", PathSegment::Type::kArc, 0, 10.0, kPi / 2, 0}},
                  Pose2{});
  // End of the incline: 46 m along x, 46 x 0.04 = 1.84 m up.
  EXPECT_NEAR(path.at(46.0).z_m, 1.84, 1e-12);
  // A 90 deg left arc of radius 10 m from (46, 0) heading +x ends at (56, 10) heading +y.
  const PathPoint end = path.at(path.length_m());
  EXPECT_NEAR(end.p_world_m.x(), 56.0, 1e-9);
  EXPECT_NEAR(end.p_world_m.y(), 10.0, 1e-9);
  EXPECT_NEAR(end.heading_rad, kPi / 2, 1e-12);
  // Projection finds the arc length of a point beside the arc.
  int hint = 0;
  const Vec2 q = path.offset_point(50.0, 0.3);
  EXPECT_NEAR(path.project(q, hint), 50.0, 1e-9);
  EXPECT_EQ(hint, 1);
}

TEST(Scenario, EveryBuiltInScenarioLoads) {
  for (const std::string& name : builtin_scenario_names()) {
    EXPECT_NO_THROW(load_scenario(name, kScenarios)) << name;
  }
}

TEST(Scenario, UnknownKeyIsAnErrorNamingTheKey) {
  try {
    scenario_from_yaml_string("path:\n  - {type: line, length_m: 5, lenght_m: 3}\n", "t.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr("path[0].lenght_m"));
    EXPECT_THAT(e.what(), HasSubstr("unknown key"));
  }
  EXPECT_THROW(scenario_from_yaml_string("speeed: 1\npath: []\n", "t.yaml"), ScenarioError);
}

TEST(Scenario, BadValueIsAnErrorNamingKeyValueAndRange) {
  try {
    scenario_from_yaml_string("path:\n  - {type: arc, radius_m: -2, angle_deg: 90}\n", "t.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr("path[0].radius_m = -2"));
    EXPECT_THAT(e.what(), HasSubstr("[0.5, 100000]"));
  }
  try {
    scenario_from_yaml_string(
        "path:\n  - {type: line, length_m: 5}\nspeed: {mode: constant, value_mps: fast}\n",
        "t.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr("speed.value_mps = 'fast' is not a number"));
  }
  try {
    scenario_from_yaml_string("path:\n  - {type: spiral, length_m: 5}\n", "t.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr("path[0].type = 'spiral' (allowed: line, arc)"));
  }
}

TEST(Scenario, EventsAndSweepParse) {
  const Scenario sc = scenario_from_yaml_string(
      "path:\n  - {type: line, length_m: 50}\n"
      "speed: {mode: sweep, from_mps: 0.5, to_mps: 1.5, step_mps: 0.5, step_duration_s: 10}\n"
      "events:\n"
      "  - {type: hide_tags, t_s: 3, duration_s: 2, leg: left}\n"
      "  - {type: push, t_s: 4, duration_s: 1, force_n: [10, 0, -5]}\n",
      "t.yaml");
  ASSERT_EQ(sc.speed.steps.size(), 3u);  // 0.5, 1.0, 1.5
  EXPECT_DOUBLE_EQ(sc.speed.speed_at(15.0, 0.0), 1.0);
  ASSERT_EQ(sc.events.size(), 2u);
  EXPECT_EQ(sc.events[0].leg, LegSelect::kLeft);
  EXPECT_TRUE(sc.events[0].active(4.9));
  EXPECT_FALSE(sc.events[0].active(5.0));
  EXPECT_DOUBLE_EQ(sc.events[1].force_n.z(), -5.0);
}

TEST(Scenario, BenchVelocityIsTheSinusoidOfTestOne) {
  const Scenario sc = load_scenario("bench-velocity", kScenarios);
  // First segment: x, 0.5 m/s at 0.2 Hz after a 2 s pause: at t = 2 + 1.25 s (a quarter
  // period) the command is the amplitude.
  EXPECT_NEAR(sc.bench_command(3.25).x(), 0.5, 1e-12);
  EXPECT_NEAR(sc.bench_command(1.0).x(), 0.0, 1e-12);
  // 18 segments: 3 axes x 3 amplitudes x (25 s + 10 s), plus 19 pauses of 2 s.
  EXPECT_NEAR(sc.bench_duration_s(), 3 * 3 * 35.0 + 19 * 2.0, 1e-9);
}

}  // namespace
}  // namespace canefollow::sim
