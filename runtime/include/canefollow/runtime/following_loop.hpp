#pragma once
// The 120 Hz following loop (spec/simulation.md, "One loop, two backends"): camera frames and
// the base's status in, one wheel command out. The same code runs on the robot and in the
// simulator; only the backends behind the seam (backends/seam) and the clock differ.
//
//   frames --(detector, image frames only)--> tag detections
//          --(solve_tag_pose, both IPPE solutions)--> tag poses
//          --(LegFusion: eqs. 2-11 or the improved estimator)--> P_hc and its rate
//          --(CommandPipeline: controller, safety supervisor, limits, eq. 12)--> WheelCommand
#include <array>
#include <csignal>
#include <memory>
#include <span>
#include <vector>

#include "canefollow/backends/base_backend.hpp"
#include "canefollow/backends/camera_source.hpp"
#include "canefollow/config/config.hpp"
#include "canefollow/control/command_pipeline.hpp"
#include "canefollow/fusion/camera_health.hpp"
#include "canefollow/fusion/leg_fusion.hpp"
#include "canefollow/fusion/person_estimate.hpp"
#include "canefollow/kinematics/odometry.hpp"
#include "canefollow/perception/detector.hpp"
#include "canefollow/perception/types.hpp"
#include "canefollow/runtime/clock.hpp"
#include "canefollow/runtime/frame_detector.hpp"

namespace canefollow {

/// The loop's timing since the start (run_following counts; the tick records it).
struct LoopStats {
  long ticks = 0;            // ticks run
  long overruns = 0;         // ticks that woke more than one period after their scheduled time
  double max_late_s = 0.0;   // the largest lateness of a tick behind its scheduled time
  long stalls = 0;           // ticks more than base.command_timeout_ms after the previous one
  long deadline_misses = 0;  // ticks whose command was written more than a period after the
                             // tick's scheduled time (overruns included)
};

/// Where one tick's time went (docs/timing.md). The stages' compute times are wall time on the
/// host's steady clock, in simulation too (they differ from run to run); the frames' ages and
/// the deadline are on the loop's clock (in simulation, simulated time: reproducible).
struct TickTiming {
  double read_s = 0.0;     // cameras.read and base.read: taking the frames and the status
  double detect_s = 0.0;   // AprilTag detection of the image frames (whole or windows)
  double pose_s = 0.0;     // the tags' poses (IPPE, both solutions)
  double fuse_s = 0.0;     // odometry, leg fusion, the person's estimate, camera health
  double control_s = 0.0;  // the command pipeline (controller, supervisor, limits, eq. 12)
  double write_s = 0.0;    // base.write: the command onto the link
  double total_s = 0.0;    // from before the read to after the write
  // The oldest of this tick's new frames (the worst case of the tick), from its capture and
  // from its arrival on the host to the command written, s; NaN for a tick without a new frame.
  double capture_to_command_s = kNan;
  double arrival_to_command_s = kNan;
  bool deadline_miss = false;  // the command written more than one period after the schedule
};

/// What the loop, not the sensors, tells one tick.
struct TickInputs {
  bool operator_estop = false;  // the operator's e-stop, engaged while true
  bool operator_reset = false;  // the operator's e-stop reset (a rising edge counts once)
  double late_s = 0.0;          // how far behind its scheduled time the tick runs
  bool overrun = false;         // late by more than one period (the missed ticks are dropped)
  bool stalled = false;         // later than base.command_timeout_ms after the previous tick
};

/// Everything one tick decided, for logging (references stay valid until the next tick).
struct TickRecord {
  double t_s = 0.0;           // the loop's tick time
  double t_estimate_s = 0.0;  // capture time the fusion ran at (t_s minus camera latency)
  int frames = 0;             // camera frames this tick
  int detections = 0;         // (camera, tag) detections this tick, before fusion
  const FusionOutput* fusion = nullptr;
  std::span<const TagPose>
      poses;      // the tag poses fusion ran on (fusion->detections[i] is poses[i])
  Pose2 est_phc;  // what the controller used (body frame, tick time)
  Vec3 est_rate_body = Vec3::Zero();  // its apparent rate in the body frame (m/s, rad/s)
  Pose2 X_odom_body;                  // wheel odometry
  const TickCommand* command = nullptr;
  // What the loop decided; run_following sends it unless RunLimits::hold_still or
  // RunLimits::command_source replaces it.
  WheelCommand wheel_command;
  BaseStatus status;  // what the base reported before this tick
  // Camera health: this tick's changes, and per camera its health and counts so far.
  std::span<const CameraHealthEvent> health_events;
  std::span<const CameraHealthStatus> camera_health;
  double late_s = 0.0;   // this tick's lateness behind its scheduled time
  bool overrun = false;  // ... by more than a period (TickInputs::overrun)
  LoopStats loop;        // the loop's timing so far, this tick included
  TickTiming timing;     // complete once run_following has written the command
};

/// The host's steady clock in seconds (for the stages' compute times; never simulated).
double wall_now_s();

class FollowingLoop {
 public:
  /// Builds the detector (for image frames), the fusion and the command pipeline. Throws for
  /// a configuration they refuse (naming the field).
  explicit FollowingLoop(const Config& cfg);

