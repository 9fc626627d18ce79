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

// Found by fuzz/scenario_fuzzer.cpp: a map or a list as a key escaped as yaml-cpp's raw "bad
// conversion" (exit 1); it is bad input, refused as a ScenarioError naming where it is.
TEST(Scenario, KeyThatIsNotANameIsAnErrorNamingWhere) {
  try {
    scenario_from_yaml_string("path:\n  - {type: line, {length_m: 5}: 1}\n", "t.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr("path[0] has a key that is not a name"));
  }
  EXPECT_THROW(scenario_from_yaml_string("[a]: 1\n", "t.yaml"), ScenarioError);
}

// A section or list that is missing reads as an invalid yaml-cpp node, whose type yaml-cpp
// throws YAML::InvalidNode for (found by the scenario fuzzer: exit 1 with "invalid node"):
// both are a ScenarioError naming the key.
TEST(Scenario, MissingSectionOrListIsAnErrorNamingIt) {
  try {
    scenario_from_yaml_string("kind: bench-tag\nbench_tag:\n  tag_id: 0\n", "t.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bench_tag.motions"));
    EXPECT_THAT(e.what(), HasSubstr("missing (a list)"));
  }
  try {
    scenario_from_yaml_string("kind: bench-tag\n", "t.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bench_tag"));
  }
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

// The fault events (docs/scenarios.md, "Fault events"): each parses with its fields; a bad
// value names the event's key, the value and the range.
TEST(Scenario, FaultEventsParseAndBadValuesNameTheKey) {
  const Scenario sc = scenario_from_yaml_string(
      "path:\n  - {type: line, length_m: 50}\n"
      "events:\n"
      "  - {type: camera_freeze, t_s: 1, duration_s: 2, camera: 3}\n"
      "  - {type: link_stall, t_s: 2, duration_s: 0.5}\n"
      "  - {type: link_corrupt, t_s: 3, duration_s: 1, rate: 0.25}\n"
      "  - {type: mcu_reset, t_s: 4}\n"
      "  - {type: motor_fault, t_s: 5, duration_s: 1, wheel: 2}\n"
      "  - {type: loop_stall, t_s: 6, duration_s: 0.3}\n"
      "  - {type: clock_jump, t_s: 7, dt_s: 1.5}\n"
      "  - {type: clock_jump, t_s: 9, dt_s: 0.5}\n",
      "t.yaml");
  ASSERT_EQ(sc.events.size(), 8u);
  EXPECT_EQ(sc.events[0].type, EventType::kCameraFreeze);
  EXPECT_EQ(sc.events[0].camera, 3);
  EXPECT_EQ(sc.events[1].type, EventType::kLinkStall);
  EXPECT_DOUBLE_EQ(sc.events[2].byte_error_rate, 0.25);
  EXPECT_EQ(sc.events[3].type, EventType::kMcuReset);
  EXPECT_DOUBLE_EQ(sc.events[3].duration_s, 0.05);  // the default time held in reset
  EXPECT_EQ(sc.events[4].wheel, 2);
  EXPECT_DOUBLE_EQ(sc.events[5].duration_s, 0.3);
  EXPECT_DOUBLE_EQ(sc.events[6].jump_s, 1.5);
  // The host clock's offset: the sum of the jumps so far.
  EXPECT_DOUBLE_EQ(host_clock_offset_s(sc, 6.9), 0.0);
  EXPECT_DOUBLE_EQ(host_clock_offset_s(sc, 7.0), 1.5);
  EXPECT_DOUBLE_EQ(host_clock_offset_s(sc, 10.0), 2.0);
  const std::pair<const char*, const char*> bad[] = {
      {"{type: link_corrupt, t_s: 1, duration_s: 1, rate: 1.5}", "events[0].rate = 1.5"},
      {"{type: link_corrupt, t_s: 1, duration_s: 1}", "events[0].rate missing"},
      {"{type: motor_fault, t_s: 1, duration_s: 1, wheel: 4}", "events[0].wheel = 4"},
      {"{type: loop_stall, t_s: 1, duration_s: 0}", "events[0].duration_s = 0"},
      {"{type: clock_jump, t_s: 1, dt_s: -1}", "events[0].dt_s = -1"},
      {"{type: mcu_reset, t_s: 1, duration_s: 61}", "events[0].duration_s = 61"},
      {"{type: camera_freeze, t_s: 1, duration_s: 1}", "events[0].camera missing"},
      {"{type: link_stall, t_s: 1, duration_s: 1, rate: 0.5}", "events[0].rate unknown key"},
  };
  for (const auto& [event, message] : bad) {
    try {
      scenario_from_yaml_string(
          std::string("path:\n  - {type: line, length_m: 5}\nevents:\n  - ") + event + "\n",
          "t.yaml");
      ADD_FAILURE() << "accepted: " << event;
    } catch (const ScenarioError& e) {
      EXPECT_THAT(e.what(), HasSubstr(message)) << event;
    }
  }
}

