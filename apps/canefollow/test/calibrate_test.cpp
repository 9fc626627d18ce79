// `canefollow calibrate` on rendered boards with known truth (docs/calibration.md): ChArUco
// views of a known pinhole camera with distortion give back its intrinsics (issue 14's
// acceptance: focal length within 0.5 %), a view of a tag board lying at a known pose on the
// floor gives back the camera's mount (within 5 mm and 0.5 deg), through the solves and
// through the command line, and bad input exits 2 with one line.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>

#include "calibration_boards.hpp"
#include "camera_info_output.hpp"
#include "canefollow/config/calibration_files.hpp"
#include "canefollow/config/config_yaml.hpp"
#include "canefollow/perception/opencv_camera.hpp"
#include "commands.hpp"
#include "e2e_util.hpp"

namespace canefollow {
namespace {

/// Renders a flat printed texture lying in the plane z = 0 of frame P as camera `cam` sees
/// it: `A` maps a texture pixel [u, v, 1] to plane coordinates [x, y, 1]. Each pixel is the
/// mean of 2x2 samples (the lens's distortion applied exactly: every sample's ray is found by
/// undistorting its pixel), then a little blur and seeded sensor noise.
cv::Mat render_plane(const cv::Mat& texture, const Eigen::Matrix3d& A, const CameraConfig& cam,
                     const Pose3& X_cam_plane, unsigned seed) {
  constexpr int kS = 2;  // samples per pixel side
  const int w = cam.width * kS;
  const int h = cam.height * kS;
  // Every sample's ray depends on the camera only: computed once per camera.
  static CameraConfig cached;
  static std::vector<cv::Point2d> normalized;
  const bool same = cached.width == cam.width && cached.height == cam.height &&
                    cached.fx == cam.fx && cached.fy == cam.fy && cached.cx == cam.cx &&
                    cached.cy == cam.cy && cached.distortion == cam.distortion;
  if (!same || normalized.empty()) {
    std::vector<cv::Point2d> px;
    px.reserve(static_cast<std::size_t>(w * h));
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        // Sample (u, v)'s centre in the final image's pixel coordinates (centres at integers).
        px.emplace_back((u + 0.5) / kS - 0.5, (v + 0.5) / kS - 0.5);
      }
    }
    cv::undistortPoints(
        px, normalized, camera_matrix(cam), distortion_coeffs(cam), cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
    cached = cam;
  }
  Eigen::Matrix3d M;  // [x y 1] ~ M [X Y 1]: the plane to the normalised image
  M.col(0) = X_cam_plane.linear().col(0);
  M.col(1) = X_cam_plane.linear().col(1);
  M.col(2) = X_cam_plane.translation();
  const Eigen::Matrix3d M_inv = M.inverse();
  const Eigen::Matrix3d to_texture = A.inverse() * M_inv;
  cv::Mat map_x(h, w, CV_32F);
  cv::Mat map_y(h, w, CV_32F);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const cv::Point2d& n = normalized[static_cast<std::size_t>(v * w + u)];
      const Eigen::Vector3d q = M_inv * Eigen::Vector3d(n.x, n.y, 1.0);
      const Eigen::Vector3d t = to_texture * Eigen::Vector3d(n.x, n.y, 1.0);
      const bool in_front = q.z() > 0;  // the ray meets the plane in front of the camera
      map_x.at<float>(v, u) = in_front ? static_cast<float>(t.x() / t.z()) : -1e6f;
      map_y.at<float>(v, u) = in_front ? static_cast<float>(t.y() / t.z()) : -1e6f;
    }
  }
  cv::Mat fine;
  cv::remap(texture, fine, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(90));
  cv::Mat img;
  cv::resize(fine, img, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.6);
  cv::Mat noise(img.size(), CV_16S);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.5);  // 1.5 grey rms, as a lit indoor scene
  cv::Mat out;
  img.convertTo(out, CV_16S);
  out += noise;
  out.convertTo(out, CV_8U);
  return out;
}

Pose3 pose(const Vec3& xyz_m, const Vec3& rpy_deg) {
  return pose_from_xyz_rpy(
      xyz_m, Vec3(deg_to_rad(rpy_deg.x()), deg_to_rad(rpy_deg.y()), deg_to_rad(rpy_deg.z())));
}

/// The camera the ChArUco views are rendered with: 640x480, a wide lens with barrel
/// distortion, fx and fy a little apart, the principal point off centre.
CameraConfig true_camera() {
  CameraConfig c;
  c.name = "truth";
  c.fx = 452.0;
  c.fy = 449.0;
  c.cx = 323.5;
  c.cy = 236.0;
  c.distortion = {-0.12, 0.05, 0.0008, -0.0005, 0.0};
  return c;
}

