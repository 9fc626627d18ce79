#pragma once
// The world against the robot's belief (realism.hpp, `calibration_errors`): a trial's world is
// a calibrated robot, not its configuration. From the trial's seed this draws the true camera
// intrinsics, distortion and mounts, the true printed tag size and where each calf attachment
// really sits, the true wheel radius and a + b, and the errors of the tape measurements the
// robot is given for the user's calf radius and ankle distance. Magnitudes and their sources:
// docs/simulation-parameters.md, "The world against the robot's belief".
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/geometry/geometry.hpp"

namespace canefollow::sim {

/// One standard deviation of each calibration error (each drawn Gaussian, independent).
struct CalibrationErrorMagnitudes {
  // Each camera's intrinsics: focal lengths (relative, fx and fy each) and principal point.
  double focal_rel = 0.003;
  double principal_point_px = 1.5;
  // Residual of the distortion fit, OpenCV [k1, k2, p1, p2, k3].
  std::array<double, 5> distortion{0.003, 0.004, 0.0005, 0.0005, 0.0};
  // Each camera's mount X_body_cam: per axis.
  double mount_translation_m = 0.002;
  double mount_rotation_deg = 0.3;
  // The printed tag edge (relative; one print for all four tags).
  double tag_size_rel = 0.003;
  // Each calf attachment as worn: along the calf (m), turned about the calf's axis (deg),
  // tilted about the attachment's horizontal axes (deg, each).
  double attachment_along_calf_m = 0.003;
  double attachment_about_calf_deg = 2.0;
  double attachment_tilt_deg = 1.0;
  // The base: wheel rolling radius (relative) and a + b of eq. 12 (m).
  double wheel_radius_rel = 0.007;
  double a_plus_b_m = 0.003;
  // The user's calf radius and ankle-below-tag distance as measured with a tape (m).
  double calf_radius_tape_m = 0.002;
  double ankle_below_tag_tape_m = 0.005;
};

/// What was drawn for one camera (true minus believed).
struct CameraDeviation {
  double fx_rel = 0.0, fy_rel = 0.0;  // true fx = believed fx (1 + fx_rel)
  double cx_px = 0.0, cy_px = 0.0;
  std::array<double, 5> distortion{};
  Vec3 xyz_m = Vec3::Zero();    // added to the mount's translation
  Vec3 rpy_deg = Vec3::Zero();  // X_body_cam true = X_body_cam believed * R(rpy) (camera frame)
};

/// How one calf attachment really sits relative to where eqs. 3-4 put it.
struct AttachmentDeviation {
  double along_calf_m = 0.0;    // up the calf
  double about_calf_deg = 0.0;  // about the calf's axis (right-handed about the leg's +z)
  double tilt_x_deg = 0.0, tilt_y_deg = 0.0;  // about the leg frame's x and y at the attachment
  /// The placement as a transform in the leg frame: X_leg_tag true = X_leg_placed *
  /// X_leg_tag (eqs. 3-4). The tilt turns about the point on the calf's axis at the
  /// attachment's height (the leg frame's origin).
  Pose3 X_leg_placed() const;
};

/// The world a trial runs in, against the belief it was drawn from.
struct WorldDeviation {
  bool applied = false;  // false: the ideal world (the belief is the truth)
  std::uint64_t seed = 0;
  CalibrationErrorMagnitudes magnitudes;
  std::vector<CameraDeviation> cameras;
  double tag_size_rel = 0.0;
  std::array<AttachmentDeviation, 2> attachments;  // left, right
  double wheel_radius_rel = 0.0;
  double a_plus_b_m = 0.0;
  double calf_radius_tape_m = 0.0;      // measured minus true
  double ankle_below_tag_tape_m = 0.0;  // measured minus true

  /// The true configuration: `belief` with the drawn errors applied to the cameras, the
  /// tag size and the base (the identity when not applied).
  Config world_config(const Config& belief) const;
  /// X_leg_placed of each attachment (identities when not applied).
  std::array<Pose3, 2> X_leg_placed() const;
};

/// Draws the world from the trial's seed, from generators of its own: the robot's calibration
/// (cameras, tag print, base) from std::mt19937_64(seed ^ kWorldDeviationSeedXor), the same
/// for every subject (one robot); the user's (the attachments as worn, the tape measurements)
/// from std::mt19937_64(seed ^ kWorldDeviationSeedXor ^ kUserSeedXor ^ fnv1a(subject)), one
/// draw per subject and seed. The same seed gives both methods the same world. `belief` gives
/// the number of cameras.
inline constexpr std::uint64_t kWorldDeviationSeedXor = 0xC411B8A7E0D5EEDull;
inline constexpr std::uint64_t kUserSeedXor = 0x7A9E5EA5u;
WorldDeviation draw_world_deviation(const Config& belief, std::uint64_t seed,
                                    const std::string& subject = "",
                                    const CalibrationErrorMagnitudes& magnitudes = {});
/// The ideal world: no deviation (world_config is the belief, placements the identity).
WorldDeviation ideal_world_deviation(const Config& belief);

}  // namespace canefollow::sim
