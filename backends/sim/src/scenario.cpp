#include "canefollow/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "canefollow/config/config_yaml.hpp"
#include "canefollow/sim/scenario_family.hpp"

namespace canefollow::sim {

double SpeedProfile::speed_at(double t_s, double subject_speed_mps) const {
  switch (mode) {
    case Mode::kSubject:
      return subject_speed_mps;
    case Mode::kConstant:
      return constant_mps;
    case Mode::kSteps: {
      double v = steps.empty() ? 0.0 : steps.front().speed_mps;
      for (const Step& s : steps) {
        if (t_s >= s.t_s) v = s.speed_mps;
      }
      return v;
    }
  }
  return 0.0;
}

Vec3 Scenario::bench_command(double t_s) const {
  if (kind != ScenarioKind::kBenchVelocity) return Vec3::Zero();
  double t0 = bench_pause_s;
  for (const BenchVelocitySegment& seg : bench_velocity) {
    const double len = static_cast<double>(seg.cycles) / seg.frequency_hz;
    if (t_s >= t0 && t_s < t0 + len) {
      // Test 1: v = A sin(2 pi f t), starting and ending at rest.
      const double v = seg.amplitude * std::sin(2.0 * kPi * seg.frequency_hz * (t_s - t0));
      switch (seg.axis) {
        case BenchVelocitySegment::Axis::kX:
          return Vec3(v, 0.0, 0.0);
        case BenchVelocitySegment::Axis::kY:
          return Vec3(0.0, v, 0.0);
        case BenchVelocitySegment::Axis::kYaw:
          return Vec3(0.0, 0.0, v);
      }
    }
    t0 += len + bench_pause_s;
  }
  return Vec3::Zero();
}

double Scenario::bench_duration_s() const {
  if (kind == ScenarioKind::kBenchVelocity) {
    double t = bench_pause_s;
    for (const BenchVelocitySegment& s : bench_velocity) {
      t += static_cast<double>(s.cycles) / s.frequency_hz + bench_pause_s;
    }
    return t;
  }
  if (kind == ScenarioKind::kBenchTag) {
    double t = start_delay_s;
    for (const BenchTagMotion& m : bench_tag) t += m.duration_s;
    return t + end_hold_s;
  }
  return 0.0;
}

double host_clock_offset_s(const Scenario& scenario, double t_world_s) {
  // 1 us of tolerance: callers pass the world's time summed from its 2 ms steps.
  double offset_s = 0.0;
  for (const Event& e : scenario.events)
    if (e.type == EventType::kClockJump && e.t_s <= t_world_s + 1e-6) offset_s += e.jump_s;
  return offset_s;
}

bool operator_estop_at(const Scenario& scenario, double t_s) {
  for (const Event& e : scenario.events)
    if (e.type == EventType::kEstop && e.active(t_s)) return true;
  return false;
}

bool operator_reset_in(const Scenario& scenario, double t_prev_s, double t_s) {
  for (const Event& e : scenario.events)
    if (e.type == EventType::kReset && e.t_s > t_prev_s && e.t_s <= t_s) return true;
  return false;
}

const std::vector<std::string>& builtin_scenario_names() {
  static const std::vector<std::string> names = {
      "paper-path", "straight",    "walk",         "speed-sweep", "stop-and-go",
      "sharp-turn", "tags-vanish", "person-stops", "handle-push", "bench-velocity",
      "bench-tag",  "bench-tag-y", "bench-detect"};
  return names;
}

Scenario load_scenario(const std::string& name_or_path, const std::string& scenarios_dir) {
  namespace fs = std::filesystem;
  fs::path file(name_or_path);
  const auto& names = builtin_scenario_names();
  // A scenario family's walk (docs/transients.md) is generated, not read.
  if (is_family_name(name_or_path)) return family_scenario(name_or_path);
  if (std::find(names.begin(), names.end(), name_or_path) != names.end()) {
    file = fs::path(scenarios_dir) / (name_or_path + ".yaml");
  } else if (!fs::exists(file)) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    std::string families;
    for (const auto& f : scenario_families()) families += (families.empty() ? "" : ", ") + f.name;
    throw ScenarioError("scenario '" + name_or_path + "': not a built-in name (" + list +
                        "), a family (family:<" + families +
                        ">[:key=value...]) nor a readable "
                        "file");
  }
  std::string text;
  try {
    // A regular file of at most kMaxInputFileBytes: a FIFO would block the read and a huge
    // file take minutes to parse.
    text = read_input_file(file.string());
  } catch (const std::runtime_error& e) {
    throw ScenarioError(std::string("scenario: ") + e.what());
  }
  return scenario_from_yaml_string(text, file.string());
}

void check_scenario_with_config(const Scenario& sc, const Config& cfg) {
  const std::string where = "scenario " + sc.source_file + ": ";
  const int n_cameras = static_cast<int>(cfg.cameras.size());
  for (std::size_t i = 0; i < sc.events.size(); ++i) {
    const Event& e = sc.events[i];
    const bool names_camera =
        e.type == EventType::kCameraFail || e.type == EventType::kCameraFreeze;
    if (names_camera && (e.camera < 0 || e.camera >= n_cameras)) {
      throw ScenarioError(where + "events[" + std::to_string(i) +
                          "].camera = " + std::to_string(e.camera) +
                          " is out of range (allowed 0 .. " + std::to_string(n_cameras - 1) +
                          ", the config's " + std::to_string(n_cameras) + " cameras)");
    }
  }
  // Test 2's tag is worn as t0 of the left calf (its attachment, its id).
  if (sc.kind == ScenarioKind::kBenchTag && !cfg.tags.left_ids.empty() &&
      sc.bench_tag_id != cfg.tags.left_ids[0]) {
    throw ScenarioError(where + "bench_tag.tag_id = " + std::to_string(sc.bench_tag_id) +
                        " is not the configured tag t0 (allowed: tags.left_ids[0] = " +
                        std::to_string(cfg.tags.left_ids[0]) + ")");
  }
}

}  // namespace canefollow::sim
