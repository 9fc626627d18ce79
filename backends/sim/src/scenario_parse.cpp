// A scenario file's text to a Scenario (docs/scenarios.md lists the keys and their ranges).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "canefollow/config/config_yaml.hpp"
#include "canefollow/sim/scenario.hpp"
#include "scenario_yaml_reader.hpp"

namespace canefollow::sim {

namespace {

using scenario_yaml::fmt_double;
using scenario_yaml::MapReader;
using scenario_yaml::sequence;

// Ranges of the scenario keys (docs/scenarios.md repeats them); the time and speed limits are
// scenario.hpp's.
constexpr double kMaxGradePct = 15.0;  // steeper than any accessible path (ADA: 8.33 %)
constexpr double kMaxLengthM = 100000.0;
constexpr double kMinSweepStepMps = 0.01;
constexpr double kMinBenchFrequencyHz = 0.01;

void parse_path(const MapReader& top, Scenario& sc) {
  const YAML::Node list = sequence(top, "path");
  if (list.size() == 0) top.fail("path", "must have at least one segment");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const MapReader r(list[i], "path[" + std::to_string(i) + "]", top.source());
    r.only({"name", "type", "length_m", "radius_m", "angle_deg", "grade_pct"});
    PathSegment seg;
    seg.name = r.text("name", "segment" + std::to_string(i));
    const std::string type = r.choice("type", {"line", "arc"}, "line", true);
    seg.grade = r.number("grade_pct", -kMaxGradePct, kMaxGradePct, 0.0) / 100.0;
    if (type == "line") {
      if (r.has("radius_m") || r.has("angle_deg")) {
        r.fail(r.key_path("type"), "= 'line' takes length_m, not radius_m / angle_deg");
      }
      seg.type = PathSegment::Type::kLine;
      seg.length_m = r.number("length_m", 0.0, kMaxLengthM, 0.0, true, true);
    } else {
      if (r.has("length_m")) {
        r.fail(r.key_path("length_m"), "is not allowed on an arc (length = radius x angle)");
      }
      seg.type = PathSegment::Type::kArc;
      seg.radius_m = r.number("radius_m", 0.5, kMaxLengthM, 0.0, true);
      const double angle_deg = r.number("angle_deg", -180.0, 180.0, 0.0, true);
      if (angle_deg == 0.0) r.fail(r.key_path("angle_deg"), "= 0 (an arc must turn)");
      seg.angle_rad = deg_to_rad(angle_deg);
    }
    sc.segments.push_back(seg);
  }
}

void parse_speed(const MapReader& top, Scenario& sc) {
  const MapReader r(top.node("speed"), "speed", top.source());
  const std::string mode =
      r.choice("mode", {"subject", "constant", "steps", "sweep"}, "subject", true);
  SpeedProfile& sp = sc.speed;
  if (mode == "subject") {
    r.only({"mode", "trial"});
    sp.mode = SpeedProfile::Mode::kSubject;
    sp.trial = r.choice(
        "trial",
        {"path1", "path2", "exp2-1", "exp2-2", "exp2-3", "exp2-4", "exp2-5", "exp2-6", "exp2-7"},
        "path1");
  } else if (mode == "constant") {
    r.only({"mode", "value_mps"});
    sp.mode = SpeedProfile::Mode::kConstant;
    sp.constant_mps = r.number("value_mps", 0.0, kMaxWalkSpeedMps, 0.0, true, true);
  } else if (mode == "steps") {
    r.only({"mode", "steps"});
    sp.mode = SpeedProfile::Mode::kSteps;
    const YAML::Node list = sequence(r, "steps");
    double last_t = -1.0;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const MapReader s(list[i], "speed.steps[" + std::to_string(i) + "]", top.source());
      s.only({"t_s", "speed_mps"});
      SpeedProfile::Step st;
      st.t_s = s.number("t_s", 0.0, kMaxScenarioTimeS, 0.0, true);
      st.speed_mps = s.number("speed_mps", 0.0, kMaxWalkSpeedMps, 0.0, true);
      if (st.t_s <= last_t)
        s.fail(s.key_path("t_s"), "= " + fmt_double(st.t_s) + " must be after the previous step");
      last_t = st.t_s;
      sp.steps.push_back(st);
    }
    if (sp.steps.empty()) r.fail("speed.steps", "must have at least one step");
  } else {  // sweep: piecewise constant from `from_mps` to `to_mps`.
    r.only({"mode", "from_mps", "to_mps", "step_mps", "step_duration_s"});
    sp.mode = SpeedProfile::Mode::kSteps;
    const double from = r.number("from_mps", 0.0, kMaxWalkSpeedMps, 0.0, true, true);
    const double to = r.number("to_mps", 0.0, kMaxWalkSpeedMps, 0.0, true, true);
    // At least 0.01 m/s: a finer step only multiplies the steps, and a vanishing one would
    // overflow the step count's conversion to int.
    const double step = r.number("step_mps", kMinSweepStepMps, kMaxWalkSpeedMps, 0.0, true);
    const double dur = r.number("step_duration_s", 1.0, kMaxScenarioTimeS, 0.0, true);
    const int n = static_cast<int>(std::floor(std::abs(to - from) / step + 1e-9)) + 1;
    if (static_cast<double>(n) * dur > kMaxScenarioTimeS) {
      r.fail("speed", "sweep lasts " + fmt_double(static_cast<double>(n) * dur) + " s (" +
                          std::to_string(n) + " steps of step_duration_s); allowed: at most " +
                          fmt_double(kMaxScenarioTimeS) + " s");
    }
    const double sign = to >= from ? 1.0 : -1.0;
    for (int i = 0; i < n; ++i) {
      sp.steps.push_back(
          {static_cast<double>(i) * dur, from + sign * static_cast<double>(i) * step});
    }
    if (sc.duration_s <= 0.0) sc.duration_s = sc.start_delay_s + static_cast<double>(n) * dur;
  }
}

