#include "canefollow/sim/world_deviation.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace canefollow::sim {

namespace {

// Roll, pitch, yaw (rad) of R = Rz(yaw) Ry(pitch) Rx(roll), the config's convention.
Vec3 rpy_from_rotation(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

// FNV-1a, 64 bit: a hash of the subject's name that is the same on every platform.
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace

Pose3 AttachmentDeviation::X_leg_placed() const {
  Pose3 X = Pose3::Identity();
  X.linear() = rotation_z(deg_to_rad(about_calf_deg)) *
               rotation_from_rpy(deg_to_rad(tilt_x_deg), deg_to_rad(tilt_y_deg), 0.0);
  X.translation() = Vec3(0.0, 0.0, along_calf_m);
  return X;
}

Config WorldDeviation::world_config(const Config& belief) const {
  Config w = belief;
  if (!applied) return w;
  for (std::size_t i = 0; i < w.cameras.size() && i < cameras.size(); ++i) {
    CameraConfig& c = w.cameras[i];
    const CameraDeviation& d = cameras[i];
    c.fx *= 1.0 + d.fx_rel;
    c.fy *= 1.0 + d.fy_rel;
    c.cx += d.cx_px;
    c.cy += d.cy_px;
    for (std::size_t k = 0; k < 5; ++k) c.distortion[k] += d.distortion[k];
    c.xyz_m += d.xyz_m;
    // The mount turned in the camera's own frame: R_body_cam true = R_body_cam R(delta).
    const Mat3 R = c.X_body_cam().linear() * rotation_from_rpy(deg_to_rad(d.rpy_deg.x()),
                                                               deg_to_rad(d.rpy_deg.y()),
                                                               deg_to_rad(d.rpy_deg.z()));
    const Vec3 rpy = rpy_from_rotation(R);
    c.rpy_deg = Vec3(rad_to_deg(rpy.x()), rad_to_deg(rpy.y()), rad_to_deg(rpy.z()));
  }
  w.tags.size_m *= 1.0 + tag_size_rel;
  w.base.wheel_radius_m *= 1.0 + wheel_radius_rel;
  w.base.a_plus_b_m += a_plus_b_m;
  return w;
}

std::array<Pose3, 2> WorldDeviation::X_leg_placed() const {
  if (!applied) return {Pose3::Identity(), Pose3::Identity()};
  return {attachments[0].X_leg_placed(), attachments[1].X_leg_placed()};
}

WorldDeviation draw_world_deviation(const Config& belief, std::uint64_t seed,
                                    const std::string& subject,
                                    const CalibrationErrorMagnitudes& m) {
  WorldDeviation d;
  d.applied = true;
  d.seed = seed;
  d.magnitudes = m;
  std::mt19937_64 rng(seed ^ kWorldDeviationSeedXor);
  std::normal_distribution<double> n01(0.0, 1.0);
  // The robot's, in a fixed order: the cameras (in config order), the tag print, the base.
  d.cameras.resize(belief.cameras.size());
  for (CameraDeviation& c : d.cameras) {
    c.fx_rel = m.focal_rel * n01(rng);
    c.fy_rel = m.focal_rel * n01(rng);
    c.cx_px = m.principal_point_px * n01(rng);
    c.cy_px = m.principal_point_px * n01(rng);
    for (std::size_t k = 0; k < 5; ++k) c.distortion[k] = m.distortion[k] * n01(rng);
    for (int k = 0; k < 3; ++k) c.xyz_m(k) = m.mount_translation_m * n01(rng);
    for (int k = 0; k < 3; ++k) c.rpy_deg(k) = m.mount_rotation_deg * n01(rng);
  }
  d.tag_size_rel = m.tag_size_rel * n01(rng);
  d.wheel_radius_rel = m.wheel_radius_rel * n01(rng);
  d.a_plus_b_m = m.a_plus_b_m * n01(rng);
  // The user's: each subject straps the attachments on and is measured with the tape.
  std::mt19937_64 user_rng(seed ^ kWorldDeviationSeedXor ^ kUserSeedXor ^ fnv1a(subject));
  std::normal_distribution<double> u01(0.0, 1.0);
  for (AttachmentDeviation& a : d.attachments) {
    a.along_calf_m = m.attachment_along_calf_m * u01(user_rng);
    a.about_calf_deg = m.attachment_about_calf_deg * u01(user_rng);
    a.tilt_x_deg = m.attachment_tilt_deg * u01(user_rng);
    a.tilt_y_deg = m.attachment_tilt_deg * u01(user_rng);
  }
  d.calf_radius_tape_m = m.calf_radius_tape_m * u01(user_rng);
  d.ankle_below_tag_tape_m = m.ankle_below_tag_tape_m * u01(user_rng);
  return d;
}

WorldDeviation ideal_world_deviation(const Config& belief) {
  WorldDeviation d;
  d.magnitudes = CalibrationErrorMagnitudes{};
  d.cameras.resize(belief.cameras.size());
  return d;
}

}  // namespace canefollow::sim
