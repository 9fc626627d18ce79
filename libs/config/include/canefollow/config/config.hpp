#pragma once
// The robot configuration: plain aggregates with the paper robot's values as defaults.
// Loading (config_yaml.hpp) fills and validates them; every key of spec/interfaces.md
// ("The robot configuration") exists here. Units are in the names; angles in degrees and
// times in milliseconds only where the key says so, SI everywhere else.
//
// What each field means, its unit and its allowed range are documented once, by the field's
// row in the parameter table (libs/config/src/config_params*.cpp), which generates the key
// table of docs/configuration.md. The comments here only say what a struct is, or why a
// default has its value.
#include <array>
#include <string>
#include <vector>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

/// The whole pipeline's method (spec/system.md section 5).
enum class Method { kPaper, kImproved };
/// Which side of the user the robot walks on.
enum class Side { kRight, kLeft };
/// A finer switch: `auto` follows the top-level `method` (on for improved, off for paper).
enum class Switch { kAuto, kOff, kOn };

inline bool resolve(Switch s, Method m) {
  return s == Switch::kOn || (s == Switch::kAuto && m == Method::kImproved);
}

struct CameraConfig {
  std::string name;
  std::string device;  // empty: /dev/video<the camera's index>
  int width = 640;
  int height = 480;
  double fx = 420.0;
  double fy = 420.0;
  double cx = 319.5;
  double cy = 239.5;
  std::array<double, 5> distortion{};  // OpenCV [k1, k2, p1, p2, k3]
  Vec3 xyz_m = Vec3::Zero();           // X_body_cam: translation and rotation
  Vec3 rpy_deg = Vec3::Zero();
  Pose3 X_body_cam() const {
    return pose_from_xyz_rpy(
        xyz_m, Vec3(deg_to_rad(rpy_deg.x()), deg_to_rad(rpy_deg.y()), deg_to_rad(rpy_deg.z())));
  }
};

struct TagsConfig {
  std::string family = "tag36h11";
  double size_m = 0.040;
  std::vector<int> left_ids{0, 1};  // t0, t1 (eqs. 3-4)
  std::vector<int> right_ids{2, 3};
};

/// The AprilTag 3 detector's settings (the library's names; docs/configuration.md).
struct DetectorConfig {
  // Below the library's 2: the far calf's tags are only 15-20 px wide at 0.6-0.8 m from the
  // front camera, and decimating less detects them more often for about 1.4 times the image
  // mode's time (docs/configuration.md). `canefollow detect` defaults to 1.
  double decimate = 1.5;
  double blur_sigma = 0.0;
  int threads = 1;
  bool refine_edges = true;
  double sharpening = 0.25;
  int max_hamming = 1;
  double min_decision_margin = 20.0;
  // The simulator's image-mode noise (kImageNoiseSigma, backends/sim_base/src/image_cameras.cpp).
  double sensor_noise_grey = 2.0;
  int min_white_black_diff = 0;  // 0: from sensor_noise_grey
  // The other quad-threshold parameters (apriltag qtp): the library's defaults.
  int min_cluster_pixels = 5;
  int max_nmaxima = 10;
  double critical_angle_deg = 10.0;
  double max_line_fit_mse = 10.0;
  bool deglitch = false;
  // Tracking detection (libs/perception tracking_detector.hpp): windows around the predicted
  // legs at decimate 1 instead of the whole frame; auto: on for the improved method, off for
  // the paper's (full-frame detection as published).
  Switch tracking = Switch::kAuto;
  double full_search_hz = 1.0;  // each camera's full-frame search rate while tracking, Hz
  int window_px = 160;          // a tracking window's smallest side, px
  // Threads detecting a tick's frames, each with its own detectors (runtime detect_pool.hpp);
  // 1: the loop's thread alone, as the simulator's trials run.
  int workers = 1;
};

