// cameras[].calibration: ROS camera_info and Kalibr camchain files read into the camera model,
// the camera_info writer read back, the Kalibr extrinsics chain composed with cam0's mount,
// and what is refused (docs/calibration.md).
#include "canefollow/config/calibration_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "canefollow/config/config_yaml.hpp"

namespace canefollow {
namespace {

namespace fs = std::filesystem;

class CalibrationFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cf_calibration_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "calib");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  /// The message load_config() throws for the config `text`, or "" when it loads.
  std::string config_error(const std::string& text) {
    try {
      load_config(write("config.yaml", text));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

// As ROS camera_calibration writes it (the layout of its ost.yaml).
constexpr const char* kCameraInfo = R"(image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [415.2, 0, 321.7, 0, 414.8, 238.9, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.071, 0.012, 0.0004, -0.0002, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [415.2, 0, 321.7, 0, 0, 414.8, 238.9, 0, 0, 0, 1, 0]
)";

// Kalibr's camchain.yaml for two cameras: cam1 sits 0.1 m along cam0's x axis, turned 90 deg
// about cam0's y axis. T_cn_cnm1 maps cam0 points into cam1: p_c1 = T_c1_c0 p_c0, so
// T_c1_c0 = inverse(X_c0_c1) with X_c0_c1 = [Ry(90) | (0.1, 0, 0)]: rotation Ry(-90) =
// [[0, 0, -1], [0, 1, 0], [1, 0, 0]] and translation -Ry(-90) (0.1, 0, 0) = (0, 0, -0.1).
constexpr const char* kCamchain = R"(cam0:
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [-0.28, 0.07, 0.0002, 0.00002]
  distortion_model: radtan
  intrinsics: [461.6, 460.3, 366.3, 249.0]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
cam1:
  T_cn_cnm1:
  - [0.0, 0.0, -1.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [1.0, 0.0, 0.0, -0.1]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [-0.27, 0.06, 0.0001, 0.00003]
  distortion_model: radtan
  intrinsics: [460.1, 459.0, 379.1, 255.7]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
)";

std::string camera_yaml(const std::string& name, const std::string& calibration,
                        const std::string& mount) {
  return "  - name: " + name + "\n    calibration: " + calibration + "\n" + mount;
}

constexpr const char* kMount0 =
    "    X_body_cam:\n      xyz_m: [0.1, 0.05, 0.3]\n      rpy_deg: [-90, 0, -60]\n";

TEST_F(CalibrationFiles, ReadsACameraInfo) {
  const auto c = read_camera_info(write("ost.yaml", kCameraInfo));
  EXPECT_EQ(c.camera_name, "narrow_stereo");
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.fx, 415.2);
  EXPECT_EQ(c.fy, 414.8);
  EXPECT_EQ(c.cx, 321.7);
  EXPECT_EQ(c.cy, 238.9);
  EXPECT_EQ(c.distortion, (std::array<double, 5>{-0.071, 0.012, 0.0004, -0.0002, 0}));
  EXPECT_FALSE(c.X_cam0_cam.has_value());
}

TEST_F(CalibrationFiles, CameraInfoWrittenReadsBackEqual) {
  CameraConfig cam = default_config().cameras[1];
  cam.fx = 331.123456789012;  // digits a fixed-precision writer would lose
  cam.distortion = {-0.0512345678901, 0.0101, 1e-5, -3.3e-7, 0.00123};
  const auto c = read_camera_info(write("cam1.yaml", camera_info_yaml(cam)));
  EXPECT_EQ(c.camera_name, cam.name);
  EXPECT_EQ(c.width, cam.width);
  EXPECT_EQ(c.height, cam.height);
  EXPECT_EQ(c.fx, cam.fx);
  EXPECT_EQ(c.fy, cam.fy);
  EXPECT_EQ(c.cx, cam.cx);
  EXPECT_EQ(c.cy, cam.cy);
  EXPECT_EQ(c.distortion, cam.distortion);
}

TEST_F(CalibrationFiles, KalibrChainComposesWithCam0sMount) {
  write("calib/camchain.yaml", kCamchain);
  const auto c1 = read_kalibr_camera((dir_ / "calib/camchain.yaml").string(), 1);
  ASSERT_TRUE(c1.X_cam0_cam.has_value());
  // X_c0_c1 = [Ry(90) | (0.1, 0, 0)] (the file's comment).
  EXPECT_NEAR((c1.X_cam0_cam->translation() - Vec3(0.1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((c1.X_cam0_cam->linear() - rotation_from_rpy(0, deg_to_rad(90), 0)).norm(), 0, 1e-12);
  EXPECT_EQ(c1.distortion, (std::array<double, 5>{-0.27, 0.06, 0.0001, 0.00003, 0.0}));

  // A config beside calib/: paths relative to the config's folder; the first camera uses the
  // list position (cam0), the second names its entry.
  const Config cfg = load_config(
      write("config.yaml", "cameras:\n" + camera_yaml("a", "calib/camchain.yaml", kMount0) +
                               camera_yaml("b", "calib/camchain.yaml#cam1", "")));
  const CameraConfig& a = cfg.cameras[0];
  const CameraConfig& b = cfg.cameras[1];
  EXPECT_EQ(a.width, 752);
  EXPECT_EQ(a.fx, 461.6);
  EXPECT_EQ(a.cy, 249.0);
  EXPECT_EQ(b.fx, 460.1);
  EXPECT_EQ(a.xyz_m, Vec3(0.1, 0.05, 0.3));
  // X_body_b = X_body_a X_c0_c1: a's x axis in the body is R(-90, 0, -60) (1, 0, 0).
  const Pose3 expect = a.X_body_cam() * *c1.X_cam0_cam;
  EXPECT_NEAR((b.X_body_cam().translation() - expect.translation()).norm(), 0, 1e-12);
  EXPECT_NEAR((b.X_body_cam().linear() - expect.linear()).norm(), 0, 1e-12);
  const Vec3 x_a = rotation_from_rpy(deg_to_rad(-90), 0, deg_to_rad(-60)) * Vec3(1, 0, 0);
  EXPECT_NEAR((b.xyz_m - (Vec3(0.1, 0.05, 0.3) + 0.1 * x_a)).norm(), 0, 1e-12);

  // The written config carries the numbers and reads back without the file.
  fs::remove(dir_ / "calib/camchain.yaml");
  const Config again = config_from_yaml_string(config_to_yaml(cfg));
  EXPECT_EQ(again.cameras[1].fx, b.fx);
  EXPECT_NEAR((again.cameras[1].xyz_m - b.xyz_m).norm(), 0, 1e-15);
}

TEST_F(CalibrationFiles, KalibrImuChainWhenNoCameraChain) {
  // Without T_cn_cnm1: X_c0_c1 = T_c0_imu inverse(T_c1_imu). The IMU 0.2 m along cam0's z
  // (T_c0_imu: translation (0, 0, 0.2)) and 0.2 m along cam1's z, cam1's axes those of cam0
  // shifted by 0.05 m in x: T_c1_imu translation (-0.05, 0, 0.2) -> X_c0_c1 = (0.05, 0, 0).
  const std::string chain = R"(cam0:
  camera_model: pinhole
  distortion_model: none
  distortion_coeffs: []
  intrinsics: [400, 400, 320, 240]
  resolution: [640, 480]
  T_cam_imu: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.2], [0, 0, 0, 1]]
cam1:
  camera_model: pinhole
  distortion_model: none
  intrinsics: [400, 400, 320, 240]
  resolution: [640, 480]
  T_cam_imu: [[1, 0, 0, -0.05], [0, 1, 0, 0], [0, 0, 1, 0.2], [0, 0, 0, 1]]
)";
  const auto c = read_kalibr_camera(write("imu.yaml", chain), 1);
  EXPECT_NEAR((c.X_cam0_cam->translation() - Vec3(0.05, 0, 0)).norm(), 0, 1e-12);
  EXPECT_EQ(c.distortion, (std::array<double, 5>{}));
}

TEST_F(CalibrationFiles, RefusesWhatTheModelCannotRepresent) {
  std::string fisheye = kCamchain;
  fisheye.replace(fisheye.find("radtan"), 6, "equidistant");
  write("fisheye.yaml", fisheye);
  std::string rational = kCameraInfo;
  rational.replace(rational.find("plumb_bob"), 9, "rational_polynomial");
  write("rational.yaml", rational);
  std::string skew = kCameraInfo;
  skew.replace(skew.find("415.2, 0,"), 9, "415.2, 0.5,");
  write("skew.yaml", skew);
  std::string four_by_four = kCameraInfo;
  four_by_four.replace(four_by_four.find("rows: 3\n  cols: 3"), 17, "rows: 3\n  cols: 4");
  write("k34.yaml", four_by_four);
  std::string omni = kCamchain;
  omni.replace(omni.find("pinhole"), 7, "omni");
  write("omni.yaml", omni);

  const std::string head = "cameras:\n";
  EXPECT_EQ(config_error(head + camera_yaml("a", "fisheye.yaml", kMount0)),
            "config: cameras[0].calibration = 'fisheye.yaml': " + (dir_ / "fisheye.yaml").string() +
                ": cam0.distortion_model = 'equidistant' cannot be represented by the camera "
                "model; allowed: radtan, none");
  EXPECT_EQ(
      config_error(head + camera_yaml("a", "rational.yaml", kMount0)),
      "config: cameras[0].calibration = 'rational.yaml': " + (dir_ / "rational.yaml").string() +
          ": distortion_model = 'rational_polynomial' cannot be represented by the camera "
          "model; allowed: plumb_bob");
  EXPECT_NE(config_error(head + camera_yaml("a", "skew.yaml", kMount0))
                .find("camera_matrix.data[1] = 0.5 (skew) cannot be represented; allowed: 0"),
            std::string::npos);
  EXPECT_NE(config_error(head + camera_yaml("a", "k34.yaml", kMount0))
                .find("camera_matrix is 3x4; allowed: 3x3"),
            std::string::npos);
  EXPECT_NE(config_error(head + camera_yaml("a", "omni.yaml", kMount0))
                .find("cam0.camera_model = 'omni' cannot be represented"),
            std::string::npos);
}

TEST_F(CalibrationFiles, RefusesBadReferences) {
  write("ost.yaml", kCameraInfo);
  write("camchain.yaml", kCamchain);
  const std::string head = "cameras:\n";
  EXPECT_NE(config_error(head + camera_yaml("a", "nothere.yaml", kMount0))
                .find("config: cameras[0].calibration = 'nothere.yaml': cannot read"),
            std::string::npos);
  EXPECT_EQ(
      config_error(head + camera_yaml("a", "ost.yaml", kMount0 + std::string("    fx: 400\n"))),
      "config: cameras[0].fx is given with cameras[0].calibration = 'ost.yaml', which sets "
      "it; allowed: one of them");
  EXPECT_EQ(config_error(head + camera_yaml("a", "ost.yaml", "")),
            "config: cameras[0].X_body_cam.xyz_m is missing (a camera in the file gives every "
            "camera key)");
  EXPECT_NE(config_error(head + camera_yaml("a", "camchain.yaml#cam7", kMount0))
                .find("has no entry cam7; allowed: cam0 to cam1"),
            std::string::npos);
  EXPECT_NE(config_error(head + camera_yaml("a", "camchain.yaml#left", kMount0))
                .find("'left' is not a Kalibr entry; allowed: FILE or FILE#camN"),
            std::string::npos);
  EXPECT_NE(config_error(head + camera_yaml("a", "ost.yaml#cam0", kMount0))
                .find("is a camera_info file, which has no Kalibr entry"),
            std::string::npos);
  // cam1's mount follows from cam0's: both given is refused, and cam0 must be in the list.
  EXPECT_NE(config_error(head + camera_yaml("a", "camchain.yaml", kMount0) +
                         camera_yaml("b", "camchain.yaml#cam1", kMount0))
                .find("cameras[1].X_body_cam.xyz_m is given with cameras[1].calibration"),
            std::string::npos);
  EXPECT_NE(config_error(head + camera_yaml("b", "camchain.yaml#cam1", ""))
                .find("takes its mount from the chain's cam0, and no camera uses cam0"),
            std::string::npos);
  // A camera_info and the default keys side by side; an empty calibration is none.
  const Config cfg = load_config(write(
      "config.yaml", head + camera_yaml("a", "ost.yaml", kMount0) + camera_yaml("b", "''", "") +
                         "    width: 640\n    height: 480\n    fx: 400\n    fy: 400\n"
                         "    cx: 320\n    cy: 240\n    distortion: [0, 0, 0, 0, 0]\n" +
                         std::string(kMount0)));
  EXPECT_EQ(cfg.cameras[0].fx, 415.2);
  EXPECT_EQ(cfg.cameras[1].fx, 400.0);
}

}  // namespace
}  // namespace canefollow
