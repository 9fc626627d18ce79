#include "canefollow/sim/gait.hpp"

#include <algorithm>
#include <cmath>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow::sim {

namespace {

// Shank sagittal angle at toe-off at 1.3 m/s (typical "natural" speed of the normal-cadence
// data in Winter 2009, ch. 4, and of the sagittal shank kinematics reported by e.g.
// Pietraszewski et al. 2012): about -50 deg (and +20 deg at heel strike, a range of about
// 70 deg, spec/simulation.md: 65-75 deg; the hip-knee-ankle chain of Person gives 69-74 deg).
constexpr double kShankBackRefDeg = -50.0;
constexpr double kShankRefSpeedMps = 1.3;
// Excursion of the sagittal joint angles grows weakly with speed (Lelas et al., Gait &
// Posture 2003: knee and hip ranges change by roughly 10-20 % from slow to fast walking);
// modelled as (v / 1.3)^0.25: 0.94 at 1.0 m/s, 1.04 at 1.5 m/s.
constexpr double kShankSpeedExponent = 0.25;

// Ankle plantarflexion at toe-off: about 15-20 deg (Perry & Burnfield 2010; Winter 2009,
// ch. 4). With the foot at right angles to the shank in the neutral ankle, the foot's
// heel-up angle to the floor is the shank's backward lean plus this plantarflexion (62 deg at
// 1 m/s with the shank at -47 deg).
constexpr double kToeOffPlantarflexionDeg = 15.0;

// Mediolateral pelvis (centre-of-mass) excursion, Orendurff et al., J Rehabil Res Dev 2004:
// peak-to-peak 6.99 cm at 0.7 m/s falling to 3.85 cm at 1.6 m/s. Half of it is the
// amplitude towards each stance leg, linear in speed between those points.
constexpr double kSwayAtSlowM = 0.5 * 0.0699;
constexpr double kSwayAtFastM = 0.5 * 0.0385;
constexpr double kSwaySlowMps = 0.7;
constexpr double kSwayFastMps = 1.6;
// Vertical centre-of-mass excursion over a step, the same study (Orendurff et al. 2004):
// peak-to-peak 2.7 cm at 0.7 m/s rising to 4.8 cm at 1.6 m/s, linear in speed between them.
// The hips ride on it: highest at mid-stance, lowest in double support.
constexpr double kVerticalAtSlowM = 0.027;
constexpr double kVerticalAtFastM = 0.048;

// Fore-aft speed fluctuation of the centre of mass: the inverted-pendulum exchange of
// kinetic and potential energy (Cavagna et al., Am J Physiol 1977) makes it slowest at
// mid-stance and fastest in double support; about +-6 % of the mean (an estimate: 0.12 m/s
// peak-to-peak at 1 m/s, i.e. about 1 cm of position oscillation at the step frequency).
constexpr double kSpeedFluctuation = 0.06;

// Axial rotation of the shank in the transverse plane during gait: about 8-10 deg range
// (Lafortune et al., J Biomech 1992: tibial rotation); amplitude 4 deg.
constexpr double kCalfYawSwingDeg = 4.0;

}  // namespace

GaitParameters gait_parameters(const Subject& subject, double speed_mps) {
  const double v = std::clamp(speed_mps, 0.1, 2.5);
  GaitParameters g;
  g.speed_mps = v;
  // Constant walk ratio W = L / C with v = L C / 60 gives C = sqrt(60 v / W) and
  // L = sqrt(60 v W): step length and cadence both grow with the square root of speed,
  // the form of Grieve's (1968) stride-length/speed relation, and their ratio is constant
  // (spec/simulation.md).
  const double w = subject.walk_ratio_m_per_spm;
  g.cadence_steps_per_min = std::sqrt(60.0 * v / w);
  g.step_length_m = std::sqrt(60.0 * v * w);
  g.stride_time_s = 120.0 / g.cadence_steps_per_min;
  // spec/simulation.md: stance (64.2 - 3.5 v) % of the cycle.
  g.stance_fraction = (64.2 - 3.5 * v) / 100.0;
  g.double_support_fraction = g.stance_fraction - 0.5;
  g.step_width_m = subject.step_width_m;
  const double k =
      subject.shank_range_factor * std::pow(v / kShankRefSpeedMps, kShankSpeedExponent);
  const double shank_back_rad = deg_to_rad(kShankBackRefDeg) * k;  // negative: foot behind
  g.toe_off_foot_pitch_rad = -shank_back_rad + deg_to_rad(kToeOffPlantarflexionDeg);
  const double u = std::clamp((v - kSwaySlowMps) / (kSwayFastMps - kSwaySlowMps), -0.5, 1.5);
  g.sway_amplitude_m =
      subject.sway_factor * std::max(0.01, kSwayAtSlowM + u * (kSwayAtFastM - kSwayAtSlowM));
  g.vertical_excursion_m =
      std::max(0.01, kVerticalAtSlowM + u * (kVerticalAtFastM - kVerticalAtSlowM));
  g.speed_fluctuation = kSpeedFluctuation;
  g.calf_yaw_swing_rad = deg_to_rad(kCalfYawSwingDeg);
  return g;
}

}  // namespace canefollow::sim
