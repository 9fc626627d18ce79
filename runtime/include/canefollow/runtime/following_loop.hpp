#pragma once
// The 120 Hz following loop (spec/simulation.md, "One loop, two backends"): camera frames and
// the base's status in, one wheel command out. The same code runs on the robot and in the
// simulator; only the backends behind the seam (backends/seam) and the clock differ.
//
//   frames --(detector, image frames only)--> tag detections
//          --(solve_tag_pose, both IPPE solutions)--> tag poses
//          --(LegFusion: eqs. 2-11 or the improved estimator)--> P_hc and its rate
//          --(CommandPipeline: controller, safety supervisor, limits, eq. 12)--> WheelCommand
#include <memory>
#include <span>
#include <vector>

#include "canefollow/backends/seam.hpp"
#include "canefollow/config/config.hpp"
#include "canefollow/control/command_pipeline.hpp"
#include "canefollow/fusion/leg_fusion.hpp"
#include "canefollow/fusion/person_tracker.hpp"
#include "canefollow/kinematics/odometry.hpp"
#include "canefollow/perception/detector.hpp"
#include "canefollow/perception/types.hpp"
#include "canefollow/runtime/clock.hpp"

namespace canefollow {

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
  WheelCommand wheel_command;  // what was sent
  BaseStatus status;           // what the base reported before this tick
};

class FollowingLoop {
 public:
  /// Builds the detector (for image frames), the fusion and the command pipeline. Throws for
  /// a configuration they refuse (naming the field).
  explicit FollowingLoop(const Config& cfg);

  /// One tick at `t_s`: runs perception on `frames`, fusion and control; returns the record.
  /// `operator_estop` is the operator's e-stop (remote or command line).
  const TickRecord& tick(double t_s, std::span<const CameraFrame> frames, const BaseStatus& status,
                         bool operator_estop = false);

  const Config& config() const { return cfg_; }

 private:
  Config cfg_;
  std::unique_ptr<Detector> detector_;  // created on the first image frame
  LegFusion fusion_;
  CommandPipeline pipeline_;
  TickCommand command_;
  double t_prev_s_ = 0.0;
  bool started_ = false;
  bool use_tracker_ = false;
  PersonTracker tracker_;
  Odometry odometry_;
  MecanumKinematics kinematics_;
  std::vector<TagDetection> detections_;
  std::vector<TagPose> poses_;
  double last_capture_s_ = 0.0;
  double latency_estimate_s_ = 0.0;
  TickRecord record_;
};

/// Observes each tick of run_following (logging, statistics, the simulator's ground truth).
class TickObserver {
 public:
  virtual ~TickObserver() = default;
  virtual void on_tick(const TickRecord& record) = 0;
};

struct RunLimits {
  double duration_s = 0.0;                    // stop after this much loop time (0: never)
  const volatile int* stop_flag = nullptr;    // stop when *stop_flag != 0 (Ctrl-C)
  const volatile bool* estop_flag = nullptr;  // operator e-stop when true
  bool hold_still = false;  // run the loop but send braked commands (a robot on a bench)
};

/// The loop itself: on every tick of the clock at cfg.rate_hz, read the cameras and the
/// base, run the FollowingLoop, write the wheel command, tell the observer. Returns the
/// number of ticks run. The last command sent before returning disables the wheels.
long run_following(Clock& clock, CameraSource& cameras, BaseBackend& base, FollowingLoop& loop,
                   TickObserver& observer, const RunLimits& limits);

}  // namespace canefollow
