#pragma once
// Tracking detection (docs/perception.md, "Tracking detection"): per camera, the detector
// looks only at windows around where the legs are predicted, projected through that camera,
// at full resolution; a full-frame search visits the cameras in turn at a low rate, and every
// tick while a leg is lost. A camera whose view holds no predicted leg skips its frame.
#include <array>
#include <limits>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/perception/detector.hpp"
#include "canefollow/perception/types.hpp"

namespace canefollow {

/// Where one leg's tags are expected: an upright cylinder in the body frame (the tags sit
/// around the calf at one height), and when the leg was last detected.
struct LegTarget {
  Vec3 p_body_m = Vec3::Constant(kNan);  // the calf axis at its tags' height; NaN: none
  double radius_m = 0.12;       // about the calf axis, holding every tag's corners, with margin
  double half_height_m = 0.06;  // above and below p_body_m, likewise
  double t_seen_s = -std::numeric_limits<double>::infinity();  // its newest detection
};

struct TrackingSettings {
  // Each camera's full-frame search rate while both legs are tracked, Hz (at most one camera
  // searches its whole frame per tick).
  double full_search_hz = 1.0;
  int window_px = 160;  // a window's smallest side (a window is never smaller than this)
  // A leg unseen this long is lost (the leg filter's prediction horizon): while one is, a
  // camera searches its whole frame every tick, the cameras in turn.
  double lost_after_s = 0.4;
};

/// Window origins are rounded down to a multiple of this: the library's threshold works on
/// 4x4 tiles from the image origin, so a window's tiles are the full frame's.
inline constexpr int kWindowAlignPx = 4;

/// A window per leg at most (two that overlap become one).
inline constexpr int kMaxWindowsPerCamera = 2;

/// What the detector looks at in one camera's frame this tick.
struct CameraDetectionPlan {
  bool full = false;  // the whole frame, at the configured decimation
  int n_windows = 0;  // else these windows, at decimate 1 (frame pixels); none: skip the frame
  std::array<cv::Rect, kMaxWindowsPerCamera> windows{};
};

/// Throws std::invalid_argument naming the key, the value and the allowed range.
void check_tracking_settings(const TrackingSettings& s);

/// Plans each tick's detection. Per tick it allocates only the projection's few small
/// vectors (project_to_pixels); the detector allocates its detections anyway.
class TrackingPlanner {
 public:
  /// Throws std::invalid_argument for invalid settings.
  TrackingPlanner(std::span<const CameraConfig> cameras, const TrackingSettings& settings);

  /// Plans tick `t_s` for the cameras that delivered a frame (`frame_cameras`, indices into
  /// the cameras; repeats and out-of-range indices are allowed). Of the cameras due for a full
  /// search (not searched for 1 / full_search_hz, or any when a leg is lost) the one searched
  /// longest ago gets it; every other camera gets the windows around the legs it can see.
  void begin_tick(double t_s, std::span<const LegTarget> legs, std::span<const int> frame_cameras);

  /// The plan for one frame of `camera` this tick: a second frame of the camera searched in
  /// full gets its windows (one full search per tick). An unknown camera: full.
  CameraDetectionPlan frame_plan(int camera);

  /// The windows around `legs` in `camera`'s frame (the planner's geometry alone).
  CameraDetectionPlan windows_for(int camera, std::span<const LegTarget> legs) const;

  /// Whether a leg is lost at `t_s` (unseen beyond lost_after_s, or never seen).
  bool any_lost(double t_s, std::span<const LegTarget> legs) const;

  /// Forgets the schedule (every camera due at once, as after construction).
  void reset();

  int full_searches() const { return full_searches_; }
  const TrackingSettings& settings() const { return settings_; }

 private:
  struct CameraModel {
    CameraConfig config;
    Pose3 X_cam_body = Pose3::Identity();
    // The largest undistorted radius (x/z, y/z) the image holds, with margin: beyond it the
    // lens model may fold points back into the image.
    double max_normalized_radius = 0.0;
  };
  std::vector<CameraModel> cameras_;
  TrackingSettings settings_;
  std::vector<double> t_last_full_s_;
  std::vector<CameraDetectionPlan> plans_;
  std::vector<bool> full_used_;
  int full_searches_ = 0;
};

/// Detects one frame by its plan: the whole frame with `full`, else each window with
/// `window_detector` (decimate 1), corners and centres moved back to frame pixels. Appends
/// to `out`; returns the number appended.
int detect_planned(const cv::Mat& gray8, int camera, const CameraDetectionPlan& plan,
                   Detector& full, Detector& window_detector, std::vector<TagDetection>& out);

/// The window detector's configuration: `config` at decimate 1.
DetectorConfig window_detector_config(const DetectorConfig& config);

}  // namespace canefollow