constexpr int kPxPerSquare = 60;

/// Ten views (or the first `count`) of the 7x5 ChArUco board (4 cm squares) at 0.5-0.62 m,
/// tilted up to 35 deg.
std::vector<cv::Mat> charuco_views(const CharucoSpec& spec, const CameraConfig& cam,
                                   std::size_t count = 10) {
  const cv::Mat board = charuco_board_image(spec, kPxPerSquare);
  const double ppm = kPxPerSquare / spec.square_m;
  Eigen::Matrix3d A;  // texture px -> plane (x right, y up the page), origin at its top left
  A << 1 / ppm, 0, 0, 0, -1 / ppm, 0, 0, 0, 1;
  const Vec3 centre(0.5 * spec.squares_x * spec.square_m, -0.5 * spec.squares_y * spec.square_m, 0);
  // [tilt about x, tilt about y, roll about the view axis] deg, distance m, offset px
  const std::vector<std::array<double, 6>> views{
      {0, 0, 0, 0.50, 0, 0},        {30, 0, 5, 0.52, 0, 20},       {-30, 0, -5, 0.52, 0, -20},
      {0, 30, 10, 0.50, 40, 0},     {0, -30, -10, 0.50, -40, 0},   {25, 25, 0, 0.55, 30, 30},
      {-25, 25, 20, 0.55, 30, -30}, {25, -25, -20, 0.55, -30, 30}, {-20, -30, 0, 0.60, -50, -30},
      {35, 10, 30, 0.62, 0, 0}};
  std::vector<cv::Mat> out;
  unsigned seed = 1;
  for (const auto& v : views) {
    if (out.size() == count) break;
    // The printed face toward the camera: plane x -> camera x, plane y -> camera -y.
    const Mat3 R = rotation_from_rpy(deg_to_rad(v[0]), deg_to_rad(v[1]), deg_to_rad(v[2])) *
                   Eigen::Vector3d(1, -1, -1).asDiagonal();
    const Vec3 aim(v[4] / cam.fx * v[3], v[5] / cam.fy * v[3], v[3]);  // centre lands here
    Pose3 X_cam_plane = Pose3::Identity();
    X_cam_plane.linear() = R;
    X_cam_plane.translation() = aim - R * centre;
    out.push_back(render_plane(board, A, cam, X_cam_plane, seed++));
  }
  return out;
}

double angle_deg(const Mat3& a, const Mat3& b) {
  return rad_to_deg(Eigen::AngleAxisd(a.transpose() * b).angle());
}

TEST(CalibrateIntrinsics, RecoversARenderedCamera) {
  const CharucoSpec spec;
  const CameraConfig truth = true_camera();
  const auto views = charuco_views(spec, truth);
  const std::vector<std::string> names(views.size(), "view");
  const IntrinsicsResult r = calibrate_charuco(spec, views, names, 8);
  const double fx_err = std::abs(r.camera.fx / truth.fx - 1.0);
  const double fy_err = std::abs(r.camera.fy / truth.fy - 1.0);
  std::cout << "charuco: " << r.views_used << " views, rms " << r.rms_px << " px, fx "
            << r.camera.fx << " (" << 100 * fx_err << " %), fy " << r.camera.fy << " ("
            << 100 * fy_err << " %), cx " << r.camera.cx << ", cy " << r.camera.cy << ", k1 "
            << r.camera.distortion[0] << ", k2 " << r.camera.distortion[1] << "\n";
  EXPECT_EQ(r.views_used, 10);
  EXPECT_LT(r.rms_px, 0.5);  // corner noise of the render is a small fraction of a pixel
  EXPECT_LT(fx_err, 0.005);  // issue 14's acceptance: 0.5 %
  EXPECT_LT(fy_err, 0.005);
  EXPECT_NEAR(r.camera.cx, truth.cx, 2.0);
  EXPECT_NEAR(r.camera.cy, truth.cy, 2.0);
  EXPECT_NEAR(r.camera.distortion[0], truth.distortion[0], 0.02);
  EXPECT_EQ(r.camera.width, 640);
  EXPECT_EQ(r.camera.height, 480);
}

