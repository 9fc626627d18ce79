// `cameras[].calibration: FILE` while the configuration loads (calibration_files.hpp,
// docs/calibration.md): which file, which Kalibr entry, the keys it sets, the Kalibr mounts.
#include <array>
#include <filesystem>
#include <string>

#include "canefollow/config/calibration_files.hpp"
#include "canefollow/config/config_yaml.hpp"

namespace canefollow {

namespace fs = std::filesystem;

namespace {

thread_local fs::path t_config_folder;

[[noreturn]] void fail(const std::string& message) {
  throw ConfigError("config: " + message);
}

constexpr std::array<const char*, 2> kMountKeys{"X_body_cam.xyz_m", "X_body_cam.rpy_deg"};

/// `camN` -> N; -1 for anything else.
int kalibr_entry(const std::string& s) {
  if (s.size() < 4 || s.compare(0, 3, "cam") != 0 || s.size() > 5) return -1;
  int n = 0;
  for (std::size_t i = 3; i < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9') return -1;
    n = 10 * n + (s[i] - '0');
  }
  return n;
}

std::string same_file_key(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  return (ec ? p.lexically_normal() : c).string();
}

}  // namespace

fs::path calibration_base_folder() {
  return t_config_folder;
}

ConfigFolderScope::ConfigFolderScope(fs::path folder) : previous_(t_config_folder) {
  t_config_folder = std::move(folder);
}

ConfigFolderScope::~ConfigFolderScope() {
  t_config_folder = previous_;
}

void CalibrationFileLoader::apply(const YAML::Node& camera_map, std::size_t index,
                                  const std::string& prefix, CameraConfig& camera,
                                  std::set<std::string>& seen) {
  const YAML::Node n = camera_map["calibration"];
  if (!n.IsDefined() || n.IsNull()) return;
  const std::string key = prefix + "calibration";
  if (!n.IsScalar()) fail(key + " must be a file name (FILE or FILE#camN)");
  const std::string value = n.Scalar();
  if (value.empty()) return;

  std::string file = value;
  int entry = -1;  // the Kalibr entry named after '#'
  if (const auto hash = value.rfind('#'); hash != std::string::npos) {
    entry = kalibr_entry(value.substr(hash + 1));
    if (entry < 0) {
      fail(key + " = '" + value + "': '" + value.substr(hash + 1) +
           "' is not a Kalibr entry; allowed: FILE or FILE#camN (N = 0, 1, ...)");
    }
    file = value.substr(0, hash);
  }
  fs::path path = file;
  if (path.is_relative()) path = calibration_base_folder() / path;

  for (const char* k : kCalibrationFileKeys) {
    if (seen.count(k) != 0) {
      fail(prefix + k + " is given with " + key + " = '" + value +
           "', which sets it; allowed: one of them");
    }
  }
  bool kalibr = false;
  CameraCalibration c;
  try {
    kalibr = is_kalibr_camchain(
        load_single_yaml_document(read_input_file(path.string()), path.string()));
    if (kalibr || entry < 0) {
      c = kalibr ? read_kalibr_camera(path.string(), entry >= 0 ? entry : static_cast<int>(index))
                 : read_camera_info(path.string());
    }
  } catch (const std::exception& e) {  // unreadable file, YAML syntax, a refused field
    fail(key + " = '" + value + "': " + e.what());
  }
  if (!kalibr && entry >= 0) {
    fail(key + " = '" + value + "': " + path.string() +
         " is a camera_info file, which has no Kalibr entry; allowed: " + file);
  }
  apply_intrinsics(c, camera);
  for (const char* k : kCalibrationFileKeys) seen.insert(k);
  if (!kalibr) return;

  ChainCamera chain;
  chain.index = index;
  chain.key = key;
  chain.value = value;
  chain.file = same_file_key(path);
  chain.kalibr_index = entry >= 0 ? entry : static_cast<int>(index);
  chain.X_cam0_cam = *c.X_cam0_cam;
  for (const auto& other : chain_) {
    if (other.file == chain.file && other.kalibr_index == chain.kalibr_index) {
      fail(key + " = '" + value + "' is the Kalibr entry of " + other.key + " = '" + other.value +
           "' too; allowed: each entry once");
    }
  }
  if (chain.kalibr_index > 0) {
    // Its mount is X_body_cam0 X_cam0_camN (finish()).
    for (const char* k : kMountKeys) {
      if (seen.count(k) != 0) {
        fail(prefix + k + " is given with " + key + " = '" + value + "', whose mount follows " +
             "from the camera using cam0 of the same file; allowed: one of them");
      }
      seen.insert(k);
    }
  }
  chain_.push_back(chain);
}

void CalibrationFileLoader::finish(std::vector<CameraConfig>& cameras) const {
  for (const auto& cam : chain_) {
    if (cam.kalibr_index == 0) continue;
    const ChainCamera* ref = nullptr;
    for (const auto& other : chain_) {
      if (other.file == cam.file && other.kalibr_index == 0) ref = &other;
    }
    if (ref == nullptr) {
      fail(cam.key + " = '" + cam.value + "' takes its mount from the chain's cam0, and no " +
           "camera uses cam0 of that file; allowed: add it (its X_body_cam is X_body_cam0), " +
           "or a camera_info file with the camera's own X_body_cam");
    }
    const Pose3 X_body_cam = cameras[ref->index].X_body_cam() * cam.X_cam0_cam;
    cameras[cam.index].xyz_m = X_body_cam.translation();
    cameras[cam.index].rpy_deg = rpy_deg_from_rotation(X_body_cam.linear());
  }
}

}  // namespace canefollow
