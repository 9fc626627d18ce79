#pragma once
// Scenarios: what the person (or the bench) does in a simulated trial. A scenario is a YAML
// file (docs/scenarios.md describes the format; the built-in ones live in scenarios/).
#include <stdexcept>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/geometry/geometry.hpp"
#include "canefollow/sim/path.hpp"
#include "canefollow/sim/realism.hpp"

namespace canefollow::sim {

/// The longest scenario time, s (a trial's duration, an event's time): 24 h.
inline constexpr double kMaxScenarioTimeS = 24.0 * 3600.0;
/// The fastest walk, m/s, of the scenario keys and of `sim --speed`: beyond a fast walk is
/// not this robot's use.
inline constexpr double kMaxWalkSpeedMps = 2.5;

/// Bad scenario input: a one-line message naming the file, the key, the value and what is
/// allowed. The CLI turns it into exit status 2.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ScenarioKind {
  kWalk,           // the person walks the path (paper-path, straight, ...)
  kTreadmill,      // the person walks on a treadmill in front of a standing robot (Test 3)
  kBenchVelocity,  // no person: the base follows a commanded velocity profile (Test 1)
  kBenchTag,       // a single fixed tag carried past the robot (Test 2)
};

/// The walking speed over time: the subject's Table I speed, a constant, or piecewise
/// constant steps (the person changes speed with a limited acceleration).
struct SpeedProfile {
  enum class Mode { kSubject, kConstant, kSteps };
  struct Step {
    double t_s = 0.0;        // from this time (scenario time) ...
    double speed_mps = 0.0;  // ... this speed
  };
  Mode mode = Mode::kSubject;
  std::string trial = "path1";  // kSubject: which Table I speed (Subject::speed_for_trial)
  double constant_mps = 1.0;    // kConstant
  std::vector<Step> steps;      // kSteps, sorted by time

  /// The commanded speed at scenario time t (before the start delay: the caller's business).
  double speed_at(double t_s, double subject_speed_mps) const;
};

enum class EventType {
  kHideTags,
  kCameraFail,
  kStop,
  kStumble,
  kPush,
  // Fault injection (docs/scenarios.md): the cameras, the link, the microcontroller, the motors
  // and the host's scheduling and clock.
  kCameraFreeze,
  kLinkStall,
  kLinkCorrupt,
  kMcuReset,
  kMotorFault,
  kLoopStall,
  kClockJump,
  // The operator (host side): the e-stop, engaged for duration_s then released, and the
  // deliberate reset the latched e-stop needs before motion (ISO 13850).
  kEstop,
  kReset,
};
enum class LegSelect { kNone, kLeft, kRight, kBoth };

struct Event {
  EventType type = EventType::kStop;
  double t_s = 0.0;
  double duration_s = 0.0;
  // kHideTags: explicit tag ids and / or a leg (resolved with the config's tag ids).
  std::vector<int> tag_ids;
  LegSelect leg = LegSelect::kNone;
  // kCameraFail.
  int camera = 0;
  // kStumble: pelvis lurch in the walking frame (x forward, y left), m.
  Vec2 lurch_m = Vec2::Zero();
  // kPush: force on the handle in the body frame, N.
  Vec3 force_n = Vec3::Zero();
  // kMotorFault: the wire wheel index (0..3, eq. 12 order).
  int wheel = 0;
  // kLinkCorrupt: the probability that a byte on the link (either direction) has a bit flipped.
  double byte_error_rate = 0.0;
  // kClockJump: how far the host clock jumps forward, s.
  double jump_s = 0.0;

  bool active(double t) const { return t >= t_s && t < t_s + duration_s; }
};

/// Test 1: sinusoids v = A sin(2 pi f t) on one axis, one after the other with a pause.
struct BenchVelocitySegment {
  enum class Axis { kX, kY, kYaw };
  Axis axis = Axis::kX;
  double amplitude = 0.0;  // m/s for x and y, rad/s for yaw
  double frequency_hz = 0.0;
  int cycles = 5;
};