TEST(CalibrateIntrinsics, FewerViewsThanAskedIsBadInput) {
  const CharucoSpec spec;
  std::vector<cv::Mat> few = charuco_views(spec, true_camera(), 3);
  few.emplace_back(480, 640, CV_8UC1, cv::Scalar(128));  // a blank view: no board
  const std::vector<std::string> names{"a.png", "b.png", "c.png", "blank.png"};
  try {
    calibrate_charuco(spec, few, names, 4);
    FAIL() << "4 views with one blank passed --min-views 4";
  } catch (const UsageError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("3 of 4 images"), std::string::npos) << what;
    EXPECT_NE(what.find("blank.png: 0 markers"), std::string::npos) << what;
  }
}

/// The tag board of the mount tests lying face up on the floor `distance_m` along the camera's
/// horizontal view direction, turned so that the camera reads it upright (then by `yaw_deg`).
Pose3 board_on_floor(const TagBoardSpec& spec, const CameraConfig& cam, double distance_m,
                     double yaw_deg) {
  const Vec3 forward = cam.X_body_cam().linear().col(2);
  const double heading = std::atan2(forward.y(), forward.x());
  const Vec3 centre_body = cam.xyz_m + distance_m * Vec3(std::cos(heading), std::sin(heading), 0);
  // Board y (up the page) along the view direction: yaw = heading - 90 deg.
  Pose3 X_body_board = pose(Vec3::Zero(), Vec3(0, 0, rad_to_deg(heading) - 90.0 + yaw_deg));
  const Vec3 centre_board(0.5 * (spec.cols - 1) * spec.spacing_m,
                          0.5 * (spec.rows - 1) * spec.spacing_m, 0);
  X_body_board.translation() =
      Vec3(centre_body.x(), centre_body.y(), 0.0) - X_body_board.linear() * centre_board;
  return X_body_board;
}

cv::Mat render_tag_board(const TagBoardSpec& spec, const CameraConfig& cam,
                         const Pose3& X_body_board, unsigned seed) {
  constexpr double kPpm = 4000.0;
  Vec2 origin;
  const cv::Mat page = tag_board_image(spec, kPpm, &origin);
  Eigen::Matrix3d A;
  A << 1 / kPpm, 0, origin.x(), 0, -1 / kPpm, origin.y(), 0, 0, 1;
  return render_plane(page, A, cam, cam.X_body_cam().inverse() * X_body_board, seed);
}

TEST(CalibrateMount, RecoversTheDefaultCamerasMounts) {
  const TagBoardSpec spec;
  const Config cfg = default_config();
  // cam0 (30 deg to forward) with the board 0.6 m away, cam1 (to the side) 0.7 m away, the
  // board turned 15 deg.
  for (const auto& [i, distance_m, yaw_deg] :
       std::vector<std::tuple<std::size_t, double, double>>{{0, 0.60, 0.0}, {1, 0.70, 15.0}}) {
    const CameraConfig& cam = cfg.cameras[i];
    const Pose3 X_body_board = board_on_floor(spec, cam, distance_m, yaw_deg);
    const cv::Mat img = render_tag_board(spec, cam, X_body_board, static_cast<unsigned>(7 + i));
    const MountResult r = solve_mount(spec, X_body_board, cam, img, "floor.png");
    const double dt_mm = 1e3 * (r.X_body_cam.translation() - cam.xyz_m).norm();
    const double dr_deg = angle_deg(r.X_body_cam.linear(), cam.X_body_cam().linear());
    std::cout << cam.name << " mount: " << r.tags_used << " tags, rms " << r.rms_px
              << " px, position off by " << dt_mm << " mm, rotation by " << dr_deg << " deg\n";
    EXPECT_EQ(r.tags_used, 6);
    EXPECT_LT(dt_mm, 5.0);   // issue 14's acceptance
    EXPECT_LT(dr_deg, 0.5);  // issue 14's acceptance
  }
}

TEST(CalibrateMount, NoBoardInTheImageIsBadInput) {
  const CameraConfig cam = default_config().cameras[0];
  const cv::Mat blank(cam.height, cam.width, CV_8UC1, cv::Scalar(128));
  try {
    solve_mount(TagBoardSpec{}, Pose3::Identity(), cam, blank, "blank.png");
    FAIL() << "a blank image gave a mount";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()),
              "blank.png: 0 of the board's tags (tag36h11 0 to 5) found; allowed: at least 2");
  }
}

