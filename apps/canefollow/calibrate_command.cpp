// `canefollow calibrate` (docs/calibration.md):
//   intrinsics IMAGE...   a camera's intrinsics and distortion from views of a ChArUco board,
//                         written as ROS camera_info YAML (cameras[].calibration reads it)
//   mount IMAGE           a camera's mount X_body_cam from one view of an AprilTag board lying
//                         at a known pose, printed (and written) as the config's X_body_cam map
//   board charuco|tags    the image of either board, to print
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "calibration_boards.hpp"
#include "canefollow/config/calibration_files.hpp"
#include "canefollow/config/config.hpp"
#include "canefollow/config/config_yaml.hpp"
#include "commands.hpp"

namespace canefollow {

namespace {

/// "7x5" -> {7, 5}; UsageError naming the option otherwise.
std::pair<int, int> grid(const std::string& option, const std::string& value) {
  const auto x = value.find('x');
  try {
    if (x != std::string::npos && x > 0) {
      std::size_t used_a = 0;
      std::size_t used_b = 0;
      const int a = std::stoi(value.substr(0, x), &used_a);
      const int b = std::stoi(value.substr(x + 1), &used_b);
      if (used_a == x && used_b == value.size() - x - 1) return {a, b};
    }
  } catch (const std::exception&) {
  }
  throw UsageError(fmt::format("{} '{}': allowed: COLSxROWS, e.g. 7x5", option, value));
}

cv::Mat read_grey(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw UsageError(fmt::format("{}: cannot read the image (no such file)", path));
  }
  cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (img.empty()) {
    throw UsageError(
        fmt::format("{}: cannot read the image (missing, or not an image file "
                    "OpenCV reads: PNG, JPEG, PGM, ...)",
                    path));
  }
  return img;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", path));
}

void write_png(const std::string& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception&) {
  }
  if (!ok) throw std::runtime_error(fmt::format("cannot write the image '{}'", path));
}

void add_charuco_options(CLI::App& sub, CharucoSpec& spec, std::string& squares) {
  sub.add_option("--squares", squares, "Chessboard squares, COLSxROWS")->default_val("7x5");
  sub.add_option("--square-m", spec.square_m, "Edge of a chessboard square, m")
      ->default_val(spec.square_m);
  sub.add_option("--marker-m", spec.marker_m, "Edge of an ArUco marker, m")
      ->default_val(spec.marker_m);
  sub.add_option("--dictionary", spec.dictionary,
                 "ArUco dictionary (cv::aruco::DICT_<this>): " +
                     fmt::format("{}", fmt::join(charuco_dictionaries(), ", ")))
      ->default_val(spec.dictionary);
}

void add_tag_board_options(CLI::App& sub, TagBoardSpec& spec, std::string& tags) {
  sub.add_option("--tags", tags, "Tags of the board, COLSxROWS")->default_val("3x2");
  sub.add_option("--tag-m", spec.tag_m, "Edge of a tag's black square, m")->default_val(spec.tag_m);
  sub.add_option("--spacing-m", spec.spacing_m, "Distance between neighbouring tags' centres, m")
      ->default_val(spec.spacing_m);
  sub.add_option("--first-id", spec.first_id, "Id of the tag at (col 0, row 0); row-major after")
      ->default_val(spec.first_id);
  sub.add_option("--family", spec.family, "Tag family")->default_val(spec.family);
}

std::string mount_yaml(const Pose3& X_body_cam) {
  const Vec3 t = X_body_cam.translation();
  const Vec3 rpy = rpy_deg_from_rotation(X_body_cam.linear());
  return fmt::format(
      "X_body_cam:\n  xyz_m: [{:.5f}, {:.5f}, {:.5f}]\n"
      "  rpy_deg: [{:.4f}, {:.4f}, {:.4f}]\n",
      t.x(), t.y(), t.z(), rpy.x(), rpy.y(), rpy.z());
}

}  // namespace

