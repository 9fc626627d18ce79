#pragma once
// One simulated trial, end to end (spec/simulation.md, spec/interfaces.md): the world, the
// base backend (simulated, or a microcontroller over the serial link), the camera source
// (geometric or rendered images), the one following loop, the output folder and its summary.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/metrics/error_stats.hpp"
#include "canefollow/metrics/transient_metrics.hpp"
#include "canefollow/runtime/following_loop.hpp"
#include "data_dir.hpp"  // scenarios_dir(), tools_dir()
#include "timing_summary.hpp"

namespace canefollow {

struct TrialOptions {
  std::string scenario = "paper-path";
  std::string subject = "P1";
  std::string ground = "asphalt";
  std::string sensing = "geometric";  // geometric | image
  std::uint64_t seed = 1;
  double duration_s = 0.0;        // 0: the scenario's own
  std::string base = "sim";       // sim | serial:PATH
  std::filesystem::path out_dir;  // empty: no output folder (experiments)
  bool quiet = false;
  bool figures = true;
  bool calf_radius_from_subject = true;
  bool ankle_from_subject =
      true;                // person.ankle_below_tag_m := tag height - the subject's ankle height
  double speed_mps = 0.0;  // > 0: walk at this constant speed (Experiment 2)  //
                           // person.calf_radius_m := the subject's true radius
  bool mcap = true;        // write run.mcap into out_dir (docs/mcap.md)
  // Image frames recorded to this file as MJPEG with their times (docs/capture.md); empty: none.
  std::filesystem::path record_frames;
  // --world: realistic keeps the scenario's `world:` section (every effect on unless it turns
  // some off); ideal turns every effect off (sim::WorldRealism::ideal()).
  std::string world = "realistic";
  // The control target moves by this constant (x_m, y_m as control.target gives them, for
  // side: right; theta_deg); the errors are still scored against the config's control.target,
  // the pose the user is to be kept at. The calibrated paper baseline (docs/metrics.md).
  TargetConfig target_offset{0.0, 0.0, 0.0};
  std::string method_label;  // the method's name in the outputs; empty: the config's method
};

struct ErrorTriple {
  ErrorStats tracking, tracking_pointfoot, tracking_self;
};

struct SegmentResult {
  std::string name;
  ErrorTriple errors;
};

struct SafetyEventRecord {
  double t_s = 0.0;
  std::string from, to, cause;
};

/// A camera health event (fusion/camera_health.hpp), kept apart from the safety events.
struct HealthEventRecord {
  double t_s = 0.0;
  int camera = -1;
  std::string kind;  // no_frames | no_tags
  bool recovered = false;
  double duration_s = 0.0;
  std::string message;  // e.g. "camera 0 (cam0): no frame for 0.50 s"
};

/// One camera over the trial.
struct CameraHealthRecord {
  std::string name;
  long frames = 0, detections = 0, ticks_leg_in_view = 0;
  bool healthy = true;  // no health fault open at the end
};

/// Test 1 (bench-velocity): the base's velocity tracking for one profile segment.
struct VelocitySegmentResult {
  std::string axis;        // x | y | yaw
  double amplitude = 0.0;  // m/s or rad/s
  double frequency_hz = 0.0;
  double mean_abs_error = 0.0;  // mean |commanded - realised| (m/s or rad/s)
  long samples = 0;
};

/// A stop or stumble of the person and how the robot followed through it (docs/metrics.md).
struct TransientRecord {
  std::string kind;  // stop | stumble
  double t_s = 0.0;
  double overshoot_m = 0.0;
  double t_overshoot_s = 0.0;
  double recovery_s = 0.0;  // NaN: never back under 5 cm for 0.5 s
};

struct BaseStatus;

struct TrialResult {
  std::string scenario, subject, ground, method, sensing;
  std::uint64_t seed = 0;
  double duration_s = 0.0;
  double distance_m = 0.0;
  double mean_speed_mps = 0.0;
  ErrorTriple overall;
  std::vector<SegmentResult> segments;
  ErrorStats estimation;
  long frames = 0;
  double left_leg_rate = 0.0, right_leg_rate = 0.0;
  // Image frames: detection by tracking windows (detector.tracking), its full-frame searches,
  // and frames whose detection was skipped (runtime/frame_detector.hpp).
  bool detector_tracking = false;
  long full_searches = 0, skipped_frames = 0;
  double max_speed_mps = 0.0, max_accel_mps2 = 0.0, max_wz_radps = 0.0;
  double max_true_speed_mps = 0.0;
  std::vector<SafetyEventRecord> events;
  std::vector<HealthEventRecord> health_events;
  std::vector<CameraHealthRecord> cameras;
  // The person is acquired when the robot first follows them. Bench-velocity (no person) and
  // the treadmill (wheels held braked) are no following trials: acquisition does not apply.
  bool follows = true;
  bool acquired = false;
  // When acquired: the time of the first tick in the following state.
  double time_to_acquire_s = 0.0;
  std::vector<TransientRecord> transients;
  TransientSummary transient_summary;
  // The supervisor's "person lost" transitions while the person was in the world and no
  // scenario event hid them from the cameras (hide_tags, camera_fail, camera_freeze).
  std::vector<double> user_lost_t_s;
  std::size_t user_lost_sensing_events = 0;  // the others: lost while the scenario hid them
  std::vector<VelocitySegmentResult> velocity_tracking;  // bench-velocity only
  double wall_s = 0.0;
  double realtime_factor = 0.0;
  // Link health (serial base).
  std::uint64_t commands_sent = 0;
  std::uint32_t host_rx_errors = 0, host_lost_frames = 0, mcu_rx_errors = 0;
  // The loop's timing (runtime/following_loop.hpp LoopStats).
  LoopStats loop;
  TimingSummary timing;  // the stages' wall times and the frames' ages (docs/timing.md)
  // The link's counts from the newest status and the loop's timing.
  void set_link_and_loop(const BaseStatus& status, const LoopStats& loop);
  bool interrupted = false;
  std::filesystem::path out_dir;
  // summary.json's `world`: the realism switches and the drawn calibration errors (JSON).
  std::string world_json;
};

/// Runs one trial. Throws UsageError / ConfigError / ScenarioError for bad input (before
/// anything runs) and std::runtime_error for a failure while running (outputs are closed and
/// kept in either case).
TrialResult run_trial(const Config& cfg, const TrialOptions& opts);

/// summary.json of spec/interfaces.md (summary_json.cpp).
std::string summary_json(const TrialResult& r);
/// The short table printed after a trial (summary_table.cpp).
std::string summary_table(const TrialResult& r);

}  // namespace canefollow