/// Test 2: a tag carried at a constant velocity, phases one after the other.
struct BenchTagMotion {
  double vx_mps = 0.0;  // world frame (the robot starts facing +x)
  double vy_mps = 0.0;
  double duration_s = 0.0;
};

/// What a scenario family (scenario_family.hpp, docs/transients.md) asks of the trial it runs
/// in; no YAML key sets it. fit_family_to_trial() applies it once the config and subject are
/// known.
struct FamilyFit {
  bool is_family = false;
  // The path's turns and the lurches are written for a robot on the user's right (side:
  // right); for side: left they are mirrored, so "toward the robot" keeps its meaning.
  bool lateral_for_side_right = false;
  // The robot walks on this side (empty: the config's); a change of side mirrors the cameras.
  bool force_side_left = false;
  std::string camera_layout;  // "": the config's cameras; "three" | "high" (docs/transients.md)
  // Event `event` starts `after_s` after the walker's pelvis reaches arc length `path_m`
  // (timed with the trial's walking speed).
  struct Anchor {
    std::size_t event = 0;
    double path_m = 0.0;
    double after_s = 0.0;
  };
  std::vector<Anchor> anchors;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source_file;
  ScenarioKind kind = ScenarioKind::kWalk;

  // The path (kWalk, kTreadmill): segments and the person's start pose in the world.
  std::vector<PathSegment> segments;
  Pose2 start;
  SpeedProfile speed;
  double start_delay_s = 2.0;  // standing still before the first step
  // Duration of the trial; 0: until the person has stood at the end for `end_hold_s`.
  double duration_s = 0.0;
  double end_hold_s = 2.0;
  std::vector<Event> events;

  // Height of the tags' attachment above the floor (0: the mean camera height of the
  // config, as the paper did: "tags at the same height as the camera").
  double tag_height_m = 0.0;

  // The scenario's `world:` section: which departures from the robot's belief the world has
  // (all on by default; `canefollow sim --world ideal` turns them all off).
  WorldRealism world;

  // Set by scenario families only (scenario_family.hpp).
  FamilyFit family;

  // kBenchVelocity.
  std::vector<BenchVelocitySegment> bench_velocity;
  double bench_pause_s = 2.0;  // between segments
  // kBenchTag.
  int bench_tag_id = 0;
  std::vector<BenchTagMotion> bench_tag;

  /// The commanded base twist (vx, vy, wz) of a kBenchVelocity scenario at time t (zero
  /// outside the segments and for other kinds).
  Vec3 bench_command(double t_s) const;
  /// Total time of the bench profile (velocity or tag), 0 for other kinds.
  double bench_duration_s() const;
};

/// How far the host's clock is ahead of the world's at world time `t_world_s`: the sum of the
/// clock_jump events at or before it (0 without them). The simulated loop, base and cameras
/// stamp with world time plus this offset.
double host_clock_offset_s(const Scenario& scenario, double t_world_s);

/// The operator's e-stop at world time `t_s`: engaged during an `estop` event.
bool operator_estop_at(const Scenario& scenario, double t_s);
/// The first `reset` event in (t_prev_s, t_s] (a press of the reset, once per event).
bool operator_reset_in(const Scenario& scenario, double t_prev_s, double t_s);

/// The names of the built-in scenarios (files `<name>.yaml` in the scenarios folder).
const std::vector<std::string>& builtin_scenario_names();

/// Loads a scenario: `name_or_path` is a built-in name (resolved to
/// `<scenarios_dir>/<name>.yaml`) or a path to a YAML file. Throws ScenarioError.
Scenario load_scenario(const std::string& name_or_path, const std::string& scenarios_dir);

/// Parses the text of a scenario file; `source` names it in error messages.
Scenario scenario_from_yaml_string(const std::string& yaml, const std::string& source);

/// Checks what a scenario says about the robot against its configuration: every camera index
/// of an event is one of the config's cameras, and a bench-tag scenario's tag_id is the
/// configured t0 (tags.left_ids[0], whose attachment the carried tag stands for). Throws
/// ScenarioError naming the file, the key, the value and what is allowed.
void check_scenario_with_config(const Scenario& scenario, const Config& config);

}  // namespace canefollow::sim
