// Readers of ROS camera_info and Kalibr camchain YAML, and the camera_info writer
// (calibration_files.hpp, docs/calibration.md).
#include "canefollow/config/calibration_files.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "canefollow/config/config_yaml.hpp"

namespace canefollow {

namespace {

std::string shortest(double v);

[[noreturn]] void fail_in(const std::string& file, const std::string& message) {
  throw ConfigError(file + ": " + message);
}

YAML::Node load_file(const std::string& path) {
  std::string text;
  try {
    text = read_input_file(path);
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  try {
    const YAML::Node root = load_single_yaml_document(text, path);
    if (!root.IsMap()) fail_in(path, "is not a map of calibration keys");
    return root;
  } catch (const YAML::Exception& e) {
    fail_in(path, std::string("cannot read the YAML: ") + e.what());
  } catch (const ConfigError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
}

std::string scalar_text(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  return n.IsSequence() ? "a list" : "a map";
}

double number(const YAML::Node& n, const std::string& file, const std::string& field) {
  if (!n.IsDefined() || n.IsNull()) fail_in(file, field + " is missing (expected a number)");
  if (!n.IsScalar()) fail_in(file, field + " = " + scalar_text(n) + " must be a number");
  const std::string& s = n.Scalar();
  const char* begin = s.data() + (s.starts_with('+') ? 1 : 0);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(begin, s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
    fail_in(file, field + " = '" + s + "' is not a finite number");
  }
  return v;
}

int positive_int(const YAML::Node& n, const std::string& file, const std::string& field) {
  const double v = number(n, file, field);
  if (v != std::floor(v) || v < 1 || v > 8192) {
    fail_in(file, field + " = " + n.Scalar() + " must be a whole number of pixels in [1, 8192]");
  }
  return static_cast<int>(v);
}

std::vector<double> numbers(const YAML::Node& n, const std::string& file, const std::string& field,
                            std::size_t count) {
  if (!n.IsDefined() || n.IsNull()) fail_in(file, field + " is missing");
  if (!n.IsSequence()) fail_in(file, field + " = " + scalar_text(n) + " must be a list");
  if (n.size() != count) {
    fail_in(file, field + " has " + std::to_string(n.size()) +
                      " elements; allowed: " + std::to_string(count));
  }
  std::vector<double> v;
  for (std::size_t i = 0; i < n.size(); ++i) {
    v.push_back(number(n[i], file, field + "[" + std::to_string(i) + "]"));
  }
  return v;
}

std::string text(const YAML::Node& n, const std::string& file, const std::string& field) {
  if (!n.IsDefined() || n.IsNull()) fail_in(file, field + " is missing");
  if (!n.IsScalar()) fail_in(file, field + " = " + scalar_text(n) + " must be a string");
  return n.Scalar();
}

/// A camera_info matrix {rows, cols, data} of the given shape; `allowed_cols` lists the
/// column counts accepted (the distortion vector: 5 or 4).
std::vector<double> ros_matrix(const YAML::Node& root, const std::string& file,
                               const std::string& field, int rows,
                               const std::vector<int>& allowed_cols) {
  const YAML::Node m = root[field];
  if (!m.IsDefined() || !m.IsMap()) {
    fail_in(file, field + " is " + (m.IsDefined() ? scalar_text(m) : std::string("missing")) +
                      "; expected a map {rows, cols, data}");
  }
  const int r = positive_int(m["rows"], file, field + ".rows");
  const int c = positive_int(m["cols"], file, field + ".cols");
  std::string shapes;
  for (int a : allowed_cols) {
    shapes += (shapes.empty() ? "" : " or ") + std::to_string(rows) + "x" + std::to_string(a);
  }
  if (r != rows || std::find(allowed_cols.begin(), allowed_cols.end(), c) == allowed_cols.end()) {
    fail_in(file,
            field + " is " + std::to_string(r) + "x" + std::to_string(c) + "; allowed: " + shapes);
  }
  return numbers(m["data"], file, field + ".data", static_cast<std::size_t>(r * c));
}

/// The pinhole model of the project has no skew and K's last row is [0, 0, 1].
void check_camera_matrix(const std::vector<double>& k, const std::string& file) {
  for (const std::size_t i : {1u, 3u, 6u, 7u}) {
    if (std::abs(k[i]) > 1e-9) {
      fail_in(file, "camera_matrix.data[" + std::to_string(i) + "] = " + shortest(k[i]) +
                        (i == 1 ? " (skew) cannot be represented; allowed: 0"
                                : "; allowed: 0 (K = [fx 0 cx; 0 fy cy; 0 0 1])"));
    }
  }
  if (std::abs(k[8] - 1.0) > 1e-9) {
    fail_in(file, "camera_matrix.data[8] = " + shortest(k[8]) + "; allowed: 1");
  }
  if (k[0] <= 0 || k[4] <= 0) {
    fail_in(file, "camera_matrix focal lengths fx = " + shortest(k[0]) +
                      ", fy = " + shortest(k[4]) + " must be positive");
  }
}

/// A Kalibr 4x4 transform [[R, t], [0 0 0 1]] with R a rotation.
Pose3 kalibr_transform(const YAML::Node& n, const std::string& file, const std::string& field) {
  if (!n.IsSequence() || n.size() != 4) {
    fail_in(file, field + " must be a 4x4 matrix (a list of 4 rows)");
  }
  Eigen::Matrix4d m;
  for (std::size_t r = 0; r < 4; ++r) {
    const auto row = numbers(n[r], file, field + "[" + std::to_string(r) + "]", 4);
    for (std::size_t c = 0; c < 4; ++c) {
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = row[c];
    }
  }
  const Mat3 R = m.topLeftCorner<3, 3>();
  const double ortho = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (ortho > 1e-6 || R.determinant() < 0 ||
      (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    fail_in(file, field + " is not a rigid transform (rotation off by " + shortest(ortho) +
                      ", det " + shortest(R.determinant()) +
                      "); allowed: [[R, t], [0, 0, 0, 1]] with R a rotation");
  }
  Pose3 X = Pose3::Identity();
  X.linear() = R;
  X.translation() = m.topRightCorner<3, 1>();
  return X;
}

std::string shortest(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("nan");
}

std::string yaml_list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + shortest(v[i]);
  return s + "]";
}

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') q += '\\';
    q += ch;
  }
  return q + "\"";
}

}  // namespace

CameraCalibration read_camera_info(const std::string& path) {
  const YAML::Node root = load_file(path);
  CameraCalibration c;
  c.width = positive_int(root["image_width"], path, "image_width");
  c.height = positive_int(root["image_height"], path, "image_height");
  if (root["camera_name"].IsDefined() && !root["camera_name"].IsNull()) {
    c.camera_name = text(root["camera_name"], path, "camera_name");
  }
  const auto k = ros_matrix(root, path, "camera_matrix", 3, {3});
  check_camera_matrix(k, path);
  c.fx = k[0];
  c.cx = k[2];
  c.fy = k[4];
  c.cy = k[5];
  const std::string model = text(root["distortion_model"], path, "distortion_model");
  if (model != "plumb_bob") {
    fail_in(path, "distortion_model = '" + model +
                      "' cannot be represented by the camera model; allowed: plumb_bob");
  }
  const auto d = ros_matrix(root, path, "distortion_coefficients", 1, {5, 4});
  std::copy(d.begin(), d.end(), c.distortion.begin());
  ros_matrix(root, path, "rectification_matrix", 3, {3});
  ros_matrix(root, path, "projection_matrix", 3, {4});
  return c;
}

bool is_kalibr_camchain(const YAML::Node& root) {
  return root.IsMap() && root["cam0"].IsDefined() && root["cam0"].IsMap();
}

CameraCalibration read_kalibr_camera(const std::string& path, int index) {
  const YAML::Node root = load_file(path);
  if (!is_kalibr_camchain(root)) fail_in(path, "has no cam0 entry: not a Kalibr camchain");
  const std::string name = "cam" + std::to_string(index);
  const YAML::Node cam = root[name];
  if (index < 0 || !cam.IsDefined() || !cam.IsMap()) {
    int n = 0;
    while (root["cam" + std::to_string(n)].IsDefined()) ++n;
    fail_in(path, "has no entry " + name + "; allowed: cam0 to cam" + std::to_string(n - 1));
  }
  CameraCalibration c;
  c.camera_name = name;
  const std::string model = text(cam["camera_model"], path, name + ".camera_model");
  if (model != "pinhole") {
    fail_in(path, name + ".camera_model = '" + model +
                      "' cannot be represented by the camera model; allowed: pinhole");
  }
  const auto in = numbers(cam["intrinsics"], path, name + ".intrinsics", 4);
  c.fx = in[0];
  c.fy = in[1];
  c.cx = in[2];
  c.cy = in[3];
  if (c.fx <= 0 || c.fy <= 0) {
    fail_in(path, name + ".intrinsics focal lengths must be positive");
  }
  numbers(cam["resolution"], path, name + ".resolution", 2);
  c.width = positive_int(cam["resolution"][0], path, name + ".resolution[0]");
  c.height = positive_int(cam["resolution"][1], path, name + ".resolution[1]");
  const std::string dist = text(cam["distortion_model"], path, name + ".distortion_model");
  if (dist == "radtan") {
    const auto d = numbers(cam["distortion_coeffs"], path, name + ".distortion_coeffs", 4);
    c.distortion = {d[0], d[1], d[2], d[3], 0.0};  // [k1, k2, r1, r2] = OpenCV k1 k2 p1 p2
  } else if (dist != "none") {
    fail_in(path, name + ".distortion_model = '" + dist +
                      "' cannot be represented by the camera model; allowed: radtan, none");
  }
  // X_cam0_camN = X_cam0_cam1 ... X_cam(N-1)_camN, each X_c(k-1)_ck = inverse(T_ck_c(k-1))
  // (Kalibr's T_A_B maps points from B to A: p_A = T_A_B p_B, the project's X_AB).
  Pose3 X_cam0_cam = Pose3::Identity();
  bool chained = true;
  for (int k = 1; k <= index && chained; ++k) {
    const YAML::Node t = root["cam" + std::to_string(k)]["T_cn_cnm1"];
    if (!t.IsDefined()) {
      chained = false;
      break;
    }
    X_cam0_cam =
        X_cam0_cam * kalibr_transform(t, path, "cam" + std::to_string(k) + ".T_cn_cnm1").inverse();
  }
  if (!chained) {
    // X_cam0_camN = T_cam0_imu inverse(T_camN_imu).
    const YAML::Node t0 = root["cam0"]["T_cam_imu"];
    const YAML::Node tn = cam["T_cam_imu"];
    if (!t0.IsDefined() || !tn.IsDefined()) {
      fail_in(path, name + " has neither a T_cn_cnm1 chain to cam0 nor T_cam_imu in cam0 and " +
                        name + "; allowed: one of them");
    }
    X_cam0_cam = kalibr_transform(t0, path, "cam0.T_cam_imu") *
                 kalibr_transform(tn, path, name + ".T_cam_imu").inverse();
  }
  c.X_cam0_cam = X_cam0_cam;
  return c;
}

std::string camera_info_yaml(const CameraConfig& camera) {
  const double fx = camera.fx, fy = camera.fy, cx = camera.cx, cy = camera.cy;
  const auto& d = camera.distortion;
  std::string s;
  s += "image_width: " + std::to_string(camera.width) + "\n";
  s += "image_height: " + std::to_string(camera.height) + "\n";
  s += "camera_name: " + quoted(camera.name) + "\n";
  s += "camera_matrix:\n  rows: 3\n  cols: 3\n  data: " +
       yaml_list({fx, 0, cx, 0, fy, cy, 0, 0, 1}) + "\n";
  s += "distortion_model: plumb_bob\n";
  s += "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: " +
       yaml_list({d[0], d[1], d[2], d[3], d[4]}) + "\n";
  s += "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: " +
       yaml_list({1, 0, 0, 0, 1, 0, 0, 0, 1}) + "\n";
  s += "projection_matrix:\n  rows: 3\n  cols: 4\n  data: " +
       yaml_list({fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0}) + "\n";
  return s;
}

Vec3 rpy_deg_from_rotation(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {rad_to_deg(std::atan2(R(2, 1), R(2, 2))), rad_to_deg(pitch),
          rad_to_deg(std::atan2(R(1, 0), R(0, 0)))};
}

void apply_intrinsics(const CameraCalibration& c, CameraConfig& camera) {
  camera.width = c.width;
  camera.height = c.height;
  camera.fx = c.fx;
  camera.fy = c.fy;
  camera.cx = c.cx;
  camera.cy = c.cy;
  camera.distortion = c.distortion;
}

}  // namespace canefollow