void parse_events(const MapReader& top, Scenario& sc) {
  const YAML::Node list = sequence(top, "events");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const MapReader r(list[i], "events[" + std::to_string(i) + "]", top.source());
    Event e;
    const std::string type = r.choice(
        "type",
        {"hide_tags", "camera_fail", "stop", "stumble", "push", "camera_freeze", "link_stall",
         "link_corrupt", "mcu_reset", "motor_fault", "loop_stall", "clock_jump", "estop", "reset"},
        "", true);
    e.t_s = r.number("t_s", 0.0, kMaxScenarioTimeS, 0.0, true);
    if (type == "hide_tags") {
      r.only({"type", "t_s", "duration_s", "leg", "ids"});
      e.type = EventType::kHideTags;
      e.duration_s = r.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0, true, true);
      const std::string leg = r.choice("leg", {"none", "left", "right", "both"}, "none");
      e.leg = leg == "left"    ? LegSelect::kLeft
              : leg == "right" ? LegSelect::kRight
              : leg == "both"  ? LegSelect::kBoth
                               : LegSelect::kNone;
      if (r.has("ids")) {
        const YAML::Node ids = sequence(r, "ids");
        for (std::size_t k = 0; k < ids.size(); ++k) {
          int id = -1;
          try {
            id = ids[k].as<int>();
          } catch (const YAML::Exception&) {
            r.fail(r.key_path("ids") + "[" + std::to_string(k) + "]", "is not an integer");
          }
          if (id < 0) {
            r.fail(r.key_path("ids") + "[" + std::to_string(k) + "]",
                   "= " + std::to_string(id) + " is out of range (allowed >= 0)");
          }
          e.tag_ids.push_back(id);
        }
      }
      if (e.leg == LegSelect::kNone && e.tag_ids.empty()) {
        r.fail(r.key_path("leg"), "missing: hide_tags needs `leg` or `ids`");
      }
    } else if (type == "camera_fail") {
      r.only({"type", "t_s", "duration_s", "camera"});
      e.type = EventType::kCameraFail;
      e.duration_s = r.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0, true, true);
      e.camera = r.integer("camera", 0, 15, 0, true);
    } else if (type == "stop") {
      r.only({"type", "t_s", "duration_s"});
      e.type = EventType::kStop;
      e.duration_s = r.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0, true, true);
    } else if (type == "stumble") {
      r.only({"type", "t_s", "lurch_m"});
      e.type = EventType::kStumble;
      e.duration_s = 1.2;  // lurch 0.25 s, recovery about 1 s
      if (!r.has("lurch_m")) r.fail(r.key_path("lurch_m"), "missing ([forward, left] in m)");
      e.lurch_m = r.vector<2>("lurch_m", -0.5, 0.5);
    } else if (type == "camera_freeze") {
      r.only({"type", "t_s", "duration_s", "camera"});
      e.type = EventType::kCameraFreeze;
      e.duration_s = r.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0, true, true);
      e.camera = r.integer("camera", 0, 15, 0, true);
    } else if (type == "link_stall") {
      r.only({"type", "t_s", "duration_s"});
      e.type = EventType::kLinkStall;
      e.duration_s = r.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0, true, true);
    } else if (type == "link_corrupt") {
      r.only({"type", "t_s", "duration_s", "rate"});
      e.type = EventType::kLinkCorrupt;
      e.duration_s = r.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0, true, true);
      e.byte_error_rate = r.number("rate", 0.0, 1.0, 0.0, true, true);
    } else if (type == "mcu_reset") {
      r.only({"type", "t_s", "duration_s"});
      e.type = EventType::kMcuReset;
      // Held in reset and booting: a few ms for an STM32 without a bootloader's wait.
      e.duration_s = r.number("duration_s", 0.0, 60.0, 0.05);
    } else if (type == "motor_fault") {
      r.only({"type", "t_s", "duration_s", "wheel"});
      e.type = EventType::kMotorFault;
      e.duration_s = r.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0, true, true);
      e.wheel = r.integer("wheel", 0, 3, 0, true);
    } else if (type == "loop_stall") {
      r.only({"type", "t_s", "duration_s"});
      e.type = EventType::kLoopStall;
      e.duration_s = r.number("duration_s", 0.0, 60.0, 0.0, true, true);
    } else if (type == "estop") {
      r.only({"type", "t_s", "duration_s"});
      e.type = EventType::kEstop;
      e.duration_s = r.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0, true, true);
    } else if (type == "reset") {
      r.only({"type", "t_s"});
      e.type = EventType::kReset;
    } else if (type == "clock_jump") {
      r.only({"type", "t_s", "dt_s"});
      e.type = EventType::kClockJump;
      e.jump_s = r.number("dt_s", 0.0, 3600.0, 0.0, true, true);
    } else {
      r.only({"type", "t_s", "duration_s", "force_n"});
      e.type = EventType::kPush;
      e.duration_s = r.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0, true, true);
      if (!r.has("force_n")) r.fail(r.key_path("force_n"), "missing ([x, y, z] in N)");
      e.force_n = r.vector<3>("force_n", -1000.0, 1000.0);
    }
    sc.events.push_back(e);
  }
}