/// One side of an image of `px` pixels after the AprilTag library's quad decimation by
/// `decimate` (libapriltag 3.3 image_u8_decimate: a factor of exactly 1.5 keeps 2 of every 3
/// pixels; any other factor above 1 is truncated to an integer k and keeps 1 + (px - 1) / k).
inline int decimated_px(int px, double decimate) {
  if (px <= 0) return 0;
  if (static_cast<float>(decimate) == 1.5f) return px / 3 * 2;
  if (!(decimate >= 2.0)) return px;  // (1, 2) truncates to 1; NaN and <= 1: no decimation
  const int k = decimate < 1e6 ? static_cast<int>(static_cast<float>(decimate)) : 1000000;
  return 1 + (px - 1) / k;
}

/// The fewest pixels on each side of the decimated image the detector is run on. The library
/// reads out of bounds on an image 2 rows high (or 0 columns wide) after decimation
/// (libapriltag 3.3, measured: 100x2 px, 5x5 at decimate 1.5, 16x16 at decimate 8 crash,
/// 1x100 and 100x3 do not), and no tag fits in fewer than 8 px: the smallest family, tag16h5,
/// is 8 cells across with its white border.
inline constexpr int kMinDecimatedImagePx = 8;

/// The smallest image side that keeps kMinDecimatedImagePx after decimation by `decimate`.
inline int min_image_px(double decimate) {
  int px = kMinDecimatedImagePx;
  while (decimated_px(px, decimate) < kMinDecimatedImagePx) ++px;
  return px;
}

struct AttachmentConfig {
  double l_t_m = 0.0225;  // eqs. 3-4, l_t
  double d_t_m = 0.050;   // eqs. 3-4, d_t
};

struct PersonConfig {
  double calf_radius_m = 0.050;  // eqs. 3-4, l_l
  // Tag height minus ankle height with the shank vertical: 0.30 - 0.039 x 1.70 m.
  double ankle_below_tag_m = 0.23;
};

struct RangeConfig {
  double min = 0.0;
  double max = 0.0;
  bool contains(double v) const { return v >= min && v <= max; }
};

/// Detection region R1 (eq. 2), a box in the body frame. Like control.target, y is given
/// for `side: right` (user on the robot's left, +y) and mirrored for `side: left`.
struct DetectionRegionConfig {
  RangeConfig x_m{-0.40, 1.20};
  RangeConfig y_m{0.10, 1.10};
  RangeConfig z_m{0.10, 0.60};
};

/// The per-leg constant-velocity Kalman filter (fusion.kalman).
struct KalmanConfig {
  double accel_noise_mps2 = 4.0;
  double yaw_accel_noise_radps2 = 25.0;
  double meas_noise_m = 0.004;
  double meas_noise_deg = 3.0;
  double gate_chi2 = 16.27;  // chi-square, 3 dof, p = 0.001
  double max_predict_s = 0.4;
  double coast_tau_s = 0.06;
  int reinit_after_gated = 6;
  // A calf at tag height moves at most about 2.5 x walking speed in its swing
  // (docs/improved-method.md, "Outliers inside the detection region").
  double max_leg_speed_mps = 4.0;
};

/// The improved method's person tracker (fusion.odom_tracker): a constant-velocity Kalman
/// filter on the point-foot position in the odom frame (wheel odometry), whose velocity gives
/// the walking direction and the feedforward.
struct TrackerConfig {
  // Values chosen by the offline sweeps on the tuning set (docs/improved-method.md).
  double accel_noise_mps2 = 0.12;
  double meas_noise_m = 0.18;
  double gate_m = 0.6;
  int reinit_after_gated = 12;
  double heading_min_speed_mps = 0.25;
  double heading_full_speed_mps = 0.5;
  double yaw_tau_s = 0.4;
  double heading_lead_s = 0.3;
  double heading_calf_band_deg = 10.0;
  double heading_calf_tau_s = 0.1;
  double feet_window_s = 0.35;
  double feet_speed_gain = 0.45;
  double plant_window_s = 0.15;
  double plant_distance_m = 0.025;
  double plant_tau_s = 0.05;
  double coast_after_s = 0.0;  // off until measured (docs/improved-method.md)
  double coast_tau_s = 0.15;
  double stand_window_s = 0.5;
  double stand_distance_m = 0.05;
  double stand_tau_s = 0.1;
  double maneuver_tau_s = 0.3;
  double maneuver_bias_m = 0.05;
  double maneuver_gain = 1.0;  // 1: off (docs/improved-method.md)
};

