// Fitting a family scenario to its trial: the robot's side, the camera layout, the walk
// mirrored for a robot on the user's left and the anchored events timed with the walking speed.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "canefollow/sim/scenario_family.hpp"

namespace canefollow::sim {

namespace {

Mat3 mirror_y() {
  return Vec3(1.0, -1.0, 1.0).asDiagonal();
}

Vec3 rpy_deg_from_rotation(const Mat3& R) {
  // R = Rz(yaw) Ry(pitch) Rx(roll).
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Vec3(rad_to_deg(roll), rad_to_deg(pitch), rad_to_deg(yaw));
}

}  // namespace

void mirror_scenario_laterally(Scenario& sc) {
  for (PathSegment& s : sc.segments) s.angle_rad = -s.angle_rad;
  for (Event& e : sc.events) e.lurch_m.y() = -e.lurch_m.y();
  sc.start.y = -sc.start.y;
  sc.start.theta = -sc.start.theta;
}

void mirror_cameras(std::vector<CameraConfig>& cameras) {
  const Mat3 D = mirror_y();
  // A camera's axes mirrored are a left-handed frame; flipping its x (image right) makes it a
  // real camera again: R' = D R diag(-1, 1, 1).
  const Mat3 flip_x = Vec3(-1.0, 1.0, 1.0).asDiagonal();
  for (CameraConfig& c : cameras) {
    const Mat3 R = c.X_body_cam().linear();
    c.rpy_deg = rpy_deg_from_rotation(D * R * flip_x);
    c.xyz_m.y() = -c.xyz_m.y();
  }
}

std::vector<CameraConfig> camera_layout(const std::vector<CameraConfig>& cameras,
                                        const std::string& layout) {
  if (cameras.empty())
    throw ScenarioError("camera layout '" + layout + "': the config has no camera");
  double z = 0.0, radius = 0.0;
  for (const CameraConfig& c : cameras) {
    z += c.xyz_m.z();
    radius += c.xyz_m.head<2>().norm();
  }
  z /= static_cast<double>(cameras.size());
  radius /= static_cast<double>(cameras.size());
  std::vector<CameraConfig> out;
  if (layout == "three") {
    // A horizontal camera looking along heading h: rpy = (-90, 0, h - 90) deg
    // (libs/config default_config.cpp).
    const double headings[] = {0.0, 60.0, -60.0};
    for (int i = 0; i < 3; ++i) {
      CameraConfig c = cameras.front();
      c.name = "cam" + std::to_string(i);
      const double h = deg_to_rad(headings[i]);
      c.xyz_m = Vec3(radius * std::cos(h), radius * std::sin(h), z);
      c.rpy_deg = Vec3(-90.0, 0.0, headings[i] - 90.0);
      out.push_back(c);
    }
  } else if (layout == "high") {
    // 0.50 m up, pitched down so the optical axis meets the old height at the user's distance
    // (|target| = hypot(0.35, 0.45) = 0.57 m): roll -90 - pitch, i.e. R = Rz(yaw) Rx(-90 - d).
    constexpr double kHighM = 0.50;
    const double down_deg = rad_to_deg(std::atan2(kHighM - z, std::hypot(0.35, 0.45)));
    for (CameraConfig c : cameras) {
      c.xyz_m.z() = kHighM;
      c.rpy_deg.x() -= down_deg;
      out.push_back(c);
    }
  } else {
    throw ScenarioError("camera layout '" + layout + "': allowed three, high");
  }
  return out;
}

void fit_family_to_trial(Scenario& sc, Config& cfg, const Subject& subject) {
  if (!sc.family.is_family) return;
  if (!sc.family.camera_layout.empty()) {
    // The tags stay where the config's cameras were (tag_height_m: their mean height).
    if (!(sc.tag_height_m > 0.0)) {
      double z = 0.0;
      for (const CameraConfig& c : cfg.cameras) z += c.xyz_m.z();
      sc.tag_height_m = cfg.cameras.empty() ? 0.30 : z / static_cast<double>(cfg.cameras.size());
    }
    cfg.cameras = camera_layout(cfg.cameras, sc.family.camera_layout);
  }
  if (sc.family.force_side_left && cfg.side != Side::kLeft) {
    cfg.side = Side::kLeft;  // the config mirrors the target and the detection region
    mirror_cameras(cfg.cameras);
  }
  if (sc.family.lateral_for_side_right && cfg.side == Side::kLeft) {
    mirror_scenario_laterally(sc);
    sc.family.lateral_for_side_right = false;
  }
  double v = sc.speed.mode == SpeedProfile::Mode::kConstant ? sc.speed.constant_mps
             : sc.speed.mode == SpeedProfile::Mode::kSteps
                 ? sc.speed.speed_at(0.0, 1.0)
                 : subject.speed_for_trial(sc.speed.trial);
  v = std::max(v, 0.1);
  for (const FamilyFit::Anchor& a : sc.family.anchors) {
    double t = sc.start_delay_s + kGaitStartLagS + a.path_m / v + a.after_s;
    // A stop anchored earlier on the path delays the walker by its duration: the walker
    // slows over about a step and passes the stop's point by half a step (person.cpp), which
    // the half step's ramp on restarting takes back.
    for (const FamilyFit::Anchor& b : sc.family.anchors) {
      const Event& e = sc.events[b.event];
      if (e.type == EventType::kStop && b.path_m + v * b.after_s < a.path_m) t += e.duration_s;
    }
    sc.events[a.event].t_s = t;
  }
  sc.family.anchors.clear();  // timed once
}

}  // namespace canefollow::sim