  /// One tick at `t_s` (the time it really runs at): runs perception on `frames`, fusion and
  /// control; returns the record. `inputs`: the operator's e-stop and reset, the tick's timing.
  const TickRecord& tick(double t_s, std::span<const CameraFrame> frames, const BaseStatus& status,
                         const TickInputs& inputs = {});

  /// After the tick's command is written: the read and write stages' wall times, the loop
  /// clock's time of the write and the tick's scheduled time; completes record().timing and
  /// counts a deadline miss. Returns the completed record.
  const TickRecord& finish_tick(double read_s, double write_s, double total_s, double t_written_s,
                                double t_sched_s);

  const Config& config() const { return cfg_; }
  const FrameDetector& frame_detector() const { return frame_detector_; }

 private:
  Config cfg_;
  FrameDetector frame_detector_;  // the detector on image frames (whole, or tracking windows)
  LegFusion fusion_;
  CommandPipeline pipeline_;
  TickCommand command_;
  double t_prev_s_ = 0.0;
  bool started_ = false;
  PersonEstimator estimator_;
  Odometry odometry_;
  MecanumKinematics kinematics_;
  std::vector<TagDetection> detections_;
  std::vector<TagPose> poses_;
  CameraHealthMonitor health_;
  std::array<double, 2> leg_tag_z_m_{};  // body-frame height of each leg's newest used tag
  double last_capture_s_ = 0.0;
  std::vector<double> camera_capture_s_;  // each camera's newest capture time, earlier ticks
  std::vector<double> camera_newest_s_;   // ... including this tick's frames
  double latency_estimate_s_ = 0.0;
  // This tick's new frames: the earliest capture and the earliest arrival (NaN: no frame).
  double oldest_capture_s_ = kNan;
  double earliest_arrival_s_ = kNan;
  LoopStats stats_;
  TickRecord record_;
};

/// Observes each tick of run_following (logging, statistics, the simulator's ground truth).
class TickObserver {
 public:
  virtual ~TickObserver() = default;
  virtual void on_tick(const TickRecord& record) = 0;
};

/// Sends its own wheel command in place of the loop's at every tick (a velocity bench that
/// drives the base by a profile: the tick still runs and is observed). Called on the control
/// path: must not throw or allocate. The final braking command is the loop's own.
class WheelCommandSource {
 public:
  virtual ~WheelCommandSource() = default;
  virtual WheelCommand command(double t_s, const TickRecord& record) = 0;
};

struct RunLimits {
  double duration_s = 0.0;                  // stop after this much loop time (0: never)
  const volatile int* stop_flag = nullptr;  // stop when *stop_flag != 0 (Ctrl-C)
  // The operator's e-stop: engaged while *estop_flag != 0 (a signal handler may set it).
  const volatile std::sig_atomic_t* estop_flag = nullptr;
  // The operator's e-stop reset: a request, set to 1 by the operator (a signal handler) and
  // cleared by the loop when it passes the reset to a tick.
  volatile std::sig_atomic_t* reset_flag = nullptr;
  bool hold_still = false;  // run the loop but send braked commands (a robot on a bench)
  WheelCommandSource* command_source = nullptr;  // sends its commands instead (hold_still wins)
};

/// The loop itself: on every tick of the clock at cfg.rate_hz, read the cameras and the
/// base, run the FollowingLoop, write the wheel command, tell the observer. Returns the
/// number of ticks run. The last command sent before returning disables the wheels.
///
/// Timing: each tick reads the clock after sleeping until its scheduled time and runs at
/// that real time (cameras, base and tick all see it; with a simulated clock the two are the
/// same). A tick late by more than one period is an overrun: it runs at once and the
/// schedule drops to the next period boundary after it (the missed ticks are not run in a
/// burst, lateness does not accumulate). A tick more than base.command_timeout_ms after the
/// previous one (the MCU's watchdog has tripped, or is about to) is a loop stall: the
/// supervisor stops the robot, the limiter restarts from the measured motion and following
/// resumes only after a steady reacquire. The counts are in TickRecord::loop.
long run_following(Clock& clock, CameraSource& cameras, BaseBackend& base, FollowingLoop& loop,
                   TickObserver& observer, const RunLimits& limits);

}  // namespace canefollow
