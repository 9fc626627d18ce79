// The rows of one camera (cameras[].*) and the `cameras` list, with the rules between the
// camera keys and the detector's decimation.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "calibration_param.hpp"
#include "canefollow/config/calibration_files.hpp"
#include "config_params.hpp"

namespace canefollow::config_detail {

namespace {

/// A principal point coordinate: inside the image, [0, size).
template <class Size>
auto inside_image(Size size, const char* size_name) {
  return Rule{"[0, " + std::string(size_name) + ")",
              [size, size_name](const CameraConfig& c, double v) -> Why {
                const int extent = size(c);
                if (v >= 0 && v < extent) return std::nullopt;
                return "must be inside the image, in [0, " + std::string(size_name) + " = " +
                       std::to_string(extent) + ")";
              },
              [size](const CameraConfig& c) -> MaybeBounds {
                return Bounds{0.0, below(static_cast<double>(size(c)))};
              }};
}
/// An image side, px: [1, hi]; as a bound also beyond the principal point `pp` (whose rule
/// reports it outside the image). The detector's decimation needs more: cameras_param().
template <class PrincipalPoint>
auto image_side(int hi, PrincipalPoint pp) {
  const std::string text = "[1, " + std::to_string(hi) + "], at least " +
                           std::to_string(kMinDecimatedImagePx) + " px after detector.decimate";
  return Rule{text,
              [hi](const CameraConfig&, int v) -> Why {
                if (v >= 1 && v <= hi) return std::nullopt;
                return "must be in [1, " + std::to_string(hi) + "] px";
              },
              [hi, pp](const CameraConfig& c) -> MaybeBounds {
                return Bounds{std::max(1.0, std::floor(pp(c)) + 1.0), static_cast<double>(hi)};
              }};
}

}  // namespace

const Table<CameraConfig>& camera_table() {
  using Owner = CameraConfig;
  static const Table<CameraConfig> table{
      CF_PARAM(name, non_empty(), "unique name of the camera, used in logs"),
      optional_param(CF_PARAM(device, any_value(),
                              "the V4L2 device of `canefollow run`: a stable path "
                              "(/dev/v4l/by-id/...-video-index0) or /dev/videoN; optional, "
                              "empty or left out: /dev/video<the camera's index>")),
      calibration_file_param(),
      CF_PARAM(width, image_side(8192, [](const CameraConfig& c) { return c.cx; }),
               "image width, px"),
      CF_PARAM(height, image_side(8192, [](const CameraConfig& c) { return c.cy; }),
               "image height, px"),
      CF_PARAM(fx, in_range(1, 100000), "focal length along x, px"),
      CF_PARAM(fy, in_range(1, 100000), "focal length along y, px"),
      CF_PARAM(cx, inside_image([](const CameraConfig& c) { return c.width; }, "width"),
               "principal point x, px"),
      CF_PARAM(cy, inside_image([](const CameraConfig& c) { return c.height; }, "height"),
               "principal point y, px"),
      CF_PARAM(distortion, each_in(-100, 100), "OpenCV distortion coefficients"),
      CF_KEY("X_body_cam.xyz_m", xyz_m, each_in(-2, 2),
             "position of the optical centre in the body frame, m"),
      CF_KEY("X_body_cam.rpy_deg", rpy_deg, each_in(-360, 360),
             "orientation [roll, pitch, yaw] of the camera frame (OpenCV: x right, y down, z "
             "forward) in the body frame, R = Rz(yaw) Ry(pitch) Rx(roll), deg"),
  };
  return table;
}

/// At most this many cameras (a scenario's camera_fail event names one of them by index).
constexpr std::size_t kMaxCameras = 16;

/// The list of cameras: a list of maps, each loaded with camera_table(); every camera in a
/// file must give every camera key.
Param<Config> cameras_param() {
  Param<Config> p;
  p.key = "cameras";
  p.type = "list of cameras";
  p.range = "1 to " + std::to_string(kMaxCameras) + ", names unique";
  p.description = "the cameras, each with the keys cameras[].* below";
  p.block = true;
  p.load = [](Config& cfg, const YAML::Node& n, const std::string& path) {
    if (!n.IsSequence()) fail(path + " must be a list of cameras, got " + node_kind(n));
    std::vector<CameraConfig> cameras;
    CalibrationFileLoader calibration_files;  // cameras[].calibration (docs/calibration.md)
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string prefix = path + "[" + std::to_string(i) + "].";
      if (!n[i].IsMap()) {
        fail(path + "[" + std::to_string(i) + "] must be a map of camera keys, got " +
             node_kind(n[i]));
      }
      CameraConfig cam;
      std::set<std::string> seen;
      load_map(camera_table(), n[i], cam, prefix, "", seen);
      calibration_files.apply(n[i], i, prefix, cam, seen);
      for (const auto& param : camera_table()) {
        if (seen.count(param.key) == 0 && !param.optional) {
          fail(prefix + param.key + " is missing (a camera in the file gives every camera key)");
        }
      }
      cameras.push_back(cam);
    }
    calibration_files.finish(cameras);
    cfg.cameras = cameras;
  };
  p.emit = [](YAML::Emitter& out, const Config& cfg) {
    out << YAML::BeginSeq;
    const std::map<std::string, std::string> notes{
        {"X_body_cam", "the mount: pose of the camera in the body frame"}};
    for (std::size_t i = 0; i < cfg.cameras.size(); ++i) {
      out << YAML::BeginMap;
      emit_map(camera_table(), out, cfg.cameras[i], notes, i == 0);  // comments once
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  };
  p.text = [](const Config& cfg) {
    std::string s = "[";
    for (const auto& cam : cfg.cameras) s += (s.size() > 1 ? ", " : "") + cam.name;
    return s + "]";
  };
  p.check = [](const Config& cfg, const std::string& path) {
    if (cfg.cameras.empty()) fail(path + " is empty: at least one camera is needed");
    if (cfg.cameras.size() > kMaxCameras) {
      fail(path + " has " + std::to_string(cfg.cameras.size()) + " cameras; allowed: 1 to " +
           std::to_string(kMaxCameras));
    }
    for (std::size_t i = 0; i < cfg.cameras.size(); ++i) {
      const std::string prefix = path + "[" + std::to_string(i) + "].";
      check_all(camera_table(), cfg.cameras[i], prefix);
      // The detector's decimated image must stay large enough (detector.decimate's own range
      // is checked by its row).
      const double decimate = cfg.detector.decimate;
      if (decimate >= 1.0 && decimate <= 8.0) {
        for (const auto& [key, px] :
             {std::pair<const char*, int>{"width", cfg.cameras[i].width},
              std::pair<const char*, int>{"height", cfg.cameras[i].height}}) {
          if (decimated_px(px, decimate) < kMinDecimatedImagePx) {
            fail(prefix + key + " = " + std::to_string(px) +
                 " is too small for detector.decimate = " + num_text(decimate) + " (" +
                 std::to_string(decimated_px(px, decimate)) + " px after decimation, at least " +
                 std::to_string(kMinDecimatedImagePx) +
                 "); allowed: >= " + std::to_string(min_image_px(decimate)) + " px");
          }
        }
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (cfg.cameras[j].name == cfg.cameras[i].name) {
          fail(prefix + "name = '" + cfg.cameras[i].name + "' is already the name of " + path +
               "[" + std::to_string(j) + "]; names must be unique");
        }
      }
    }
  };
  return p;
}

}  // namespace canefollow::config_detail
