// The person's body pose from its gait state (spec/simulation.md, "Person"): the pelvis
// on the path with its sway, rotation and obliquity, the hips, and each leg's ankle, knee and
// calf frame, in stance (the heel rise) and in swing.
#include <algorithm>
#include <cmath>

#include "canefollow/sim/person.hpp"
#include "person_internal.hpp"

namespace canefollow::sim {

namespace {

using person_detail::frac;
using person_detail::kFastestPhase;
using person_detail::kLeft;
using person_detail::kRight;

// Ankle lift in swing above the straight descent from its toe-off height to the landing:
// the ankle leaves the floor already raised by the heel rise (about 8 cm) and rises a little
// more in initial swing before falling to heel strike (the ankle marker peaks about 0.1 m
// above its standing height, Winter 1992, "Foot trajectory in human gait"). An estimate.
constexpr double kAnkleLiftM = 0.03;
// Forefoot pivot of the heel rise: the metatarsal heads lie about 0.72 of the foot length
// from the heel and the ankle joint about 0.22 of it (foot length 0.152 H, Winter 2009,
// Fig. 4.1; ankle 0.05-0.06 m ahead of the heel): 0.50 x 0.152 H = 0.076 H ahead of the ankle.
constexpr double kForefootPerHeight = 0.076;

// Half the distance between the hip joint centres: 0.36 of the inter-ASIS width each side of
// the midline (Bell et al., J Biomech 1990), the inter-ASIS width about 0.14 H (0.24 m for a
// 1.70 m adult): an estimate, 0.05 H.
constexpr double kHalfHipWidthPerHeight = 0.05;
// Pelvic obliquity: the swing side drops most at the end of loading response, about 12 % of
// the cycle after the stance side's heel strike (Perry & Burnfield 2010, ch. 8).
constexpr double kObliquityPeakPhase = 0.12;

double min_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

// Quintic from p0 with velocity v0 (per unit of u) and zero acceleration to p1 at rest
// (zero velocity and acceleration): the swing of a foot that leaves the floor moving.
// Basis: h00 = 1 - 10u^3 + 15u^4 - 6u^5, h10 = u - 6u^3 + 8u^4 - 3u^5, h01 = 1 - h00.
Vec3 quintic_from_moving(const Vec3& p0, const Vec3& v0, const Vec3& p1, double u) {
  u = std::clamp(u, 0.0, 1.0);
  const double u3 = u * u * u;
  const double h01 = u3 * (10.0 + u * (-15.0 + 6.0 * u));
  const double h10 = u + u3 * (-6.0 + u * (8.0 - 3.0 * u));
  return p0 + h01 * (p1 - p0) + h10 * v0;
}

}  // namespace

void Person::stance_ankle(const Foot& f, double lp, double walking, Vec3& p_ankle, Vec3& v_ankle,
                          double& pitch_rad) const {
  // Heel rise: from heel-off to toe-off the foot rolls over the metatarsal heads, its
  // heel-up angle growing from 0 to the toe-off angle (accelerating, quadratic in time),
  // which carries the ankle forward and up: with the forefoot pivot d ahead of the ankle and
  // the ankle a above the floor, the ankle moves by
  //   fwd (d (1 - cos phi) + a sin phi) + up (d sin phi - a (1 - cos phi)).
  const double beta = gait_.stance_fraction;
  const double u_off = kHeelOffStanceFraction;
  const double w = std::clamp((lp / beta - u_off) / (1.0 - u_off), 0.0, 1.0);
  const double phi_to = walking * gait_.toe_off_foot_pitch_rad;
  const double phi = phi_to * w * w;
  // dphi/dt = phi_to 2 w dw/dt, dw/dt = phase rate / ((1 - u_off) beta).
  const double phi_dot = phi_to * 2.0 * w * phase_rate_per_s_ / ((1.0 - u_off) * beta);
  const double d = kForefootPerHeight * subject_.height_m;
  const double a = subject_.ankle_height_m;
  const double h = state_.X_world_pelvis.theta;
  const Vec3 fwd(std::cos(h), std::sin(h), 0.0);
  const Vec3 up = Vec3::UnitZ();
  const double c = std::cos(phi);
  const double sn = std::sin(phi);
  p_ankle = f.p_hold + (d * (1.0 - c) + a * sn) * fwd + (d * sn - a * (1.0 - c)) * up;
  v_ankle = phi_dot * ((d * sn + a * c) * fwd + (d * c - a * sn) * up);
  pitch_rad = phi;
}

double Person::shank_angle_from_hip(const Vec3& p_world_ankle, const Vec3& p_world_hip,
                                    const Vec2& fwd) const {
  // Sagittal two-link chain hip - knee - ankle with the knee in front of the hip-ankle line
  // (thigh = leg length - knee height, shank = knee height - ankle height; Winter 2009): the
  // knee is wherever the rigid thigh and shank put it, so the shank's angle follows from
  // where the hip and the ankle are. The frontal plane (hip width against step width, a few
  // degrees) is neglected. A hip-ankle distance beyond the straight leg (the real hip would
  // drop a little lower) leaves the leg straight along the hip-ankle line.
  const double thigh = subject_.leg_length_m - subject_.shank_length_m - subject_.ankle_height_m;
  const double shank = subject_.shank_length_m;
  const double x_fwd = (p_world_ankle.head<2>() - p_world_hip.head<2>()).dot(fwd);
  const double z_down = std::max(p_world_hip.z() - p_world_ankle.z(), 1e-6);
  const double d = std::hypot(x_fwd, z_down);
  const double line = std::atan2(x_fwd, z_down);  // + when the ankle is ahead of the hip
  if (d >= thigh + shank) return line;
  // Angle at the ankle between the hip-ankle line and the shank (law of cosines).
  const double c =
      std::clamp((shank * shank + d * d - thigh * thigh) / (2.0 * shank * d), -1.0, 1.0);
  return line - std::acos(c);
}

void Person::update_state() {
  const Pose2 prev = state_.X_world_pelvis;
  const double prev_t = state_.t_s;
  PersonState& st = state_;
  st.t_s = t_;
  st.mode = mode_;
  st.s_m = s_;
  st.speed_mps = speed_;
  st.stride_phase = frac(phase_);
  const PathPoint pp = path_.at(s_);
  st.segment = pp.segment;
  st.pelvis_ground_z_m = pp.z_m;
  const double walking = walking_factor();
  // The path's frame carries the sway, the lurch and the belt; the walking heading is the
  // wandering line's direction (the path's with wander off).
  const double h_path = pp.heading_rad;
  const double h = options_.variability.wander ? h_path + wander_heading_rad() : h_path;
  const Vec2 fwd(std::cos(h_path), std::sin(h_path));
  const Vec2 fwd_walk(std::cos(h), std::sin(h));
  const Vec2 left(-fwd.y(), fwd.x());
  const Vec2 belt = options_.treadmill ? Vec2(belt_m_ * fwd) : Vec2::Zero();
  // Lateral sway towards the stance leg: right (-y) in the right stance (phase 0 .. 0.5).
  const double sway = -gait_.sway_amplitude_m * walking * std::sin(2.0 * kPi * phase_);
  Vec2 p = pp.p_world_m + sway * left + lurch_m_.x() * fwd + lurch_m_.y() * left - belt;
  if (options_.variability.wander) p += wander_m_[2] * left;
  st.wander_m = options_.variability.wander ? wander_m_[2] : 0.0;
  st.X_world_pelvis = {p.x(), p.y(), h};
  if (t_ > prev_t) {
    st.v_world_pelvis = Vec2(p.x() - prev.x, p.y() - prev.y) / (t_ - prev_t);
  }
  const Vec3 belt3(belt.x(), belt.y(), 0.0);
  const double beta = gait_.stance_fraction;
  // The hips rise and fall with the centre of mass: at their standing height (the leg straight)
  // at mid-stance, the whole vertical excursion lower in double support, where the centre of
  // mass is fastest (the inverted pendulum, kFastestPhase).
  const Vec3 p_world_hip_mid(p.x(), p.y(),
                             pp.z_m + subject_.leg_length_m -
                                 walking * gait_.vertical_excursion_m * 0.5 *
                                     (1.0 + std::cos(4.0 * kPi * (phase_ - kFastestPhase))));
  // Pelvic rotation: the right hip most forward at the right heel strike (the pelvis turns
  // forward with the swinging leg, Perry & Burnfield 2010, ch. 8); obliquity: the swing side
  // lower, most at the end of the stance side's loading response. Each hip joint moves by the
  // half hip width times their sines, fore and aft along the walking direction and up.
  st.pelvis_rotation_rad = 0.0;
  st.pelvis_obliquity_rad = 0.0;
  if (options_.variability.pelvis) {
    st.pelvis_rotation_rad =
        walking * deg_to_rad(subject_.pelvic_rotation_deg) * std::cos(2.0 * kPi * phase_);
    st.pelvis_obliquity_rad = -walking * deg_to_rad(subject_.pelvic_obliquity_deg) *
                              std::cos(2.0 * kPi * (phase_ - kObliquityPeakPhase));
  }
  const double half_hip_m = kHalfHipWidthPerHeight * subject_.height_m;
  for (int leg = 0; leg < 2; ++leg) {
    Vec3 p_world_hip = p_world_hip_mid;
    if (options_.variability.pelvis) {
      const double side = leg == kLeft ? 1.0 : -1.0;  // + on the left
      const double fore_m = -side * half_hip_m * std::sin(st.pelvis_rotation_rad);
      p_world_hip += Vec3(fore_m * fwd_walk.x(), fore_m * fwd_walk.y(),
                          side * half_hip_m * std::sin(st.pelvis_obliquity_rad));
    }
    const Foot& f = feet_[static_cast<std::size_t>(leg)];
    LegState& ls = st.legs[static_cast<std::size_t>(leg)];
    const double lp = leg_phase(leg);
    Vec3 ankle = f.p_hold;
    double foot_pitch = 0.0;
    double ground_z = f.p_hold.z() - subject_.ankle_height_m;
    if (f.stance) {
      Vec3 v_unused = Vec3::Zero();
      stance_ankle(f, lp, walking, ankle, v_unused, foot_pitch);
    } else {
      // The swing leaves with the toe-off velocity (scaled to the swing's duration in phase
      // units) and lands at rest.
      const double u = std::clamp((lp - beta) / (1.0 - beta), 0.0, 1.0);
      const double t_swing_s = (1.0 - beta) / std::max(phase_rate_per_s_, 1e-9);
      ankle = quintic_from_moving(f.p_from, t_swing_s * f.v_from, f.p_to, u);
      ankle.z() += kAnkleLiftM * walking * std::sin(kPi * u);
      // The floor from the toe-off foothold (still p_hold in swing) to the landing one.
      const double ground_to = f.p_to.z() - subject_.ankle_height_m;
      ground_z += min_jerk(u) * (ground_to - ground_z);
    }
    ankle -= belt3;
    const double alpha = shank_angle_from_hip(ankle, p_world_hip, fwd_walk);
    const double yaw_sign = leg == kRight ? 1.0 : -1.0;  // internal rotation in early stance
    const double axial = yaw_sign * walking * gait_.calf_yaw_swing_rad * std::sin(2.0 * kPi * lp);
    // R_world_leg = Rz(h) Ry(-alpha) Rz(axial): z along the calf (tilted back in the walking
    // direction's sagittal plane when the ankle is ahead), x forward, turned about the calf's
    // own axis by the tibia's axial rotation.
    const Mat3 R = rotation_z(h) * Eigen::AngleAxisd(-alpha, Vec3::UnitY()).toRotationMatrix() *
                   rotation_z(axial);
    const Vec3 z_axis = R.col(2);
    ls.p_world_ankle = ankle;
    ls.p_world_knee = ankle + subject_.shank_length_m * z_axis;
    ls.p_world_hip = p_world_hip;
    ls.X_world_leg = Pose3::Identity();
    ls.X_world_leg.linear() = R;
    ls.X_world_leg.translation() =
        ankle + (options_.attachment_height_m - subject_.ankle_height_m) * z_axis;
    ls.shank_angle_rad = alpha;
    ls.foot_pitch_rad = foot_pitch;
    ls.ground_z_m = ground_z;
    ls.stance = f.stance;
  }
}

Pose3 Person::calf_axis_at_height(LegSide leg, double height_m) const {
  const LegState& ls = state_.legs[static_cast<std::size_t>(leg)];
  const Vec3 z_axis = ls.X_world_leg.linear().col(2);
  const double ground_z = ls.ground_z_m;
  const double along = (ground_z + height_m - ls.p_world_ankle.z()) / z_axis.z();
  Pose3 X = ls.X_world_leg;
  X.translation() = ls.p_world_ankle + along * z_axis;
  return X;
}

}  // namespace canefollow::sim