void add_calibrate_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "calibrate", "Camera calibration: intrinsics from ChArUco views, a mount from a tag board");
  cmd->require_subcommand(1);

  // intrinsics
  struct Intrinsics {
    CharucoSpec spec;
    std::string squares;
    std::vector<std::string> images;
    std::string name = "camera";
    std::string out;
    int min_views = 8;
  };
  auto in = std::make_shared<Intrinsics>();
  auto* intr = cmd->add_subcommand(
      "intrinsics", "fx, fy, cx, cy and distortion from views of a ChArUco board (camera_info)");
  intr->add_option("images", in->images, "Views of the board (grey or colour image files)")
      ->required();
  add_charuco_options(*intr, in->spec, in->squares);
  intr->add_option("--name", in->name, "camera_name written into the camera_info")
      ->default_val(in->name);
  intr->add_option("--min-views", in->min_views,
                   fmt::format("Fewest views showing the board (at least {})", kMinCharucoViews))
      ->default_val(in->min_views);
  intr->add_option("--out", in->out, "camera_info YAML file to write (default: standard output)");
  intr->callback([in, &exit_code] {
    std::tie(in->spec.squares_x, in->spec.squares_y) = grid("--squares", in->squares);
    check_charuco_spec(in->spec);
    if (in->min_views < kMinCharucoViews || in->min_views > 1000) {
      throw UsageError(
          fmt::format("--min-views {}: allowed: {} to 1000", in->min_views, kMinCharucoViews));
    }
    std::vector<cv::Mat> views;
    for (const auto& path : in->images) views.push_back(read_grey(path));
    IntrinsicsResult r = calibrate_charuco(in->spec, views, in->images, in->min_views);
    r.camera.name = in->name;
    for (const auto& s : r.skipped) fmt::print(stderr, "calibrate: skipped {}\n", s);
    const std::string yaml = camera_info_yaml(r.camera);
    if (in->out.empty()) {
      fmt::print("{}", yaml);
    } else {
      write_text(in->out, yaml);
    }
    fmt::print(in->out.empty() ? stderr : stdout,
               "calibrate: {} of {} views, reprojection {:.3f} px rms: fx {:.3f} fy {:.3f} cx "
               "{:.3f} cy {:.3f} px, distortion [{:.5f}, {:.5f}, {:.5f}, {:.5f}, {:.5f}]\n",
               r.views_used, views.size(), r.rms_px, r.camera.fx, r.camera.fy, r.camera.cx,
               r.camera.cy, r.camera.distortion[0], r.camera.distortion[1], r.camera.distortion[2],
               r.camera.distortion[3], r.camera.distortion[4]);
    exit_code = 0;
  });

  // mount
  struct Mount {
    TagBoardSpec spec;
    std::string tags;
    std::string image;
    std::string config_path;
    std::string camera;
    std::string camera_info;
    std::vector<double> board_pose;
    std::string out;
  };
  auto mo = std::make_shared<Mount>();
  auto* mount = cmd->add_subcommand(
      "mount", "A camera's X_body_cam from one view of a tag board at a known pose on the floor");
  mount->add_option("image", mo->image, "The camera's view of the board")->required();
  add_tag_board_options(*mount, mo->spec, mo->tags);
  mount
      ->add_option("--board-pose", mo->board_pose,
                   "X_body_board: x,y,z (m),roll,pitch,yaw (deg), R = Rz(yaw) Ry(pitch) Rx(roll)")
      ->required()
      ->expected(6)
      ->delimiter(',');
  mount->add_option("--config", mo->config_path,
                    "Robot configuration whose camera gives the intrinsics (default: built-in)");
  mount->add_option("--camera", mo->camera, "The camera: its name or index in the configuration")
      ->default_val("0");
  mount->add_option("--camera-info", mo->camera_info,
                    "Intrinsics from this camera_info file instead of the configuration");
  mount->add_option("--out", mo->out, "File to write the X_body_cam map to (YAML)");
  mount->callback([mo, &exit_code] {
    std::tie(mo->spec.cols, mo->spec.rows) = grid("--tags", mo->tags);
    check_tag_board_spec(mo->spec);
    const auto& p = mo->board_pose;
    const Pose3 X_body_board = pose_from_xyz_rpy(
        Vec3(p[0], p[1], p[2]), Vec3(deg_to_rad(p[3]), deg_to_rad(p[4]), deg_to_rad(p[5])));
    CameraConfig camera;
    if (!mo->camera_info.empty()) {
      const CameraCalibration c = read_camera_info(mo->camera_info);
      apply_intrinsics(c, camera);
      camera.name = c.camera_name;
    } else {
      const Config cfg = load_config_with_method(mo->config_path, "");
      std::string names;
      bool found = false;
      for (std::size_t i = 0; i < cfg.cameras.size(); ++i) {
        names += (names.empty() ? "" : ", ") + cfg.cameras[i].name;
        if (cfg.cameras[i].name == mo->camera || std::to_string(i) == mo->camera) {
          camera = cfg.cameras[i];
          found = true;
        }
      }
      if (!found) {
        throw UsageError(fmt::format("--camera '{}': allowed: 0 to {} or a name ({})", mo->camera,
                                     cfg.cameras.size() - 1, names));
      }
    }
    const MountResult r =
        solve_mount(mo->spec, X_body_board, camera, read_grey(mo->image), mo->image);
    const std::string yaml = mount_yaml(r.X_body_cam);
    fmt::print("# {}: {} tags, reprojection {:.3f} px rms\n{}", camera.name, r.tags_used, r.rms_px,
               yaml);
    if (!mo->out.empty()) write_text(mo->out, yaml);
    exit_code = 0;
  });

  // board
  struct Board {
    std::string kind;
    CharucoSpec charuco;
    std::string squares;
    TagBoardSpec tags;
    std::string tag_grid;
    double px_per_m = 5000.0;
    std::string out;
  };
  auto bo = std::make_shared<Board>();
  auto* board = cmd->add_subcommand("board", "The image of a ChArUco or tag board, to print");
  board->add_option("kind", bo->kind, "charuco or tags")
      ->required()
      ->check(CLI::IsMember({"charuco", "tags"}));
  add_charuco_options(*board, bo->charuco, bo->squares);
  add_tag_board_options(*board, bo->tags, bo->tag_grid);
  board->add_option("--px-per-m", bo->px_per_m, "Resolution of the image, pixels per metre")
      ->default_val(bo->px_per_m)
      ->check(CLI::Range(100.0, 40000.0));
  board->add_option("--out", bo->out, "PNG file to write")->required();
  board->callback([bo, &exit_code] {
    cv::Mat img;
    if (bo->kind == "charuco") {
      std::tie(bo->charuco.squares_x, bo->charuco.squares_y) = grid("--squares", bo->squares);
      const int px = static_cast<int>(std::lround(bo->charuco.square_m * bo->px_per_m));
      img = charuco_board_image(bo->charuco, std::max(px, 10));
    } else {
      std::tie(bo->tags.cols, bo->tags.rows) = grid("--tags", bo->tag_grid);
      img = tag_board_image(bo->tags, bo->px_per_m, nullptr);
    }
    write_png(bo->out, img);
    fmt::print("calibrate: wrote {} ({}x{} px at {:g} px/m)\n", bo->out, img.cols, img.rows,
               bo->px_per_m);
    exit_code = 0;
  });
}

}  // namespace canefollow