// The operator's events: the e-stop engaged over [t_s, t_s + duration_s), a reset once at
// its t_s (in (t_prev, t]: one press, seen by one tick).
TEST(Scenario, OperatorEstopAndResetEvents) {
  const Scenario sc = scenario_from_yaml_string(
      "path:\n  - {type: line, length_m: 50}\n"
      "events:\n"
      "  - {type: estop, t_s: 4, duration_s: 1}\n"
      "  - {type: reset, t_s: 7}\n",
      "t.yaml");
  ASSERT_EQ(sc.events.size(), 2u);
  EXPECT_EQ(sc.events[0].type, EventType::kEstop);
  EXPECT_EQ(sc.events[1].type, EventType::kReset);
  EXPECT_FALSE(operator_estop_at(sc, 3.99));
  EXPECT_TRUE(operator_estop_at(sc, 4.0));
  EXPECT_TRUE(operator_estop_at(sc, 4.99));
  EXPECT_FALSE(operator_estop_at(sc, 5.0));
  EXPECT_FALSE(operator_reset_in(sc, 6.9, 6.99));
  EXPECT_TRUE(operator_reset_in(sc, 6.99, 7.0));
  EXPECT_FALSE(operator_reset_in(sc, 7.0, 7.01));
  const std::pair<const char*, const char*> bad[] = {
      {"{type: estop, t_s: 1}", "events[0].duration_s missing"},
      {"{type: estop, t_s: 1, duration_s: 0}", "events[0].duration_s = 0"},
      {"{type: reset, t_s: 1, duration_s: 1}", "events[0].duration_s"},
  };
  for (const auto& [event, message] : bad) {
    try {
      scenario_from_yaml_string(
          std::string("path:\n  - {type: line, length_m: 5}\nevents:\n  - ") + event + "\n",
          "t.yaml");
      ADD_FAILURE() << "accepted: " << event;
    } catch (const ScenarioError& e) {
      EXPECT_THAT(e.what(), HasSubstr(message)) << event;
    }
  }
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

// Issue 13: inputs a scenario file accepted silently or that hung the trial.
std::string scenario_error(const std::string& yaml) {
  try {
    scenario_from_yaml_string(yaml, "t.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "no error";
}

// Duplicate keys and a second document were read silently (yaml-cpp keeps the first key);
// the configuration loader's check (load_single_yaml_document) refuses them.
TEST(ScenarioLimits, DuplicateKeysAndSecondDocumentsAreRefused) {
  EXPECT_EQ(scenario_error("path:\n  - {type: line, length_m: 5, length_m: 50}\n"),
            "scenario t.yaml: line 2: duplicate key 'path[0].length_m' (a key appears once in a "
            "map)");
  EXPECT_EQ(scenario_error("kind: walk\nkind: treadmill\npath:\n  - {type: line, length_m: 5}\n"),
            "scenario t.yaml: line 2: duplicate key 'kind' (a key appears once in a map)");
  EXPECT_EQ(scenario_error("path:\n  - {type: line, length_m: 5}\n---\nkind: treadmill\n"),
            "scenario t.yaml: the file holds 2 YAML documents (separated by ---); allowed: one");
}

// frequency_hz: 1e-300 made a segment 1e300 s long; step_mps: 1e-300 overflowed the sweep's
// step count (float-to-int UB). Both now have a floor, and the total is at most 24 h.
TEST(ScenarioLimits, QuantitiesThatSizeTheTrialAreBounded) {
  EXPECT_EQ(scenario_error("kind: bench-velocity\nbench_velocity:\n  segments:\n"
                           "    - {axis: x, amplitude: 0.5, frequency_hz: 1e-300}\n"),
            "scenario t.yaml: bench_velocity.segments[0].frequency_hz = 1e-300 is out of range "
            "(allowed [0.01, 5])");
  EXPECT_EQ(scenario_error("path:\n  - {type: line, length_m: 5}\n"
                           "speed: {mode: sweep, from_mps: 0.5, to_mps: 1.5, step_mps: 1e-300, "
                           "step_duration_s: 10}\n"),
            "scenario t.yaml: speed.step_mps = 1e-300 is out of range (allowed [0.01, 2.5])");
  // 1000 cycles at 0.01 Hz: 100000 s, above 86400.
  EXPECT_THAT(scenario_error("kind: bench-velocity\nbench_velocity:\n  segments:\n"
                             "    - {axis: x, amplitude: 0.5, frequency_hz: 0.01, cycles: 1000}\n"),
              HasSubstr("bench_velocity.segments last 100004 s with the pauses; allowed: at most "
                        "86400 s"));
  // 201 steps of 1000 s.
  EXPECT_THAT(scenario_error("path:\n  - {type: line, length_m: 5}\n"
                             "speed: {mode: sweep, from_mps: 0.5, to_mps: 2.5, step_mps: 0.01, "
                             "step_duration_s: 1000}\n"),
              HasSubstr("speed sweep lasts 201000 s (201 steps of step_duration_s); allowed: at "
                        "most 86400 s"));
}

// A camera index beyond the config's cameras exited 1 without the file's name; a bench-tag
// tag_id that is not the configured t0 was accepted and never seen.
TEST(ScenarioLimits, CameraIndexAndBenchTagAreCheckedAgainstTheConfig) {
  Config cfg;
  cfg.cameras.resize(4);
  const Scenario fail = scenario_from_yaml_string(
      "path:\n  - {type: line, length_m: 5}\nevents:\n"
      "  - {type: stop, t_s: 1, duration_s: 1}\n  - {type: camera_fail, t_s: 1, duration_s: 1, "
      "camera: 7}\n",
      "cams.yaml");
  try {
    check_scenario_with_config(fail, cfg);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(),
                 "scenario cams.yaml: events[1].camera = 7 is out of range (allowed 0 .. 3, the "
                 "config's 4 cameras)");
  }
  const Scenario tag = scenario_from_yaml_string(
      "kind: bench-tag\nbench_tag:\n  tag_id: 5\n  motions:\n    - {vx_mps: 0.1, duration_s: 1}\n",
      "tag.yaml");
  try {
    check_scenario_with_config(tag, cfg);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(),
                 "scenario tag.yaml: bench_tag.tag_id = 5 is not the configured tag t0 (allowed: "
                 "tags.left_ids[0] = 0)");
  }
  cfg.tags.left_ids = {5, 6};
  EXPECT_NO_THROW(check_scenario_with_config(tag, cfg));
  EXPECT_NO_THROW(check_scenario_with_config(load_scenario("paper-path", kScenarios), cfg));
}

}  // namespace
}  // namespace canefollow::sim
