#pragma once
// Ground types: vibration of the base (camera pose shake) and Mecanum roller slip.
// Sources and reasoning for each number: docs/simulation-parameters.md.
#include <array>
#include <random>
#include <string>
#include <string_view>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow::sim {

enum class Ground { kAsphalt, kBrick };

/// "asphalt" or "brick"; throws std::invalid_argument naming the value and the allowed ones.
Ground parse_ground(std::string_view name);
const char* ground_name(Ground g);

struct GroundParameters {
  // Vibration of the body (and so of every camera on it), at 1 m/s; it scales linearly with
  // the base's speed up to 1.5x (road excitation grows with speed) and vanishes at rest.
  double shake_roll_pitch_rms_deg = 0.0;
  double shake_yaw_rms_deg = 0.0;
  double shake_z_rms_m = 0.0;
  double suspension_hz = 0.0;  // the wheel suspension's resonance (band-pass centre)
  double suspension_damping = 0.0;
  // Mecanum slip: realised twist = efficiency * kinematic twist + noise.
  Vec3 slip_efficiency = Vec3::Ones();  // (vx, vy, wz)
  double slip_noise_fraction = 0.0;     // rms of the noise, fraction of each component
  double slip_noise_floor = 0.0;        // m/s (rad/s for wz) rms while moving
  double slip_noise_tau_s = 0.1;        // correlation time of the noise
  double rolling_resistance = 0.0;      // coefficient (force / normal load)
};

GroundParameters ground_parameters(Ground g);

/// A second-order (suspension) filter driven by white noise, with a given stationary rms.
/// x'' + 2 zeta w x' + w^2 x = w_noise, discretised semi-implicitly.
class ResonantNoise {
 public:
  ResonantNoise() = default;
  ResonantNoise(double rms, double natural_hz, double damping);
  double step(double dt_s, std::mt19937& rng);
  double value() const { return x_; }

 private:
  double rms_ = 0.0;
  double w_ = 1.0;
  double zeta_ = 0.5;
  double x_ = 0.0;
  double v_ = 0.0;
  std::normal_distribution<double> n01_{0.0, 1.0};
};

/// Body vibration: roll, pitch, yaw of the body and its vertical offset.
struct Shake {
  Vec3 rpy_rad = Vec3::Zero();
  double z_m = 0.0;
  /// The small motion as a pose in the body frame.
  Pose3 X_body_shaken() const;
};

class VibrationModel {
 public:
  VibrationModel() = default;
  explicit VibrationModel(const GroundParameters& p);
  /// Advances by dt; `speed_mps` is the base's horizontal speed.
  const Shake& step(double dt_s, double speed_mps, std::mt19937& rng);
  const Shake& shake() const { return shake_; }

 private:
  std::array<ResonantNoise, 4> noise_;
  Shake shake_;
};

/// Wheel slip: what the ground makes of the kinematic twist.
class SlipModel {
 public:
  SlipModel() = default;
  explicit SlipModel(const GroundParameters& p);
  /// The realised body twist (vx, vy, wz) for a kinematic one.
  Vec3 step(double dt_s, const Vec3& twist_kinematic, std::mt19937& rng);

 private:
  GroundParameters p_;
  Vec3 noise_ = Vec3::Zero();  // unit-variance first-order Gauss-Markov per axis
  std::normal_distribution<double> n01_{0.0, 1.0};
};

}  // namespace canefollow::sim
