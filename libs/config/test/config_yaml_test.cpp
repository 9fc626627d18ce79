// The robot configuration file: round trip, partial overrides, and one test per kind of bad
// input, each matching the whole one-line message (spec/interfaces.md, "The robot
// configuration"; exit status 2 comes from these messages).
#include "canefollow/config/config_yaml.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "canefollow/firmware/config.hpp"

namespace canefollow {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string error_of(const std::string& yaml) {
  try {
    config_from_yaml_string(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

std::string validate_error(const Config& cfg) {
  try {
    validate(cfg);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

std::string load_error(const std::string& path) {
  try {
    load_config(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// Compares every field of the two configurations, written out by hand (independent of the
// parameter table, so a field the table forgets fails the round trip below).
void expect_same(const Config& a, const Config& b) {
#define SAME(field) EXPECT_EQ(a.field, b.field) << #field
#define SAME_RANGE(field) \
  SAME(field.min);        \
  SAME(field.max)
#define SAME_PID(axis)    \
  SAME(axis.kp);          \
  SAME(axis.ki);          \
  SAME(axis.kd);          \
  SAME(axis.d_cutoff_hz); \
  SAME(axis.i_limit);     \
  SAME(axis.out_limit)
  SAME(method);
  SAME(rate_hz);
  SAME(side);
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    SCOPED_TRACE("camera " + std::to_string(i));
    SAME(cameras[i].name);
    SAME(cameras[i].device);
    SAME(cameras[i].width);
    SAME(cameras[i].height);
    SAME(cameras[i].fx);
    SAME(cameras[i].fy);
    SAME(cameras[i].cx);
    SAME(cameras[i].cy);
    SAME(cameras[i].distortion);
    SAME(cameras[i].xyz_m);
    SAME(cameras[i].rpy_deg);
  }
  SAME(tags.family);
  SAME(tags.size_m);
  SAME(tags.left_ids);
  SAME(tags.right_ids);
  SAME(detector.decimate);
  SAME(detector.blur_sigma);
  SAME(detector.threads);
  SAME(detector.refine_edges);
  SAME(detector.sharpening);
  SAME(detector.max_hamming);
  SAME(detector.min_decision_margin);
  SAME(detector.sensor_noise_grey);
  SAME(detector.min_white_black_diff);
  SAME(detector.min_cluster_pixels);
  SAME(detector.max_nmaxima);
  SAME(detector.critical_angle_deg);
  SAME(detector.max_line_fit_mse);
  SAME(detector.deglitch);
  SAME(attachment.l_t_m);
  SAME(attachment.d_t_m);
  SAME(person.calf_radius_m);
  SAME_RANGE(detection_region.x_m);
  SAME_RANGE(detection_region.y_m);
  SAME_RANGE(detection_region.z_m);
  SAME(fusion.delta1_ms);
  SAME(fusion.delta2_ms);
  SAME(fusion.standing_width_m);
  SAME(fusion.joint_solve);
  SAME(fusion.circular_mean);
  SAME(fusion.reject_flip);
  SAME(fusion.kalman);
  SAME(fusion.max_leg_tilt_deg);
  SAME(fusion.kf.accel_noise_mps2);
  SAME(fusion.kf.yaw_accel_noise_radps2);
  SAME(fusion.kf.meas_noise_m);
  SAME(fusion.kf.meas_noise_deg);
  SAME(fusion.kf.gate_chi2);
  SAME(fusion.kf.max_predict_s);
  SAME(fusion.kf.reinit_after_gated);
  SAME(filter.order);
  SAME(filter.cutoff_hz);
  SAME(control.target.x_m);
  SAME(control.target.y_m);
  SAME(control.target.theta_deg);
  SAME_PID(control.pid_x);
  SAME_PID(control.pid_y);
  SAME_PID(control.pid_theta);
  SAME(control.feedforward);
  SAME(control.latency_compensation);
  SAME(control.turn_coupling);
  SAME(control.latency_s);
  SAME(control.envelope);
  SAME(control.envelope_speed_margin_mps);
  SAME(control.envelope_wz_margin_radps);
  SAME(fusion.tracker.heading_lead_s);
  SAME(fusion.tracker.heading_calf_band_deg);
  SAME(fusion.tracker.heading_calf_tau_s);
  SAME(fusion.tracker.feet_window_s);
  SAME(fusion.tracker.feet_speed_gain);
  SAME(fusion.tracker.plant_window_s);
  SAME(fusion.tracker.plant_distance_m);
  SAME(fusion.tracker.plant_tau_s);
  SAME(fusion.tracker.coast_after_s);
  SAME(fusion.tracker.coast_tau_s);
  SAME(limits.max_speed_mps);
  SAME(limits.max_wz_radps);
  SAME(limits.max_accel_mps2);
  SAME(limits.max_alpha_radps2);
  SAME(limits.max_jerk_mps3);
  SAME(limits.max_angular_jerk_radps3);
  SAME(limits.stop_decel_mps2);
  SAME(base.wheel_radius_m);
  SAME(base.a_plus_b_m);
  SAME(base.max_wheel_radps);
  SAME(base.command_timeout_ms);
  SAME(base.serial.port);
  SAME(base.serial.baud);
  SAME(safety.lost_timeout_s);
  SAME(safety.reacquire_s);
  SAME(safety.reacquire_max_gap_s);
  SAME(safety.handle_force_limit_n);
  SAME(safety.handle_force_release_n);
  SAME(safety.link_timeout_s);
  SAME(safety.link_giveup_s);
  SAME(health.frame_timeout_s);
  SAME(health.no_tags_timeout_s);
  SAME(health.leg_recent_s);
  SAME(health.max_range_m);
  SAME(health.max_view_angle_deg);
  SAME(health.view_margin_px);
#undef SAME_PID
#undef SAME_RANGE
#undef SAME
}

// A valid configuration in which every field differs from the default, with values such as
// 1/3 that have no short decimal form (they test the round-trip precision).
Config odd_config() {
  Config c = default_config();
  c.method = Method::kPaper;
  c.rate_hz = 100.0 / 3.0;  // Nyquist 16.67 Hz
  c.side = Side::kLeft;
  CameraConfig cam;
  cam.name = "front left";
  cam.width = 1280;
  cam.height = 720;
  cam.fx = 1000.0 / 3.0;
  cam.fy = 1000.0 / 7.0;
  cam.cx = 1900.0 / 3.0;
  cam.cy = 2500.0 / 7.0;
  cam.distortion = {0.1 / 3.0, -0.2 / 7.0, 1e-5 / 3.0, -2e-5 / 3.0, 1e-3 / 7.0};
  cam.xyz_m = Vec3(0.1 / 3.0, -0.2 / 3.0, 0.3 / 7.0);
  cam.rpy_deg = Vec3(-90.0 + 1.0 / 3.0, 1.0 / 7.0, 45.0 / 7.0);
  CameraConfig cam_b = cam;
  cam_b.name = "rear";
  cam_b.device = "/dev/v4l/by-id/usb-cam_rear-video-index0";
  cam_b.xyz_m = Vec3(-0.1, 1e-17, 0.25);
  c.cameras = {cam, cam_b};
  c.tags.family = "tag25h9";
  c.tags.size_m = 0.05 / 3.0;
  c.tags.left_ids = {7, 5};
  c.tags.right_ids = {11, 13};
  c.detector.decimate = 1.5;
  c.detector.blur_sigma = 0.8 / 3.0;
  c.detector.threads = 2;
  c.detector.refine_edges = false;
  c.detector.sharpening = 0.1 / 3.0;
  c.detector.max_hamming = 2;
  c.detector.min_decision_margin = 100.0 / 3.0;
  c.detector.sensor_noise_grey = 2.5 / 3.0;
  c.detector.min_white_black_diff = 17;
  c.detector.min_cluster_pixels = 23;
  c.detector.max_nmaxima = 7;
  c.detector.critical_angle_deg = 20.0 / 3.0;
  c.detector.max_line_fit_mse = 40.0 / 7.0;
  c.detector.deglitch = true;
  c.attachment.l_t_m = 0.07 / 3.0;
  c.attachment.d_t_m = 0.11 / 3.0;
  c.person.calf_radius_m = 0.13 / 3.0;
  c.detection_region.x_m = {-1.0 / 3.0, 1.0 / 7.0};
  c.detection_region.y_m = {0.1 / 3.0, 2.0 / 3.0};
  c.detection_region.z_m = {0.2 / 7.0, 0.5 / 3.0};
  c.fusion.delta1_ms = 1000.0 / 7.0;
  c.fusion.delta2_ms = 500.0 / 7.0;
  c.fusion.standing_width_m = 0.7 / 3.0;
  c.fusion.joint_solve = Switch::kOn;
  c.fusion.circular_mean = Switch::kOff;
  c.fusion.reject_flip = Switch::kOn;
  c.fusion.kalman = Switch::kOff;
  c.fusion.max_leg_tilt_deg = 200.0 / 7.0;
  c.fusion.kf.accel_noise_mps2 = 10.0 / 3.0;
  c.fusion.kf.yaw_accel_noise_radps2 = 70.0 / 3.0;
  c.fusion.kf.meas_noise_m = 0.01 / 3.0;
  c.fusion.kf.meas_noise_deg = 10.0 / 7.0;
  c.fusion.kf.gate_chi2 = 11.34 / 3.0;
  c.fusion.kf.max_predict_s = 1.0 / 7.0;
  c.fusion.kf.reinit_after_gated = 3;
  c.filter.order = 5;
  c.filter.cutoff_hz = 10.0 / 7.0;
  c.control.target.x_m = 1.0 / 3.0;
  c.control.target.y_m = 1.1 / 3.0;
  c.control.target.theta_deg = -10.0 / 3.0;
  c.control.pid_x = {1.0 / 3.0, 2.0 / 3.0, 1.0 / 7.0, 5.0 / 3.0, 0.2 / 3.0, 4.0 / 3.0};
  c.control.pid_y = {2.0 / 7.0, 3.0 / 7.0, 4.0 / 7.0, 6.0 / 7.0, 0.5 / 7.0, 9.0 / 7.0};
  c.control.pid_theta = {5.0 / 3.0, 0.1 / 7.0, 0.2 / 7.0, 8.0 / 3.0, 0.4 / 7.0, 8.0 / 7.0};
  c.control.feedforward = Switch::kOff;
  c.control.latency_compensation = Switch::kOn;
  c.control.turn_coupling = Switch::kOff;
  c.control.latency_s = 0.1 / 3.0;
  c.control.envelope = Switch::kOff;
  c.control.envelope_speed_margin_mps = 1.0 / 3.0;
  c.control.envelope_wz_margin_radps = 2.0 / 7.0;
  c.fusion.tracker.heading_lead_s = 0.5 / 3.0;
  c.fusion.tracker.heading_calf_band_deg = 20.0 / 3.0;
  c.fusion.tracker.heading_calf_tau_s = 0.3 / 7.0;
  c.fusion.tracker.feet_window_s = 0.4 / 7.0;
  c.fusion.tracker.feet_speed_gain = 2.0 / 3.0;
  c.fusion.tracker.plant_window_s = 0.2 / 3.0;
  c.fusion.tracker.plant_distance_m = 0.02 / 7.0;
  c.fusion.tracker.plant_tau_s = 0.1 / 7.0;
  c.fusion.tracker.coast_after_s = 0.2 / 7.0;
  c.fusion.tracker.coast_tau_s = 0.4 / 7.0;
  c.limits.max_speed_mps = 4.0 / 3.0;
  c.limits.max_wz_radps = 5.0 / 3.0;
  c.limits.max_accel_mps2 = 7.0 / 3.0;
  c.limits.max_alpha_radps2 = 20.0 / 3.0;
  c.limits.max_jerk_mps3 = 100.0 / 7.0;
  c.limits.max_angular_jerk_radps3 = 200.0 / 7.0;
  c.limits.stop_decel_mps2 = 8.0 / 7.0;
  c.base.wheel_radius_m = 0.2 / 3.0;
  c.base.a_plus_b_m = 1.3 / 3.0;
  c.base.max_wheel_radps = 100.0 / 3.0;
  c.base.command_timeout_ms = 250;
  c.base.serial.port = "/dev/ttyUSB7";
  c.base.serial.baud = 115200;
  c.safety.lost_timeout_s = 1.0 / 3.0;
  c.safety.reacquire_s = 0.2 / 3.0;
  c.safety.reacquire_max_gap_s = 0.5 / 7.0;
  c.safety.handle_force_limit_n = 400.0 / 3.0;
  c.safety.handle_force_release_n = 100.0 / 3.0;
  c.safety.link_timeout_s = 0.1 / 7.0;
  c.safety.link_giveup_s = 10.0 / 3.0;
  c.health.frame_timeout_s = 1.0 / 7.0;
  c.health.no_tags_timeout_s = 5.0 / 3.0;
  c.health.leg_recent_s = 0.5 / 3.0;
  c.health.max_range_m = 4.0 / 3.0;
  c.health.max_view_angle_deg = 200.0 / 3.0;
  c.health.view_margin_px = 50.0 / 3.0;
  return c;
}

// One complete camera as a YAML flow map; `over` replaces the value of a key (or removes
// the key when the value is empty).
std::string camera_yaml(const std::map<std::string, std::string>& over = {}) {
  const std::vector<std::pair<std::string, std::string>> keys{
      {"name", "c"},
      {"width", "640"},
      {"height", "480"},
      {"fx", "330"},
      {"fy", "330"},
      {"cx", "319.5"},
      {"cy", "239.5"},
      {"distortion", "[0, 0, 0, 0, 0]"},
      {"X_body_cam", "{xyz_m: [0.2, 0.17, 0.3], rpy_deg: [-90, 0, -60]}"}};
  std::string s = "{";
  for (auto [key, value] : keys) {
    const auto it = over.find(key);
    if (it != over.end()) value = it->second;
    if (value.empty()) continue;
    s += (s.size() > 1 ? ", " : "") + key + ": " + value;
  }
  for (const auto& [key, value] : over) {
    const bool standard =
        std::any_of(keys.begin(), keys.end(), [&key](const auto& kv) { return kv.first == key; });
    if (!standard) s += ", " + key + ": " + value;
  }
  return s + "}";
}

std::string one_camera(const std::map<std::string, std::string>& over = {}) {
  return "cameras:\n  - " + camera_yaml(over) + "\n";
}

// ----------------------------------------------------------------------------------------
// Defaults, round trip, overrides

TEST(ConfigDefaults, ValidateAndMatchTheSpec) {
  const Config c = default_config();
  EXPECT_EQ(validate_error(c), "no error");
  // spec/interfaces.md and system.md: 120 Hz, improved by default, robot on the user's right,
  // following rule [0.35 m, 0.45 m, 0 deg], four cameras, tag36h11, t0, t1 left, t2, t3 right.
  EXPECT_EQ(c.rate_hz, 120.0);
  EXPECT_EQ(c.method, Method::kImproved);
  EXPECT_EQ(c.side, Side::kRight);
  EXPECT_EQ(c.control.target.x_m, 0.35);
  EXPECT_EQ(c.control.target.y_m, 0.45);
  EXPECT_EQ(c.cameras.size(), 4u);
  EXPECT_EQ(c.tags.family, "tag36h11");
  EXPECT_EQ(c.tags.left_ids, (std::vector<int>{0, 1}));
  EXPECT_EQ(c.tags.right_ids, (std::vector<int>{2, 3}));
}

TEST(ConfigYaml, EmittedDefaultsLoadBackIdentical) {
  const Config defaults = default_config();
  const std::string text = config_to_yaml(defaults);
  const Config loaded = config_from_yaml_string(text);
  expect_same(defaults, loaded);
  EXPECT_EQ(config_to_yaml(loaded), text);
}

TEST(ConfigYaml, EveryFieldSurvivesTheRoundTripBitIdentical) {
  const Config odd = odd_config();
  ASSERT_EQ(validate_error(odd), "no error");
  const std::string text = config_to_yaml(odd);
  const Config loaded = config_from_yaml_string(text);
  expect_same(odd, loaded);
  EXPECT_EQ(config_to_yaml(loaded), text);
}

TEST(ConfigYaml, EmittedFileLoadsFromDisk) {
  const Config odd = odd_config();
  const std::string path = write_temp("odd_config.yaml", config_to_yaml(odd));
  expect_same(odd, load_config(path));
}

TEST(ConfigYaml, EmitsNestedMapsWithUnitsInComments) {
  const std::string text = config_to_yaml(default_config());
  EXPECT_THAT(text, HasSubstr("\nfilter:  # the Butterworth low-pass on P_hc"));
  EXPECT_THAT(text, HasSubstr("\n  cutoff_hz: 6.0  # cutoff of the Butterworth"));
  EXPECT_THAT(text, HasSubstr("Hz (allowed: [0.1, rate_hz / 2))\n"));
  EXPECT_THAT(text, HasSubstr("\n    X_body_cam:  # the mount"));
  EXPECT_THAT(text, HasSubstr("\n      rpy_deg: [-90.0, 0.0, -60.0]"));
  EXPECT_THAT(text, HasSubstr("\n  left_ids: [0, 1]"));
  EXPECT_THAT(text, HasSubstr("\n  serial:  # the link to the microcontroller"));
}

TEST(ConfigYaml, PartialFileOverridesOnlyTheKeysItNames) {
  const Config loaded = config_from_yaml_string(
      "filter:\n  cutoff_hz: 8.5\ncontrol:\n  pid_y: {kp: 2}\n  feedforward: off\n"
      "base:\n  serial:\n    port: /dev/ttyS1\n");
  Config expected = default_config();
  expected.filter.cutoff_hz = 8.5;
  expected.control.pid_y.kp = 2.0;
  expected.control.feedforward = Switch::kOff;
  expected.base.serial.port = "/dev/ttyS1";
  expect_same(expected, loaded);
}

// cameras[].device is the one camera key a file may leave out (docs/capture.md): empty means
// /dev/video<index> to `canefollow run`.
TEST(ConfigYaml, ACameraDeviceIsOptionalAndKeptWhenGiven) {
  EXPECT_EQ(config_from_yaml_string(one_camera())->cameras[0].device, "");
  EXPECT_EQ(config_from_yaml_string(one_camera({{"device", "/dev/v4l/by-id/usb-x-video-index0"}}))
                ->cameras[0]
                .device,
            "/dev/v4l/by-id/usb-x-video-index0");
  EXPECT_EQ(default_config().cameras[2].device, "/dev/video2");
  EXPECT_EQ(error_of("camera_gain: -2"), "config: camera_gain = -2 must be in [-1, 65535]");
}

TEST(ConfigYaml, CamerasListReplacesTheDefaultList) {
  const Config loaded = config_from_yaml_string(one_camera({{"name", "solo"}, {"fx", "512.25"}}));
  ASSERT_EQ(loaded.cameras.size(), 1u);
  EXPECT_EQ(loaded.cameras[0].name, "solo");
  EXPECT_EQ(loaded.cameras[0].fx, 512.25);
  EXPECT_EQ(loaded.cameras[0].rpy_deg, Vec3(-90, 0, -60));
}

TEST(ConfigYaml, CameraInAFileMustGiveEveryKey) {
  EXPECT_EQ(error_of(one_camera({{"fy", ""}})),
            "config: cameras[0].fy is missing (a camera in the file gives every camera key)");
  EXPECT_EQ(error_of(one_camera({{"X_body_cam", "{xyz_m: [0, 0, 0.3]}"}})),
            "config: cameras[0].X_body_cam.rpy_deg is missing (a camera in the file gives "
            "every camera key)");
}

TEST(ConfigYaml, EmptyFileIsTheDefaultConfiguration) {
  // Choice: an empty document (or comments only, or an empty section) overrides nothing.
  expect_same(default_config(), config_from_yaml_string(""));
  expect_same(default_config(), config_from_yaml_string("# nothing here\n"));
  expect_same(default_config(), config_from_yaml_string("filter:\n"));
  expect_same(default_config(), load_config(write_temp("empty.yaml", "")));
}

TEST(ConfigYaml, SideLeftMirrorsTheFollowingTarget) {
  Config c = config_from_yaml_string("side: left\ncontrol: {target: {theta_deg: 10}}\n");
  ASSERT_EQ(c.side, Side::kLeft);
  // system.md section 4: y (and so the heading) mirrored for side: left; 10 deg = 0.1745 rad.
  const Pose2 left = c.target_body();
  EXPECT_DOUBLE_EQ(left.x, 0.35);
  EXPECT_DOUBLE_EQ(left.y, -0.45);
  EXPECT_NEAR(left.theta, -0.174532925, 1e-9);
  c.side = Side::kRight;
  const Pose2 right = c.target_body();
  EXPECT_DOUBLE_EQ(right.x, 0.35);
  EXPECT_DOUBLE_EQ(right.y, 0.45);
  EXPECT_NEAR(right.theta, 0.174532925, 1e-9);
}

TEST(ConfigYaml, EnumsReadTheirNames) {
  const Config c =
      config_from_yaml_string("method: paper\nfusion: {kalman: on, reject_flip: off}\n");
  EXPECT_EQ(c.method, Method::kPaper);
  EXPECT_EQ(c.fusion.kalman, Switch::kOn);
  EXPECT_EQ(c.fusion.reject_flip, Switch::kOff);
  EXPECT_EQ(c.fusion.circular_mean, Switch::kAuto);
}

// ----------------------------------------------------------------------------------------
// Bad values

TEST(ConfigErrors, CutoffAtOrAboveHalfTheRate) {
  // The paper's 100 Hz at 120 Hz (system.md section 3.7).
  EXPECT_EQ(error_of("filter: {cutoff_hz: 100}"),
            "config: filter.cutoff_hz = 100 must be below rate_hz / 2 = 60 Hz");
  EXPECT_EQ(error_of("filter: {cutoff_hz: 60}"),
            "config: filter.cutoff_hz = 60 must be below rate_hz / 2 = 60 Hz");
  EXPECT_EQ(error_of("filter: {cutoff_hz: 59.5}"), "no error");
  // The bound follows the rate: the default 6 Hz is too high for a 10 Hz loop.
  EXPECT_EQ(error_of("rate_hz: 10"),
            "config: filter.cutoff_hz = 6 must be below rate_hz / 2 = 5 Hz");
  EXPECT_EQ(error_of("control: {pid_x: {d_cutoff_hz: 75}}"),
            "config: control.pid_x.d_cutoff_hz = 75 must be below rate_hz / 2 = 60 Hz");
}

TEST(ConfigErrors, NonPositiveSizesRatesAndRadii) {
  EXPECT_EQ(error_of("rate_hz: 0"), "config: rate_hz = 0 must be in [10, 1000] Hz");
  EXPECT_EQ(error_of("tags: {size_m: 0}"), "config: tags.size_m = 0 must be in [0.005, 1]");
  EXPECT_EQ(error_of("person: {calf_radius_m: -0.01}"),
            "config: person.calf_radius_m = -0.01 must be in [0.01, 0.2]");
  EXPECT_EQ(error_of("attachment: {d_t_m: 0}"),
            "config: attachment.d_t_m = 0 must be in [0.001, 0.2]");
  EXPECT_EQ(error_of("base: {wheel_radius_m: 0}"),
            "config: base.wheel_radius_m = 0 must be in [0.01, 1]");
  EXPECT_EQ(error_of(one_camera({{"fx", "-330"}})),
            "config: cameras[0].fx = -330 must be in [1, 1e+05]");
  EXPECT_EQ(error_of(one_camera({{"fy", "0"}})), "config: cameras[0].fy = 0 must be in [1, 1e+05]");
  EXPECT_EQ(error_of(one_camera({{"width", "0"}})),
            "config: cameras[0].width = 0 must be in [1, 8192] px");
  EXPECT_EQ(error_of(one_camera({{"height", "-480"}})),
            "config: cameras[0].height = -480 must be in [1, 8192] px");
}

TEST(ConfigErrors, NotANumberIsRefused) {
  EXPECT_EQ(error_of("rate_hz: .nan"), "config: rate_hz = .nan must be finite");
  EXPECT_EQ(error_of("control: {target: {x_m: .inf}}"),
            "config: control.target.x_m = .inf must be finite");
}

TEST(ConfigErrors, TagIdsBelongToOneLegWithTwoDistinctIds) {
  EXPECT_EQ(error_of("tags: {left_ids: [0, 2]}"),
            "config: tags.left_ids = [0, 2] shares id 2 with tags.right_ids = [2, 3]; a tag "
            "is on one leg only");
  EXPECT_EQ(error_of("tags: {right_ids: [3, 3]}"),
            "config: tags.right_ids = [3, 3] lists id 3 twice");
  EXPECT_EQ(error_of("tags: {left_ids: [0]}"),
            "config: tags.left_ids = [0] must have exactly 2 ids (the leg's two tags), got 1");
  EXPECT_EQ(error_of("tags: {right_ids: [2, 3, 4]}"),
            "config: tags.right_ids = [2, 3, 4] must have exactly 2 ids (the leg's two tags), "
            "got 3");
  EXPECT_EQ(error_of("tags: {left_ids: [-1, 1]}"),
            "config: tags.left_ids = [-1, 1] must be ids >= 0");
  EXPECT_EQ(error_of("tags: {left_ids: [2, 3], right_ids: [0, 1]}"), "no error");
}

TEST(ConfigErrors, UnknownKeyAtAnyLevelNamesTheKnownOnes) {
  EXPECT_EQ(error_of("filter: {cutof_hz: 6}"),
            "config: unknown key 'filter.cutof_hz' (known: order, cutoff_hz)");
  EXPECT_EQ(error_of("rate: 120"),
            "config: unknown key 'rate' (known: method, rate_hz, camera_exposure_s, camera_gain, "
            "align_ticks_to_frames, side, cameras, tags, detector, "
            "attachment, person, detection_region, fusion, filter, control, limits, base, "
            "safety, health)");
  EXPECT_EQ(error_of("fusion: {kf: {gate: 3}}"),
            "config: unknown key 'fusion.kf.gate' (known: accel_noise_mps2, "
            "yaw_accel_noise_radps2, meas_noise_m, meas_noise_deg, gate_chi2, max_predict_s, "
            "coast_tau_s, reinit_after_gated, max_leg_speed_mps)");
  EXPECT_EQ(error_of("base: {serial: {bauds: 9600}}"),
            "config: unknown key 'base.serial.bauds' (known: port, baud)");
  EXPECT_EQ(error_of(one_camera({{"fov_deg", "90"}})),
            "config: unknown key 'cameras[0].fov_deg' (known: name, device, calibration, width, "
            "height, fx, fy, cx, cy, distortion, X_body_cam)");
  EXPECT_EQ(error_of(one_camera({{"X_body_cam", "{xyz_m: [0, 0, 0], rpy_deg: [0, 0, 0], q: 1}"}})),
            "config: unknown key 'cameras[0].X_body_cam.q' (known: xyz_m, rpy_deg)");
}

TEST(ConfigErrors, MessageStaysOneLineWhateverTheFileHolds) {
  // A quoted key with an escaped newline: the message shows it as \n.
  EXPECT_EQ(error_of("filter: {\"order\\nx\": 1}"),
            "config: unknown key 'filter.order\\nx' (known: order, cutoff_hz)");
}

TEST(ConfigErrors, DuplicateKeyIsRefused) {
  EXPECT_EQ(error_of("rate_hz: 120\nrate_hz: 100\n"),
            "config: line 2: duplicate key 'rate_hz' (a key appears once in a map)");
  EXPECT_EQ(error_of("filter: {order: 2, order: 3}"),
            "config: line 1: duplicate key 'filter.order' (a key appears once in a map)");
}

TEST(ConfigErrors, WrongTypeNamesWhatIsExpected) {
  EXPECT_EQ(error_of("filter: {cutoff_hz: fast}"),
            "config: filter.cutoff_hz = 'fast' is not a number");
  EXPECT_EQ(error_of("filter: {order: 2.5}"), "config: filter.order = '2.5' is not an integer");
  EXPECT_EQ(error_of("filter: {cutoff_hz: [6]}"),
            "config: filter.cutoff_hz must be a number, got a list");
  EXPECT_EQ(error_of("filter: {cutoff_hz: }"),
            "config: filter.cutoff_hz has no value (expected a number)");
  EXPECT_EQ(error_of("tags: {left_ids: 3}"),
            "config: tags.left_ids must be a list of integers, got '3'");
  EXPECT_EQ(error_of("tags: {left_ids: [0, one]}"),
            "config: tags.left_ids[1] = 'one' is not an integer");
  EXPECT_EQ(error_of("filter: 3"),
            "config: filter must be a map (keys: order, cutoff_hz), got '3'");
  EXPECT_EQ(error_of("detection_region: {x_m: 1.0}"),
            "config: detection_region.x_m must be a list of 2 numbers [min, max], got '1.0'");
  EXPECT_EQ(error_of("detector: {refine_edges: maybe}"),
            "config: detector.refine_edges = 'maybe' is not allowed (allowed: true, false)");
  EXPECT_EQ(error_of("base: {serial: {port: [a]}}"),
            "config: base.serial.port must be a string, got a list");
  EXPECT_EQ(error_of("cameras: {name: x}"), "config: cameras must be a list of cameras, got a map");
  EXPECT_EQ(error_of("cameras: [cam0]"),
            "config: cameras[0] must be a map of camera keys, got 'cam0'");
  EXPECT_THAT(error_of("- 1\n- 2\n"), StartsWith("config: the top level must be a map (keys: "
                                                 "method, rate_hz, camera_exposure_s, "
                                                 "camera_gain, align_ticks_to_frames, side"));
}

TEST(ConfigErrors, UnknownEnumValueListsTheAllowedOnes) {
  EXPECT_EQ(error_of("method: fast"),
            "config: method = 'fast' is not allowed (allowed: paper, improved)");
  EXPECT_EQ(error_of("side: up"), "config: side = 'up' is not allowed (allowed: right, left)");
  EXPECT_EQ(error_of("fusion: {kalman: maybe}"),
            "config: fusion.kalman = 'maybe' is not allowed (allowed: auto, on, off)");
  EXPECT_EQ(error_of("tags: {family: tag36h12}"),
            "config: tags.family = 'tag36h12' is not an AprilTag family (allowed: tag36h11, "
            "tag25h9, tag16h5, tagCircle21h7, tagCircle49h12, tagStandard41h12, "
            "tagStandard52h13, tagCustom48h12)");
}

TEST(ConfigErrors, NoCameras) {
  EXPECT_EQ(error_of("cameras: []"), "config: cameras is empty: at least one camera is needed");
}

TEST(ConfigErrors, CameraNamesAreUnique) {
  EXPECT_EQ(error_of("cameras:\n  - " + camera_yaml() + "\n  - " + camera_yaml() + "\n"),
            "config: cameras[1].name = 'c' is already the name of cameras[0]; names must be "
            "unique");
}

TEST(ConfigErrors, PrincipalPointOutsideTheImage) {
  EXPECT_EQ(error_of(one_camera({{"cx", "640"}})),
            "config: cameras[0].cx = 640 must be inside the image, in [0, width = 640)");
  EXPECT_EQ(error_of(one_camera({{"cy", "-1"}})),
            "config: cameras[0].cy = -1 must be inside the image, in [0, height = 480)");
  EXPECT_EQ(error_of(one_camera({{"cx", "639.9"}, {"cy", "0"}})), "no error");
}

TEST(ConfigErrors, DistortionOfTheWrongLength) {
  EXPECT_EQ(error_of(one_camera({{"distortion", "[0.1, 0.2, 0, 0]"}})),
            "config: cameras[0].distortion has 4 elements, expected 5 [k1, k2, p1, p2, k3]");
  EXPECT_EQ(error_of(one_camera({{"X_body_cam", "{xyz_m: [0, 0], rpy_deg: [0, 0, 0]}"}})),
            "config: cameras[0].X_body_cam.xyz_m has 2 elements, expected 3 [x, y, z]");
}

TEST(ConfigErrors, DetectionRegionMinAboveMax) {
  EXPECT_EQ(error_of("detection_region: {z_m: [0.6, 0.1]}"),
            "config: detection_region.z_m = [0.6, 0.1] must have min <= max");
}

TEST(ConfigErrors, NegativePidGains) {
  EXPECT_EQ(error_of("control: {pid_theta: {kd: -0.1}}"),
            "config: control.pid_theta.kd = -0.1 must be in [0, 10]");
  EXPECT_EQ(error_of("control: {pid_x: {kp: -3}}"),
            "config: control.pid_x.kp = -3 must be in [0, 100]");
  EXPECT_EQ(error_of("control: {pid_y: {ki: -0.5}}"),
            "config: control.pid_y.ki = -0.5 must be in [0, 100]");
  EXPECT_EQ(error_of("control: {pid_y: {out_limit: 0}}"),
            "config: control.pid_y.out_limit = 0 must be in [0.01, 10]");
}

TEST(ConfigErrors, NonPositiveLimits) {
  EXPECT_EQ(error_of("limits: {max_speed_mps: 0}"),
            "config: limits.max_speed_mps = 0 must be in [0.01, 5]");
  EXPECT_EQ(error_of("limits: {stop_decel_mps2: -1.5}"),
            "config: limits.stop_decel_mps2 = -1.5 must be >= 0.01");
}

TEST(ConfigErrors, SafetyReleaseAtOrAboveTheLimit) {
  EXPECT_EQ(error_of("safety: {handle_force_release_n: 120}"),
            "config: safety.handle_force_release_n = 120 must be below "
            "safety.handle_force_limit_n = 120 N");
  EXPECT_EQ(error_of("safety: {handle_force_limit_n: 50}"),
            "config: safety.handle_force_release_n = 60 must be below "
            "safety.handle_force_limit_n = 50 N");
}

TEST(ConfigErrors, FilterOrderOutsideOneToEight) {
  EXPECT_EQ(error_of("filter: {order: 0}"), "config: filter.order = 0 must be in [1, 8]");
  EXPECT_EQ(error_of("filter: {order: 9}"), "config: filter.order = 9 must be in [1, 8]");
  EXPECT_EQ(error_of("filter: {order: 8}"), "no error");
}

TEST(ConfigErrors, CommandTimeoutAboveTheFirmwaresCap) {
  // The firmware honours a WHEEL_CMD's timeout_ms up to firmware::kMaxCommandTimeoutMs only
  // (the wire allows 65535): a longer one is refused here, not silently shortened there.
  ASSERT_EQ(firmware::kMaxCommandTimeoutMs, 500);
  EXPECT_EQ(error_of("base: {command_timeout_ms: 501}"),
            "config: base.command_timeout_ms = 501 must be in [1, 500]");
  EXPECT_EQ(error_of("base: {command_timeout_ms: 65535}"),
            "config: base.command_timeout_ms = 65535 must be in [1, 500]");
  EXPECT_EQ(error_of("base: {command_timeout_ms: 0}"),
            "config: base.command_timeout_ms = 0 must be in [1, 500]");
  EXPECT_EQ(error_of("base: {command_timeout_ms: 500}"), "no error");
}

TEST(ConfigErrors, ValidateChecksAConfigBuiltInCode) {
  Config c = default_config();
  c.cameras[2].cx = 700.0;
  EXPECT_EQ(validate_error(c),
            "config: cameras[2].cx = 700 must be inside the image, in [0, width = 640)");
}

TEST(ConfigFile, MissingOrUnreadableFile) {
  EXPECT_EQ(load_error("/nonexistent/robot.yaml"),
            "config: cannot read '/nonexistent/robot.yaml': no such file");
  EXPECT_EQ(load_error(::testing::TempDir()),
            "config: cannot read '" + ::testing::TempDir() + "': it is a directory");
}

TEST(ConfigFile, NotYamlNamesTheLine) {
  // The second line has a second ':' where yaml-cpp flags it (line 2, column 11).
  const std::string text = "rate_hz: 120\nside: left: right\nmethod: paper\n";
  EXPECT_EQ(error_of(text), "config: line 2, column 11: not valid YAML: illegal map value");
  const std::string path = write_temp("broken.yaml", text);
  EXPECT_EQ(load_error(path),
            "config: " + path + ": line 2, column 11: not valid YAML: illegal map value");
}

TEST(ConfigFile, SeveralYamlDocumentsAreRefused) {
  EXPECT_EQ(error_of("rate_hz: 120\n---\nrate_hz: 100\n"),
            "config: the file holds 2 YAML documents (separated by ---); allowed: one");
  EXPECT_EQ(config_from_yaml_string("---\nrate_hz: 100\n")->rate_hz, 100.0);
}

// Found by fuzz/config_fuzzer.cpp: yaml-cpp 0.7's LoadAll loops for ever, allocating (about
// 250 MB/s), on a document that starts with a stray ',' (jbeder/yaml-cpp#1040); a config file
// `,` hung the program. It is a syntax error, at once: each text is parsed in a child process
// that SIGALRM kills after 2 s if it hangs (the test then fails, having used ~0.5 GB at most).
TEST(ConfigFile, StrayCommaIsASyntaxErrorNotAHang) {
  for (const char* text : {",", ",a: 1\n", "rate_hz: 120\n---\n,\n"}) {
    EXPECT_EXIT(
        {
          alarm(2);
          const std::string message = error_of(text);
          std::fputs(message.c_str(), stderr);
          std::_Exit(message.find("not valid YAML") != std::string::npos ? 0 : 1);
        },
        ::testing::ExitedWithCode(0), "config: line [0-9]+, column [0-9]+: not valid YAML")
        << text;
  }
}

TEST(ConfigFile, ErrorsFromAFileAreOneLine) {
  const std::string path = write_temp("bad_cutoff.yaml", "filter:\n  cutoff_hz: 100\n");
  const std::string message = load_error(path);
  EXPECT_EQ(message, "config: filter.cutoff_hz = 100 must be below rate_hz / 2 = 60 Hz");
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

// ----------------------------------------------------------------------------------------
// The key reference

TEST(ConfigKeys, DescribeListsEveryKeyOfTheFile) {
  const auto keys = config_keys();
  const std::string table = describe_config_keys();
  EXPECT_THAT(table, HasSubstr("| `filter.cutoff_hz` | float | 6 | [0.1, rate_hz / 2) | "));
  EXPECT_THAT(table, HasSubstr("| `cameras[].fx` | float | 330 | [1, 1e+05] | "));
  EXPECT_THAT(table,
              HasSubstr("| `method` | one of: paper, improved | improved | paper, improved"));
  // Every emitted leaf key is in the reference: count the "key: value  # comment" lines of
  // the top level and of the first camera (the other cameras repeat its keys uncommented).
  std::istringstream yaml(config_to_yaml(default_config()));
  std::string line;
  std::size_t commented_leaves = 0;
  while (std::getline(yaml, line)) {
    if (line.find(":  # ") == std::string::npos && line.find(": ") != std::string::npos &&
        line.find("  # ") != std::string::npos) {
      ++commented_leaves;
    }
  }
  // The section maps and the cameras list carry a comment after "key:"; leaves after a value.
  std::size_t leaves = 0;
  for (const auto& k : keys) leaves += (k.key == "cameras") ? 0 : 1;
  EXPECT_EQ(commented_leaves, leaves);
}

TEST(ConfigKeys, DocsEmbedTheCurrentKeyTable) {
  const std::string path = std::string(CANEFOLLOW_SOURCE_DIR) + "/docs/configuration.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const std::string begin = "<!-- keys:begin (cf_config_keys) -->\n";
  const std::string end = "<!-- keys:end -->";
  const auto b = doc.find(begin);
  const auto e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), describe_config_keys())
      << "regenerate the table with build/.../libs/config/cf_config_keys";
}

// ----------------------------------------------------------------------------------------
// Bounds: every numeric key has a physical range (issue 13: values with no sane bound were
// accepted, and some the constructors refuse later).

// Each numeric key's bounds from numeric_key_limits() are finite, validate() accepts the key
// at both, and refuses it just outside (by 1 for an int, by 1e-6 of the span for a float).
TEST(ConfigBounds, EveryNumericKeyHasAFiniteRangeAcceptedAtBothEnds) {
  const Config base = default_config();
  const auto limits = numeric_key_limits(base);
  ASSERT_GT(limits.size(), 90u);  // the table's 100-odd numeric keys
  for (const auto& k : limits) {
    SCOPED_TRACE(k.key);
    ASSERT_TRUE(std::isfinite(k.min) && std::isfinite(k.max)) << "no physical bound";
    ASSERT_LE(k.min, k.max);
    for (const double v : {k.min, k.max}) {
      Config c = base;
      k.set(c, v);
      EXPECT_EQ(validate_error(c), "no error") << "at " << v;
    }
    const double step = k.integer ? 1.0 : std::max(1e-6 * (k.max - k.min), 1e-9);
    for (const double v : {k.min - step, k.max + step}) {
      Config c = base;
      k.set(c, v);
      EXPECT_NE(validate_error(c), "no error") << "at " << v;
    }
  }
}

// The values of issue 13, each refused with one line naming the key, the value and the range.
TEST(ConfigBounds, AbsurdValuesOfTheIssueAreRefused) {
  EXPECT_EQ(error_of("limits: {max_speed_mps: 1e300}"),
            "config: limits.max_speed_mps = 1e+300 must be in [0.01, 5]");
  EXPECT_EQ(error_of(one_camera({{"fx", "1e-300"}})),
            "config: cameras[0].fx = 1e-300 must be in [1, 1e+05]");
  EXPECT_EQ(error_of("rate_hz: 1e300"), "config: rate_hz = 1e+300 must be in [10, 1000] Hz");
  EXPECT_EQ(error_of("rate_hz: 1e6"), "config: rate_hz = 1e+06 must be in [10, 1000] Hz");
  // The detector asserts [1, 8]; 300 failed at the first image frame.
  EXPECT_EQ(error_of("detector: {decimate: 300}"),
            "config: detector.decimate = 300 must be in [1, 8]");
  EXPECT_EQ(error_of("detector: {blur_sigma: -0.5}"),
            "config: detector.blur_sigma = -0.5 must be in [0, 10]");
  EXPECT_EQ(error_of("detector: {max_hamming: 3}"),
            "config: detector.max_hamming = 3 must be in [0, 2]");
  EXPECT_THAT(error_of("base: {serial: {baud: 12345}}"),
              StartsWith("config: base.serial.baud = 12345 is not a standard serial rate "
                         "(allowed: 9600, 19200, "));
  EXPECT_EQ(config_from_yaml_string("base: {serial: {baud: 115200}}")->base.serial.baud, 115200);
  // The command limiter refuses a stop harder than the acceleration cap.
  EXPECT_EQ(error_of("limits: {max_accel_mps2: 1, stop_decel_mps2: 1.5}"),
            "config: limits.stop_decel_mps2 = 1.5 must be <= limits.max_accel_mps2 = 1");
}

// The five keys the table allowed and a constructor refused (exit 1 instead of 2): the
// safety supervisor needs reacquire_s, reacquire_max_gap_s and handle_force_release_n > 0,
// the following controller latency_s in [0, 1], the leg fusion standing_width_m in [0, 1).
TEST(ConfigBounds, KeysTheConstructorsRefuseAreRefusedByTheTable) {
  EXPECT_EQ(error_of("safety: {reacquire_s: 0}"),
            "config: safety.reacquire_s = 0 must be in [0.001, 60]");
  EXPECT_EQ(error_of("safety: {reacquire_max_gap_s: 0}"),
            "config: safety.reacquire_max_gap_s = 0 must be in [0.001, 10]");
  EXPECT_EQ(error_of("safety: {handle_force_release_n: 0}"),
            "config: safety.handle_force_release_n = 0 must be >= 1 N");
  EXPECT_EQ(error_of("control: {latency_s: 2}"), "config: control.latency_s = 2 must be in [0, 1]");
  EXPECT_EQ(error_of("fusion: {standing_width_m: 1}"),
            "config: fusion.standing_width_m = 1 must be in [0, 1)");
  EXPECT_EQ(config_from_yaml_string("fusion: {standing_width_m: 0}")->fusion.standing_width_m, 0.0);
}

// An image the detector would get 2 rows high after decimation crashed libapriltag in
// `sim --sensing image` (height: 2 was accepted). The minimum is 8 px after decimation:
// 8 at decimate 1, 12 at 1.5 (12 / 3 * 2 = 8), 57 at 8 (1 + 56 / 8 = 8).
TEST(ConfigBounds, CameraTooSmallForTheDecimationIsRefused) {
  EXPECT_EQ(error_of(one_camera({{"height", "2"}, {"cy", "0.5"}})),
            "config: cameras[0].height = 2 is too small for detector.decimate = 1.5 (0 px after "
            "decimation, at least 8); allowed: >= 12 px");
  EXPECT_EQ(validate_error([] {
              Config c = default_config();
              c.detector.decimate = 8;
              c.cameras[1].width = 56;
              c.cameras[1].cx = 27.5;
              return c;
            }()),
            "config: cameras[1].width = 56 is too small for detector.decimate = 8 (7 px after "
            "decimation, at least 8); allowed: >= 57 px");
  EXPECT_EQ(min_image_px(1.0), 8);
  EXPECT_EQ(min_image_px(1.5), 12);
  EXPECT_EQ(min_image_px(8.0), 57);
  EXPECT_EQ(error_of(one_camera({{"width", "100000"}})),
            "config: cameras[0].width = 100000 must be in [1, 8192] px");
}

TEST(ConfigBounds, AtMostSixteenCameras) {
  Config c = default_config();
  while (c.cameras.size() < 17) {
    c.cameras.push_back(c.cameras[0]);
    c.cameras.back().name = "extra" + std::to_string(c.cameras.size());
  }
  EXPECT_EQ(validate_error(c), "config: cameras has 17 cameras; allowed: 1 to 16");
}

// `--config FIFO` blocked in open(); a FIFO is refused before it is opened.
TEST(ConfigFile, FifoIsRefusedWithoutBlocking) {
  const std::string path = ::testing::TempDir() + "/config_fifo.yaml";
  std::filesystem::remove(path);
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  EXPECT_EQ(load_error(path), "config: cannot read '" + path + "': not a regular file (a FIFO)");
  std::filesystem::remove(path);
}

// A 50 MB YAML took 100 s and 5 GB; a file above 1 MiB is refused before it is parsed.
TEST(ConfigFile, FileAboveOneMebibyteIsRefused) {
  const std::string comment(static_cast<std::size_t>(kMaxInputFileBytes), '#');
  const std::string big = write_temp("big.yaml", comment + "\nrate_hz: 100\n");
  EXPECT_EQ(load_error(big), "config: cannot read '" + big +
                                 "': " + std::to_string(kMaxInputFileBytes + 14) +
                                 " bytes; allowed: at most 1048576 bytes (1 MiB)");
  // Just below the limit: read and parsed.
  const std::string fits =
      write_temp("fits.yaml", std::string(static_cast<std::size_t>(kMaxInputFileBytes) - 14, '#') +
                                  "\nrate_hz: 100\n");
  EXPECT_EQ(load_config(fits)->rate_hz, 100.0);
}

// Duplicate keys are found at any depth, also inside lists (the scenario loader uses the same
// check), with the line of the second occurrence.
TEST(ConfigFile, DuplicateKeyInsideAListIsRefused) {
  EXPECT_EQ(error_of("cameras:\n  - name: a\n    name: b\n"),
            "config: line 3: duplicate key 'cameras[0].name' (a key appears once in a map)");
}

// The table's range [1, 16]: 16 threads are more than any robot's cores this runs on.
TEST(ConfigYaml, DetectorWorkersOutsideOneToSixteenIsRefused) {
  EXPECT_EQ(error_of("detector: {workers: 0}"), "config: detector.workers = 0 must be in [1, 16]");
  EXPECT_EQ(error_of("detector: {workers: 17}"),
            "config: detector.workers = 17 must be in [1, 16]");
  EXPECT_EQ(error_of("detector: {workers: 16}"), "no error");
  EXPECT_EQ(default_config().detector.workers, 1);
}

}  // namespace
}  // namespace canefollow
