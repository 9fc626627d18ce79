#pragma once
// The output folder of a trial (spec/interfaces.md): log.csv, detections.csv and timing.csv
// (docs/timing.md) streamed to disk tick by tick (memory stays flat), summary.json and
// config.yaml. Files are flushed as the trial goes, so a run that stops early (an error,
// Ctrl-C) keeps what it measured.
#include <array>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>

namespace canefollow {

/// One row of log.csv: every column of spec/interfaces.md plus a few extra ones. Values that
/// do not exist at a tick are NaN (written `nan`).
struct LogRow {
  double t_s = 0.0;
  std::array<double, 3> true_body{}, true_phc{}, true_left{}, true_right{};
  std::array<double, 3> raw_left{}, raw_right{}, raw_phc{}, est_phc{};
  std::array<double, 3> target{}, err{};
  std::array<double, 3> cmd_body{};
  std::array<double, 4> cmd_w{}, meas_w{};
  std::array<double, 3> force{};
  int left_tags = 0, right_tags = 0;
  const char* left_source = "lost";
  const char* right_source = "lost";
  const char* safety_state = "idle";
  // Extras.
  std::array<double, 3> robot_world{};     // ground-truth robot pose in the world
  std::array<double, 3> person_world{};    // ground-truth pelvis pose in the world
  std::array<double, 3> person_vel_est{};  // estimated person velocity in the body frame
  std::array<double, 3> odom{};            // wheel odometry X_odom_body
  const char* segment = "";
  // The fusion's time (the capture time of the newest frames) and the true point-foot pose at
  // that time, in the body frame of that time: what the raw estimate is scored against.
  double t_capture_s = 0.0;
  std::array<double, 3> true_phc_capture{};
  int detections_total = 0;
  bool scored = false;  // counted in summary.json's statistics
  // The simulated world's time at the tick (differs from t_s under the scenario's loop_stall
  // and clock_jump faults); NaN on the robot.
  double t_world_s = std::numeric_limits<double>::quiet_NaN();
  // The loop's timing on its own clock (docs/timing.md): the tick's lateness behind its
  // schedule, whether it overran or missed its deadline, and the oldest new frame's age from
  // capture and from arrival when the command was written (NaN: no new frame).
  double late_s = 0.0;
  bool overrun = false;
  bool deadline_miss = false;
  double capture_to_command_s = std::numeric_limits<double>::quiet_NaN();
  double arrival_to_command_s = std::numeric_limits<double>::quiet_NaN();
};

/// One row of timing.csv: the wall time of each stage of a tick, s (runtime TickTiming), in
/// the order read, detect, pose, fuse, control, write, total.
struct TimingRow {
  double t_s = 0.0;
  std::array<double, 7> stages_s{};
};

/// One row of detections.csv.
struct DetectionRow {
  double t_s = 0.0;                    // capture time of the frame the detection came from
  double tick_t_s = 0.0;               // the loop tick that used it (log.csv's t_s)
  std::array<double, 8> corners_px{};  // raw pixel corners u0, v0, .. u3, v3 (library order)
  int hamming = 0;
  int camera = 0;
  int tag_id = 0;
  const char* leg = "none";
  bool used = false;
  std::array<double, 3> p_body_tag{};
  std::array<double, 4> q_body_tag{};  // w, x, y, z
  double reproj_err_px = 0.0;
  double decision_margin = 0.0;
  const char* verdict = "used";  // why it was (not) used
};

/// Streams CSV files into a folder; every method is cheap and does not allocate per row. A
/// write that fails (a full disk, an I/O error) is remembered, the first with its file and
/// error, and reported by close(): the loop's per-tick calls never throw.
class TrialWriter {
 public:
  explicit TrialWriter(const std::filesystem::path& dir);
  ~TrialWriter();
  TrialWriter(const TrialWriter&) = delete;
  TrialWriter& operator=(const TrialWriter&) = delete;

  void write_log(const LogRow& row);
  void write_detection(const DetectionRow& row);
  void write_timing(const TimingRow& row);
  /// Writes a whole text file into the folder (config.yaml, summary.json), through a
  /// temporary file renamed into place; throws std::runtime_error naming the file and the
  /// error when it cannot.
  void write_text(const std::string& name, const std::string& text) const;
  /// Flushes the CSV files (called every second of trial time and on close). Never throws.
  void flush();
  /// Flushes and closes the CSV files; throws std::runtime_error ("cannot write PATH: ERROR")
  /// when any write, flush or close of them failed. The files are closed either way.
  void close();
  const std::filesystem::path& dir() const { return dir_; }

 private:
  void check(std::FILE* f, const char* name);
  void close_files();

  std::filesystem::path dir_;
  std::FILE* log_ = nullptr;
  std::FILE* detections_ = nullptr;
  std::FILE* timing_ = nullptr;
  std::string error_;  // the first failed write, empty if none
};

struct TickRecord;
struct Pose2;
/// A log.csv row with the loop's own columns filled from the tick (estimates, commands,
/// base status, sources, state, odometry); ground-truth and world columns are NaN.
LogRow loop_log_row(const TickRecord& rec, const Pose2& target_body);
/// Writes one detections.csv row per (camera, tag) detection of the tick, kept or not.
void write_detections(TrialWriter& writer, const TickRecord& rec);
/// The tick's timing.csv row.
TimingRow timing_row(const TickRecord& rec);

/// A new folder under `root` named from the trial (scenario, subject, method, time); never
/// reuses an existing folder.
std::filesystem::path new_run_dir(const std::filesystem::path& root, const std::string& stem);

}  // namespace canefollow
