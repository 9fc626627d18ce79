#pragma once
// Camera calibration in the field's formats (docs/calibration.md): ROS `camera_info` YAML
// (camera_calibration, camera_info_manager) and Kalibr camchain YAML, read into the
// project's camera model (pinhole, OpenCV [k1, k2, p1, p2, k3] distortion), and a camera's
// calibration written back as camera_info.
//
// `cameras[].calibration: FILE` in the configuration reads one of them; what the model cannot
// represent (equidistant / fisheye, rational_polynomial, omnidirectional cameras, skew) is
// refused with a ConfigError naming the file and the model.
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"

namespace canefollow {

/// One camera's calibration as a file gives it.
struct CameraCalibration {
  std::string camera_name;  // camera_info's camera_name; Kalibr: the entry (cam0, cam1, ...)
  int width = 0;
  int height = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  std::array<double, 5> distortion{};  // OpenCV [k1, k2, p1, p2, k3]
  // Kalibr only: the camera's pose in the chain's cam0 (X_cam0_cam; identity for cam0).
  std::optional<Pose3> X_cam0_cam;
};

/// Reads a ROS camera_info YAML file (image_width, image_height, camera_name, camera_matrix,
/// distortion_model plumb_bob with 5 (or 4) coefficients, rectification_matrix,
/// projection_matrix; each matrix {rows, cols, data}). Throws ConfigError naming the file, the
/// field, the value and what is allowed.
CameraCalibration read_camera_info(const std::string& path);

/// Reads entry `cam<index>` of a Kalibr camchain YAML file (camera_model pinhole, intrinsics
/// [fu, fv, pu, pv], distortion_model radtan [k1, k2, r1, r2] or none, resolution [w, h]) with
/// its pose in cam0 from the T_cn_cnm1 chain (or, when an entry lacks it, from T_cam_imu of
/// cam0 and of this camera). Throws ConfigError as read_camera_info.
CameraCalibration read_kalibr_camera(const std::string& path, int index);

/// Sets the camera's image size, intrinsics and distortion from a calibration (its mount and
/// name untouched).
void apply_intrinsics(const CameraCalibration& c, CameraConfig& camera);

/// Whether a parsed YAML file is a Kalibr camchain (a top-level `cam0` map) rather than a
/// camera_info.
bool is_kalibr_camchain(const YAML::Node& root);

/// The camera's intrinsics and distortion as ROS camera_info YAML (plumb_bob, the identity
/// rectification, projection [K | 0]); read_camera_info() reads it back to the same numbers.
std::string camera_info_yaml(const CameraConfig& camera);

/// Roll, pitch, yaw (deg) of R = Rz(yaw) Ry(pitch) Rx(roll), the config's X_body_cam.rpy_deg.
Vec3 rpy_deg_from_rotation(const Mat3& R);

/// The folder relative to which load_config() resolves `cameras[].calibration` paths: the
/// config file's folder while it loads (ConfigFolderScope), the current folder otherwise
/// (config_from_yaml_string).
std::filesystem::path calibration_base_folder();

/// Sets calibration_base_folder() for the scope's lifetime (on this thread).
class ConfigFolderScope {
 public:
  explicit ConfigFolderScope(std::filesystem::path folder);
  ~ConfigFolderScope();
  ConfigFolderScope(const ConfigFolderScope&) = delete;
  ConfigFolderScope& operator=(const ConfigFolderScope&) = delete;

 private:
  std::filesystem::path previous_;
};

/// The keys `cameras[].calibration` sets in a camera (and so the camera's map must not give).
inline constexpr std::array<const char*, 7> kCalibrationFileKeys{
    "width", "height", "fx", "fy", "cx", "cy", "distortion"};

/// The cameras loader's side of `cameras[].calibration` (config_params_cameras.cpp): after a
/// camera's own keys are loaded, apply() reads its calibration file, if it names one, into
/// the camera and adds the keys the file set to `seen` (failing when the map gives one of
/// them too); after the whole list, finish() sets the mounts of Kalibr cameras cam1.. as
/// X_body_cam0 X_cam0_camN, X_body_cam0 the mount of the camera that uses cam0 of the same
/// file. Both throw ConfigError.
class CalibrationFileLoader {
 public:
  void apply(const YAML::Node& camera_map, std::size_t index, const std::string& prefix,
             CameraConfig& camera, std::set<std::string>& seen);
  void finish(std::vector<CameraConfig>& cameras) const;

 private:
  struct ChainCamera {
    std::size_t index = 0;  // in the cameras list
    std::string key;        // "cameras[2].calibration", for messages
    std::string value;      // as written
    std::string file;       // resolved path
    int kalibr_index = 0;   // camN
    Pose3 X_cam0_cam = Pose3::Identity();
  };
  std::vector<ChainCamera> chain_;
};

}  // namespace canefollow
