#pragma once
// The loop's perception of image frames: the AprilTag detector on every frame's whole image,
// or with detector.tracking (libs/perception tracking_detector.hpp) on windows around where
// the previous tick's fused legs are predicted, with full searches in turn. The frames of a
// tick are planned here, on the caller's thread, and detected by detector.workers workers
// (detect_pool.hpp); the detections are the same for any number of workers.
#include <array>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "canefollow/backends/camera_source.hpp"
#include "canefollow/config/config.hpp"
#include "canefollow/fusion/leg_fusion.hpp"
#include "canefollow/kinematics/mecanum.hpp"
#include "canefollow/perception/detector.hpp"
#include "canefollow/perception/tracking_detector.hpp"
#include "canefollow/runtime/detect_pool.hpp"

namespace canefollow {

/// The tracking planner's settings from the configuration: detector.full_search_hz and
/// window_px; a leg is lost beyond the leg filter's prediction horizon (fusion.kf.max_predict_s
/// with the Kalman filter, else eq. 10's delta1).
TrackingSettings tracking_settings(const Config& cfg);

/// The cylinder holding one attachment's tags about the calf axis (tracking windows): the
/// tags' centres' distance from the axis (eqs. 3-4) plus half a tag's diagonal plus
/// kLegTargetMarginM, and half a tag's diagonal plus the margin above and below.
LegTarget leg_target_shape(const Config& cfg);

/// How far a leg may be from its prediction and still have its tags in its window, m. The
/// prediction follows the leg filter's velocity, so the margin covers the error of one tick's
/// extrapolation, not the motion (a swinging calf moves up to 3.3 cm per 120 Hz tick). With
/// 2 cm the tracking benchmark kept every reference tag and leg (docs/perception.md).
inline constexpr double kLegTargetMarginM = 0.02;

class FrameDetector {
 public:
  /// Throws std::invalid_argument for invalid detector or tracking settings.
  explicit FrameDetector(const Config& cfg);

  bool tracking() const { return planner_.has_value(); }

  /// Detects the tags of this tick's image frames (frames without an image, and frames no
  /// newer than their camera's `camera_capture_s`, are left out). `t_s`: the tick's time,
  /// `latency_s` the frames' expected age, for predicting the legs to the capture time.
  /// Returns when every frame is detected. Rethrows the exception of the first frame that
  /// threw (an image the detector refuses; full searches count first), whichever worker met it.
  void detect(double t_s, double latency_s, std::span<const CameraFrame> frames,
              std::span<const double> camera_capture_s);

  /// Frame `i`'s detections from the last detect() (empty for a frame left out).
  std::span<const TagDetection> detections(std::size_t i) const;

  /// After fusion: the fused legs at `t_estimate_s` (body frame) for the next tick's windows;
  /// `leg_tag_z_m` each leg's tags' height (NaN: unknown), `robot_twist` the measured motion,
  /// `legs_in_odom` whether the legs' velocities are over the ground (else in the body frame).
  void observe(double t_estimate_s, const FusionOutput& fused,
               const std::array<double, 2>& leg_tag_z_m, const BodyTwist& robot_twist,
               bool legs_in_odom);

  /// Forgets the legs and the full-search schedule (the detectors stay).
  void reset();

  /// Full-frame searches so far (tracking), and frames whose detection was skipped.
  int full_searches() const { return planner_ ? planner_->full_searches() : 0; }
  long skipped_frames() const { return skipped_frames_; }

  /// Detector threads started besides the caller's (detector.workers - 1 from the first image
  /// frame on, 0 before it and with one worker).
  int threads() const;

 private:
  Config cfg_;
  // The workers' detectors (the whole frame; decimate 1 for the windows) and threads, created
  // on the first image frame.
  std::unique_ptr<DetectPool> pool_;
  std::optional<TrackingPlanner> planner_;
  LegTarget shape_;
  std::array<LegTarget, 2> targets_{};
  std::array<LegEstimate, 2> legs_{};
  std::array<double, 2> leg_tag_z_m_{kNan, kNan};
  double t_legs_s_ = 0.0;
  BodyTwist robot_twist_{};
  bool legs_in_odom_ = false;
  std::vector<int> frame_cameras_;
  std::vector<std::vector<TagDetection>> per_frame_;
  std::vector<DetectJob> jobs_;         // this tick's: full searches first, then windows
  std::vector<DetectJob> window_jobs_;  // collected while planning, appended to jobs_
  long skipped_frames_ = 0;
};

}  // namespace canefollow