// A run folder's camera_info/cam<i>.yaml reads back to the configuration's cameras exactly.
TEST(CameraInfoOutput, RunFolderCameraInfosReadBackEqual) {
  const auto dir = e2e::fresh_dir("camera_info_output");
  Config cfg = default_config();
  cfg.cameras[2].fx = 330.0123456789;  // digits a fixed-precision writer would lose
  cfg.cameras[2].distortion[4] = -1.25e-7;
  {
    TrialWriter writer(dir);
    write_camera_infos(writer, cfg);
    writer.close();
  }
  for (std::size_t i = 0; i < cfg.cameras.size(); ++i) {
    const CameraConfig& cam = cfg.cameras[i];
    const CameraCalibration c =
        read_camera_info((dir / "camera_info" / ("cam" + std::to_string(i) + ".yaml")).string());
    EXPECT_EQ(c.camera_name, cam.name);
    EXPECT_EQ(c.width, cam.width);
    EXPECT_EQ(c.height, cam.height);
    EXPECT_EQ(c.fx, cam.fx);
    EXPECT_EQ(c.fy, cam.fy);
    EXPECT_EQ(c.cx, cam.cx);
    EXPECT_EQ(c.cy, cam.cy);
    EXPECT_EQ(c.distortion, cam.distortion);
  }
}

// The command line: images written as PNG, `calibrate intrinsics` writes a camera_info that
// the config reader reads back, `calibrate mount` reads it and prints the mount.
TEST(CalibrateCommand, IntrinsicsThenMountThroughTheProgram) {
  const auto dir = e2e::fresh_dir("calibrate");
  const CharucoSpec spec;
  const CameraConfig truth = true_camera();
  std::string images;
  const auto views = charuco_views(spec, truth);
  for (std::size_t i = 0; i < views.size(); ++i) {
    const std::string name = "view" + std::to_string(i) + ".png";
    ASSERT_TRUE(cv::imwrite((dir / name).string(), views[i]));
    images += " " + name;
  }
  auto r = e2e::run_canefollow("calibrate intrinsics --name front --out front.yaml" + images, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const CameraCalibration c = read_camera_info((dir / "front.yaml").string());
  EXPECT_EQ(c.camera_name, "front");
  EXPECT_LT(std::abs(c.fx / truth.fx - 1.0), 0.005);

  // The mount of a camera with the truth's intrinsics, looking forward and down.
  CameraConfig cam = truth;
  cam.xyz_m = Vec3(0.10, 0.02, 0.30);
  cam.rpy_deg = Vec3(-115.0, 0.0, -90.0);  // 25 deg below the horizon, facing +x
  e2e::write_text(dir / "truth.yaml", camera_info_yaml(cam));
  const TagBoardSpec board;
  const Pose3 X_body_board = pose(Vec3(0.45, 0.12, 0.0), Vec3(0, 0, -90));
  ASSERT_TRUE(
      cv::imwrite((dir / "floor.png").string(), render_tag_board(board, cam, X_body_board, 3)));
  r = e2e::run_canefollow(
      "calibrate mount floor.png --camera-info truth.yaml --board-pose 0.45,0.12,0,0,0,-90 "
      "--out mount.yaml",
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const YAML::Node m = YAML::LoadFile((dir / "mount.yaml").string())["X_body_cam"];
  const Vec3 xyz(m["xyz_m"][0].as<double>(), m["xyz_m"][1].as<double>(),
                 m["xyz_m"][2].as<double>());
  const Vec3 rpy(m["rpy_deg"][0].as<double>(), m["rpy_deg"][1].as<double>(),
                 m["rpy_deg"][2].as<double>());
  EXPECT_LT(1e3 * (xyz - cam.xyz_m).norm(), 5.0) << r.out;
  EXPECT_LT(angle_deg(pose(xyz, rpy).linear(), cam.X_body_cam().linear()), 0.5) << r.out;

  // Bad input: one line on stderr, exit 2.
  for (const auto& [args, expect] : std::vector<std::pair<std::string, std::string>>{
           {"calibrate intrinsics missing.png", "missing.png: cannot read the image"},
           {"calibrate intrinsics --min-views 12" + images,
            "the board is in 10 of 10 images; "
            "allowed: at least 12"},
           {"calibrate intrinsics --squares 7by5 view0.png",
            "--squares '7by5': allowed: COLSxROWS"},
           {"calibrate mount view0.png --camera-info truth.yaml --board-pose 0,0,0,0,0,0",
            "view0.png: 0 of the board's tags"},
           {"calibrate mount floor.png --camera-info nothere.yaml --board-pose 0,0,0,0,0,0",
            "cannot read"},
       }) {
    r = e2e::run_canefollow(args, dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(e2e::nonempty_lines(r.err).size(), 1u) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << args << "\n" << r.err;
  }
}

}  // namespace
}  // namespace canefollow