void parse_bench_velocity(const MapReader& top, Scenario& sc) {
  const MapReader r(top.node("bench_velocity"), "bench_velocity", top.source());
  r.only({"pause_s", "segments"});
  sc.bench_pause_s = r.number("pause_s", 0.0, 60.0, 2.0);
  const YAML::Node list = sequence(r, "segments");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const MapReader s(list[i], "bench_velocity.segments[" + std::to_string(i) + "]", top.source());
    s.only({"axis", "amplitude", "frequency_hz", "cycles"});
    BenchVelocitySegment seg;
    const std::string axis = s.choice("axis", {"x", "y", "yaw"}, "", true);
    seg.axis = axis == "x"   ? BenchVelocitySegment::Axis::kX
               : axis == "y" ? BenchVelocitySegment::Axis::kY
                             : BenchVelocitySegment::Axis::kYaw;
    seg.amplitude = s.number("amplitude", 0.0, 3.0, 0.0, true, true);
    // At least 0.01 Hz (a 100 s period): the segment lasts cycles / frequency.
    seg.frequency_hz = s.number("frequency_hz", kMinBenchFrequencyHz, 5.0, 0.0, true);
    seg.cycles = s.integer("cycles", 1, 1000, 5);
    sc.bench_velocity.push_back(seg);
  }
  if (sc.bench_duration_s() > kMaxScenarioTimeS) {
    r.fail(r.key_path("segments"), "last " + fmt_double(sc.bench_duration_s()) +
                                       " s with the pauses; allowed: at most " +
                                       fmt_double(kMaxScenarioTimeS) + " s");
  }
}

void parse_bench_tag(const MapReader& top, Scenario& sc) {
  const MapReader r(top.node("bench_tag"), "bench_tag", top.source());
  r.only({"tag_id", "motions"});
  sc.bench_tag_id = r.integer("tag_id", 0, 100000, 0);
  const YAML::Node list = sequence(r, "motions");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const MapReader s(list[i], "bench_tag.motions[" + std::to_string(i) + "]", top.source());
    s.only({"vx_mps", "vy_mps", "duration_s"});
    BenchTagMotion m;
    m.vx_mps = s.number("vx_mps", -kMaxWalkSpeedMps, kMaxWalkSpeedMps, 0.0);
    m.vy_mps = s.number("vy_mps", -kMaxWalkSpeedMps, kMaxWalkSpeedMps, 0.0);
    m.duration_s = s.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0, true, true);
    sc.bench_tag.push_back(m);
  }
}

