#pragma once
// Camera health: per camera, whether frames arrive, and whether they yield tags while the
// geometry says a leg is in the camera's view. A camera that delivers no frame for
// health.frame_timeout_s, or delivers frames without a tag for health.no_tags_timeout_s of
// time in which a leg another camera tracks is in its field of view and range, raises a
// health event, and a "recovered" event when it works again. A leg is in a camera's view
// when one of its tags (placed on the leg by eqs. 3-4) is in the camera's field of view and
// range and faces it within health.max_view_angle_deg. A camera that never has a leg in view
// (the far side of the robot) is not unhealthy, however long it sees nothing.
//
// Health events are kept apart from the safety supervisor's events: they do not move or stop
// the robot (losing the person does that), they say why the person may not be seen.
// Pure: the time comes from the caller; no I/O, no allocation and no exceptions per tick
// (everything is sized in the constructor).
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

enum class CameraHealthKind : std::uint8_t { kNoFrames, kNoTags };
/// "no_frames", "no_tags" (summary.json's `kind`).
const char* to_string(CameraHealthKind kind) noexcept;

/// One change of a camera's health.
struct CameraHealthEvent {
  double t_s = 0.0;
  int camera = -1;
  CameraHealthKind kind = CameraHealthKind::kNoFrames;
  bool recovered = false;  // false: the fault began at t_s; true: it ended at t_s
  // Raised: the time without frames (or without tags while a leg was in view) that raised
  // it, at least the timeout. Recovered: how long the camera had been without frames (or
  // without tags) when it came back.
  double duration_s = 0.0;
};

/// One line for a log, e.g. "camera 0 (cam0): no frame for 0.50 s".
std::string describe(const CameraHealthEvent& event, const std::string& camera_name);

/// A camera's health now and its counts since start.
struct CameraHealthStatus {
  bool frames_ok = true;     // no kNoFrames fault open
  bool tags_ok = true;       // no kNoTags fault open
  bool leg_in_view = false;  // this tick: a tag of a recently detected leg faces the camera
  long frames = 0;           // frames received
  long detections = 0;       // tag detections in them (any id)
  long ticks_leg_in_view = 0;
};

/// What the monitor is told about one leg each tick.
struct LegObservation {
  // The leg frame's origin (the calf axis at tag height) in the body frame and its yaw: the
  // fusion's leg state z at the height of its tags. NaN while unknown.
  Vec3 p_body = Vec3::Constant(kNan);
  double yaw_rad = kNan;
  bool detected = false;  // this tick's detections fixed the leg
};

class CameraHealthMonitor {
 public:
  static constexpr std::size_t kMaxLegs = 2;

  /// Copies the cameras' models and names, the health settings and the tags' places on a
  /// leg (eqs. 3-4 with cfg.person and cfg.attachment). `cfg` as validate() allows it
  /// (timeouts, ranges, image sizes > 0; asserted in debug builds).
  explicit CameraHealthMonitor(const Config& cfg);

  /// One frame of `camera` this tick with `detections` tag detections (call before update();
  /// an index out of range is ignored).
  void add_frame(int camera, int detections) noexcept;

  /// Ends the tick at `t_s` with the legs' estimates (at most kMaxLegs; more are ignored).
  /// Returns this tick's events, valid until the next call.
  std::span<const CameraHealthEvent> update(double t_s,
                                            std::span<const LegObservation> legs) noexcept;

  std::span<const CameraHealthStatus> status() const { return status_; }
  std::size_t cameras() const { return cams_.size(); }
  const std::string& camera_name(int camera) const;

  /// Is `p_body` (body frame) in front of `camera`, within health.max_range_m of it, and
  /// projected (with the camera's distortion) at least health.view_margin_px inside its
  /// image? False for a non-finite point or an index out of range.
  bool in_view(int camera, const Vec3& p_body) const noexcept;

  /// Is a tag of `leg` in view of `camera` (in_view) and facing it within
  /// health.max_view_angle_deg? False for an unknown (non-finite) leg.
  bool sees_leg(int camera, const LegObservation& leg) const noexcept;

  /// describe() with this camera's name.
  std::string describe(const CameraHealthEvent& event) const {
    return canefollow::describe(event, camera_name(event.camera));
  }

 private:
  struct Camera {
    std::string name;
    Pose3 X_cam_body = Pose3::Identity();
    double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
    std::array<double, 5> distortion{};
    double width = 0.0, height = 0.0;
    double max_r2 = 0.0;  // beyond this normalised radius^2 the distortion model folds back
    Vec3 p_body_cam = Vec3::Zero();
  };
  struct Timers {
    bool frame_this_tick = false;
    int detections_this_tick = 0;
    double t_last_frame_s = 0.0;
    double t_last_tags_s = 0.0;
    double no_tags_in_view_s = 0.0;  // time with a leg in view and no tag since the last tag
    double t_last_in_view_s = 0.0;
  };

  HealthConfig cfg_;
  std::vector<Camera> cams_;
  std::vector<Timers> timers_;
  std::vector<CameraHealthStatus> status_;
  std::vector<CameraHealthEvent> events_;  // capacity 2 per camera: at most one per kind a tick
  // Each tag of a leg (slot 0, 1): its centre and outward normal in the leg frame.
  std::array<Vec3, 2> p_leg_tag_{};
  std::array<Vec3, 2> n_leg_tag_{};
  double cos_max_view_ = 0.0;
  std::array<double, kMaxLegs> t_leg_detected_s_{};
  std::array<bool, kMaxLegs> leg_ever_detected_{};
  bool started_ = false;
  double t_prev_s_ = 0.0;
};

}  // namespace canefollow