/// Leg state fusion and occlusion compensation (eqs. 5-10) and the improved method's
/// switches (`auto`: on for improved).
struct FusionConfig {
  double delta1_ms = 100.0;        // eq. 10, delta1
  double delta2_ms = 60.0;         // eq. 10, delta2
  double standing_width_m = 0.20;  // eq. 10, d
  Switch joint_solve = Switch::kAuto;
  Switch circular_mean = Switch::kAuto;
  Switch reject_flip = Switch::kAuto;
  Switch kalman = Switch::kAuto;
  Switch odom_tracker = Switch::kAuto;
  Switch heading_from_walking = Switch::kAuto;
  Switch track_ankles = Switch::kAuto;
  Switch legs_in_odom = Switch::kAuto;
  TrackerConfig tracker;
  bool single_leg = false;  // bench Test 2
  double max_leg_tilt_deg = 50.0;
  Switch leg_consistency = Switch::kAuto;
  // Two calves' axes at tag height are at least two calf radii (about 0.1 m) apart.
  double min_leg_separation_m = 0.07;
  // Off: in the realistic world the tags' placement errors make true tags disagree by more
  // than the outliers do (docs/improved-method.md).
  double max_tag_residual_px = 0.0;
  KalmanConfig kf;
};

/// The Butterworth low-pass on P_hc (eq. 11).
struct FilterConfig {
  int order = 2;
  double cutoff_hz = 6.0;  // the paper's 100 Hz is above Nyquist at 120 Hz
};

struct PidAxisConfig {
  double kp = 0.0;
  double ki = 0.0;
  double kd = 0.0;
  double d_cutoff_hz = 10.0;
  double i_limit = 0.0;  // output units
  double out_limit = 0.0;
};

struct TargetConfig {
  double x_m = 0.35;
  double y_m = 0.45;  // for side: right; mirrored for side: left
  double theta_deg = 0.0;
};

struct ControlConfig {
  TargetConfig target;
  // The paper gives no gains. Position PI(D) on a velocity-commanded base: the closed loop
  // is s^2 + kp s + ki, so kp = 4 /s and ki = 4 /s^2 give a critically damped pair at 2 rad/s,
  // and the integrator may carry a full walking speed (i_limit = out_limit) so the paper's
  // PID-only method has no steady error at constant speed.
  PidAxisConfig pid_x{4.0, 4.0, 0.1, 10.0, 2.0, 2.0};
  PidAxisConfig pid_y{4.0, 4.0, 0.1, 10.0, 1.5, 1.5};
  // Heading: the calf yaw the paper's method acts on swings with gait and is noisy (several
  // degrees per tag at 0.3-0.7 m), so a stiff heading loop turns the robot away from the user;
  // 1.5 /s keeps the turning command to a fraction of a rad/s.
  PidAxisConfig pid_theta{1.5, 0.5, 0.05, 10.0, 2.5, 2.5};
  Switch feedforward = Switch::kAuto;
  Switch latency_compensation = Switch::kAuto;
  Switch turn_coupling = Switch::kAuto;
  // Motor lag (about 40 ms) plus half a tick; the person tracker already predicts from
  // capture time to now.
  double latency_s = 0.045;
  Switch envelope = Switch::kAuto;  // docs/improved-method.md
  double envelope_speed_margin_mps = 0.5;
  double envelope_wz_margin_radps = 0.5;
};