// `world: ideal` (every effect off), `world: realistic` (every effect on, the default) or a
// map of the effects' switches (realism.hpp), each true or false; an effect not named stays on.
void parse_world(const MapReader& top, Scenario& sc) {
  const YAML::Node n = top.node("world");
  if (n.IsScalar()) {
    const std::string v = n.Scalar();
    if (v == "ideal") {
      sc.world = WorldRealism::ideal();
    } else if (v == "realistic") {
      sc.world = WorldRealism{};
    } else {
      top.fail("world", "= '" + v + "' (allowed: ideal, realistic, or a map of switches)");
    }
    return;
  }
  const MapReader r(n, "world", top.source());
  r.only({"calibration_errors", "gait_variability", "outliers", "image_effects"});
  auto flag = [&](const char* key, bool& out) {
    if (!r.has(key)) return;
    const YAML::Node v = r.node(key);
    const std::string text = v.IsScalar() ? v.Scalar() : std::string("(not a scalar)");
    if (text == "true") {
      out = true;
    } else if (text == "false") {
      out = false;
    } else {
      r.fail(r.key_path(key), "= '" + text + "' is not a switch (allowed: true, false)");
    }
  };
  flag("calibration_errors", sc.world.calibration_errors);
  flag("gait_variability", sc.world.gait_variability);
  flag("outliers", sc.world.outliers);
  flag("image_effects", sc.world.image_effects);
}

}  // namespace

Scenario scenario_from_yaml_string(const std::string& yaml, const std::string& source) {
  YAML::Node root;
  try {
    // One document, no duplicate key: the configuration loader's check.
    root = load_single_yaml_document(yaml, "");
  } catch (const std::runtime_error& e) {
    throw ScenarioError("scenario " + source + ": " + e.what());
  }
  const MapReader top(root, "", source);
  top.only({"name", "description", "kind", "start", "path", "speed", "start_delay_s", "duration_s",
            "end_hold_s", "events", "tag_height_m", "bench_velocity", "bench_tag", "world"});
  Scenario sc;
  sc.source_file = source;
  sc.name = top.text("name", std::filesystem::path(source).stem().string());
  sc.description = top.text("description", "");
  const std::string kind =
      top.choice("kind", {"walk", "treadmill", "bench-velocity", "bench-tag"}, "walk");
  sc.kind = kind == "walk"             ? ScenarioKind::kWalk
            : kind == "treadmill"      ? ScenarioKind::kTreadmill
            : kind == "bench-velocity" ? ScenarioKind::kBenchVelocity
                                       : ScenarioKind::kBenchTag;
  sc.start_delay_s = top.number("start_delay_s", 0.0, 600.0, 2.0);
  sc.duration_s = top.number("duration_s", 0.0, kMaxScenarioTimeS, 0.0);
  sc.end_hold_s = top.number("end_hold_s", 0.0, 600.0, 2.0);
  sc.tag_height_m = top.number("tag_height_m", 0.0, 0.6, 0.0);
  if (sc.tag_height_m != 0.0 && sc.tag_height_m < 0.15) {
    top.fail("tag_height_m", "= " + fmt_double(sc.tag_height_m) +
                                 " is out of range (allowed 0 = camera height, or [0.15, 0.6])");
  }
  if (top.has("start")) {
    const MapReader r(top.node("start"), "start", source);
    r.only({"x_m", "y_m", "heading_deg"});
    sc.start.x = r.number("x_m", -1e5, 1e5, 0.0);
    sc.start.y = r.number("y_m", -1e5, 1e5, 0.0);
    sc.start.theta = deg_to_rad(r.number("heading_deg", -360.0, 360.0, 0.0));
  }
  const bool walks = sc.kind == ScenarioKind::kWalk || sc.kind == ScenarioKind::kTreadmill;
  if (walks) {
    if (!top.has("path")) top.fail("path", "missing (a walk needs a path)");
    parse_path(top, sc);
    if (top.has("speed")) parse_speed(top, sc);
  } else {
    for (const char* k : {"path", "speed"}) {
      if (top.has(k)) top.fail(k, "is not used by kind '" + kind + "'");
    }
  }
  if (top.has("events")) parse_events(top, sc);
  if (top.has("world")) parse_world(top, sc);
  if (sc.kind == ScenarioKind::kBenchVelocity) {
    if (!top.has("bench_velocity")) top.fail("bench_velocity", "missing");
    parse_bench_velocity(top, sc);
  } else if (top.has("bench_velocity")) {
    top.fail("bench_velocity", "is only for kind 'bench-velocity'");
  }
  if (sc.kind == ScenarioKind::kBenchTag) {
    if (!top.has("bench_tag")) top.fail("bench_tag", "missing");
    parse_bench_tag(top, sc);
  } else if (top.has("bench_tag")) {
    top.fail("bench_tag", "is only for kind 'bench-tag'");
  }
  return sc;
}

}  // namespace canefollow::sim
