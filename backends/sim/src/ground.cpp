#include "canefollow/sim/ground.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace canefollow::sim {

Ground parse_ground(std::string_view name) {
  if (name == "asphalt") return Ground::kAsphalt;
  if (name == "brick") return Ground::kBrick;
  throw std::invalid_argument("ground '" + std::string(name) + "': allowed asphalt, brick");
}

const char* ground_name(Ground g) {
  return g == Ground::kAsphalt ? "asphalt" : "brick";
}

GroundParameters ground_parameters(Ground g) {
  GroundParameters p;
  // Suspension: a small robot's sprung mass on coil-over wheel suspensions has its bounce
  // and pitch modes at roughly 5-15 Hz (estimate; a passenger car is at 1-2 Hz, a 20 kg
  // platform with stiff springs much higher), lightly damped (zeta ~ 0.3).
  p.suspension_hz = 8.0;
  p.suspension_damping = 0.3;
  // Rolling resistance of polyurethane Mecanum rollers: 0.02-0.05 (estimate; solid
  // polyurethane castors on hard floors are quoted at 0.01-0.02, the roller gaps add more);
  // brick joints add impacts.
  if (g == Ground::kAsphalt) {
    // Camera angular jitter: a few tenths of a degree rms on smooth asphalt at walking speed
    // (estimate from the spec; consistent with the 0.2-0.5 deg rms body pitch/roll of small
    // wheeled robots on paved roads).
    p.shake_roll_pitch_rms_deg = 0.3;
    p.shake_yaw_rms_deg = 0.1;
    p.shake_z_rms_m = 0.0005;
    // Mecanum efficiency: forward motion loses little; the 45-degree rollers slip more
    // sideways and in rotation (lateral efficiency 0.85-0.95 is typical of reported
    // Mecanum odometry calibrations).
    p.slip_efficiency = Vec3(0.98, 0.93, 0.95);
    p.slip_noise_fraction = 0.02;
    p.slip_noise_floor = 0.005;
    p.rolling_resistance = 0.03;
  } else {
    // Brick pavers: joints every 0.1-0.2 m give impacts at 5-15 Hz at walking speed, about
    // twice the asphalt shake (spec/simulation.md).
    p.shake_roll_pitch_rms_deg = 0.6;
    p.shake_yaw_rms_deg = 0.2;
    p.shake_z_rms_m = 0.001;
    p.slip_efficiency = Vec3(0.96, 0.88, 0.92);
    p.slip_noise_fraction = 0.04;
    p.slip_noise_floor = 0.01;
    p.rolling_resistance = 0.04;
  }
  p.slip_noise_tau_s = 0.1;
  return p;
}

ResonantNoise::ResonantNoise(double rms, double natural_hz, double damping)
    : rms_(rms), w_(2.0 * kPi * natural_hz), zeta_(damping) {}

double ResonantNoise::step(double dt_s, std::mt19937& rng) {
  if (rms_ <= 0.0 || dt_s <= 0.0) return x_;
  // White noise of two-sided spectral density S through x'' + 2 zeta w x' + w^2 x = n has
  // var(x) = S / (4 zeta w^3); the sampled noise has variance S / dt.
  const double s = 4.0 * zeta_ * w_ * w_ * w_ * rms_ * rms_;
  const double n = std::sqrt(s / dt_s) * n01_(rng);
  v_ += (n - 2.0 * zeta_ * w_ * v_ - w_ * w_ * x_) * dt_s;
  x_ += v_ * dt_s;
  return x_;
}

Pose3 Shake::X_body_shaken() const {
  Pose3 X = pose_from_xyz_rpy(Vec3(0.0, 0.0, z_m), rpy_rad);
  return X;
}

VibrationModel::VibrationModel(const GroundParameters& p) {
  const double rp = deg_to_rad(p.shake_roll_pitch_rms_deg);
  noise_ = {ResonantNoise(rp, p.suspension_hz, p.suspension_damping),
            ResonantNoise(rp, p.suspension_hz, p.suspension_damping),
            ResonantNoise(deg_to_rad(p.shake_yaw_rms_deg), p.suspension_hz, p.suspension_damping),
            ResonantNoise(p.shake_z_rms_m, p.suspension_hz, p.suspension_damping)};
}

const Shake& VibrationModel::step(double dt_s, double speed_mps, std::mt19937& rng) {
  // The rms values hold at 1 m/s; the excitation grows with speed (capped at 1.5x).
  const double scale = std::clamp(std::abs(speed_mps) / 1.0, 0.0, 1.5);
  for (ResonantNoise& n : noise_) n.step(dt_s, rng);
  shake_.rpy_rad = scale * Vec3(noise_[0].value(), noise_[1].value(), noise_[2].value());
  shake_.z_m = scale * noise_[3].value();
  return shake_;
}

SlipModel::SlipModel(const GroundParameters& p) : p_(p) {}

Vec3 SlipModel::step(double dt_s, const Vec3& twist, std::mt19937& rng) {
  // First-order Gauss-Markov noise of unit variance, correlation time tau.
  const double a = std::exp(-dt_s / p_.slip_noise_tau_s);
  const double b = std::sqrt(1.0 - a * a);
  for (int i = 0; i < 3; ++i) noise_(i) = a * noise_(i) + b * n01_(rng);
  Vec3 out;
  const double moving =
      std::clamp(twist.head<2>().norm() / 0.05 + std::abs(twist.z()) / 0.1, 0.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    const double sd = p_.slip_noise_fraction * std::abs(twist(i)) + moving * p_.slip_noise_floor;
    out(i) = p_.slip_efficiency(i) * twist(i) + sd * noise_(i);
  }
  return out;
}

}  // namespace canefollow::sim