struct LimitsConfig {
  double max_speed_mps = 2.0;
  double max_wz_radps = 2.5;
  double max_accel_mps2 = 4.0;
  double max_alpha_radps2 = 10.0;
  double max_jerk_mps3 = 60.0;
  double max_angular_jerk_radps3 = 150.0;
  double stop_decel_mps2 = 1.5;
};

struct SerialConfig {
  std::string port = "/dev/ttyACM0";
  int baud = 921600;
};

struct BaseConfig {
  double wheel_radius_m = 0.076;  // 152 mm Mecanum wheels
  double a_plus_b_m = 0.40;       // eq. 12
  double max_wheel_radps = 48.0;  // M3508 at 19.2:1: 482 rpm no-load at the output
  int command_timeout_ms = 100;   // WHEEL_CMD timeout_ms (protocol.md)
  SerialConfig serial;
};

struct SafetyConfig {
  double lost_timeout_s = 0.5;
  double reacquire_s = 0.5;
  double reacquire_max_gap_s = 0.1;
  double handle_force_limit_n = 120.0;
  double handle_force_release_n = 60.0;
  double link_timeout_s = 0.1;
  // Ten reconnect attempts, far beyond a USB re-enumeration or a stalled MCU (docs/link.md).
  double link_giveup_s = 2.0;
  // The catch-up cap closes a gap that opened during a stop at a walking pace.
  double resume_window_s = 3.0;
  double catchup_margin_mps = 0.5;
};

/// Camera health (runtime: the loop's CameraHealthMonitor, fusion/camera_health.hpp): a camera
/// that delivers no frames, or frames without tags while the legs another camera sees are in
/// its view, raises a health event (logged, kept apart from the safety events).
struct HealthConfig {
  // 60 frame periods at 120 Hz: far beyond a dropped frame or a late USB transfer.
  double frame_timeout_s = 0.5;
  // A working camera with a leg in view detects a tag within a few frames; occlusion by the
  // other calf or an oblique tag lasts a fraction of a step (0.3-0.6 s), so 2 s is a fault.
  double no_tags_timeout_s = 2.0;
  double leg_recent_s = 0.25;
  double max_range_m = 1.2;  // a tag farther from a camera is too small to count on
  // A tag seen more obliquely may go undetected (docs/simulation-parameters.md, image mode).
  double max_view_angle_deg = 60.0;
  double view_margin_px = 20.0;
};

struct Config {
  Method method = Method::kImproved;
  double rate_hz = 120.0;
  double camera_exposure_s = 0.003;   // a 120 Hz USB camera in daylight exposes 2-4 ms
  int camera_gain = -1;               // -1: the camera's own
  bool align_ticks_to_frames = true;  // runtime/tick_aligner.hpp
  Side side = Side::kRight;
  std::vector<CameraConfig> cameras;  // filled by default_config()
  TagsConfig tags;
  DetectorConfig detector;
  AttachmentConfig attachment;
  PersonConfig person;
  DetectionRegionConfig detection_region;
  FusionConfig fusion;
  FilterConfig filter;
  ControlConfig control;
  LimitsConfig limits;
  BaseConfig base;
  SafetyConfig safety;
  HealthConfig health;

  /// +1 for side: right (user on the robot's left), -1 for side: left: the sign of y in the
  /// following rule and the detection region.
  double side_sign() const { return side == Side::kRight ? 1.0 : -1.0; }
  /// The following rule in the body frame, with y mirrored for side: left.
  Pose2 target_body() const {
    return {control.target.x_m, side_sign() * control.target.y_m,
            side_sign() * deg_to_rad(control.target.theta_deg)};
  }
  double dt_s() const { return 1.0 / rate_hz; }
};

/// The paper's robot (paper Fig. 3): four cameras, cam0/cam3 at 30 deg to forward, cam1/cam2
/// perpendicular, at tag height; 640x480 at 120 Hz; tag36h11; two tags per calf.
Config default_config();

}  // namespace canefollow
