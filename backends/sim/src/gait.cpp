#include "canefollow/sim/gait.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow::sim {

namespace {

// Shank sagittal angle at heel strike and toe-off at 1.3 m/s (typical "natural" speed of the
// normal-cadence data in Winter 2009, ch. 4, and of the sagittal shank kinematics reported by
// e.g. Pietraszewski et al. 2012): about +20 deg at heel strike and -50 deg at toe-off, a
// range of about 70 deg (spec/simulation.md: 65-75 deg).
constexpr double kShankForwardRefDeg = 20.0;
constexpr double kShankBackRefDeg = -50.0;
constexpr double kShankRefSpeedMps = 1.3;
// Excursion of the sagittal joint angles grows weakly with speed (Lelas et al., Gait &
// Posture 2003: knee and hip ranges change by roughly 10-20 % from slow to fast walking);
// modelled as (v / 1.3)^0.25: 0.94 at 1.0 m/s (66 deg range), 1.04 at 1.5 m/s (73 deg).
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

// Fore-aft speed fluctuation of the centre of mass: the inverted-pendulum exchange of
// kinetic and potential energy (Cavagna et al., Am J Physiol 1977) makes it slowest at
// mid-stance and fastest in double support; about +-6 % of the mean (an estimate: 0.12 m/s
// peak-to-peak at 1 m/s, i.e. about 1 cm of position oscillation at the step frequency).
constexpr double kSpeedFluctuation = 0.06;

// Axial rotation of the shank in the transverse plane during gait: about 8-10 deg range
// (Lafortune et al., J Biomech 1992: tibial rotation); amplitude 4 deg.
constexpr double kCalfYawSwingDeg = 4.0;

// Monotone (Fritsch-Carlson) cubic Hermite through periodic knots.
constexpr std::size_t kKnots = 7;

double pchip_periodic(const std::array<double, kKnots>& x, const std::array<double, kKnots>& y,
                      double p) {
  // x[0] = 0 .. x[n-1] = 1 with y[n-1] == y[0]: one period.
  constexpr std::size_t n = kKnots;
  auto secant = [&](std::size_t i) { return (y[i + 1] - y[i]) / (x[i + 1] - x[i]); };
  std::size_t k = 0;
  while (k + 2 < n && p >= x[k + 1]) ++k;
  auto slope_at = [&](std::size_t i) {
    // Knot i in [0, n-1]; periodic neighbours (knot 0 == knot n-1).
    const double d_prev = i == 0 || i == n - 1 ? secant(n - 2) : secant(i - 1);
    const double d_next = i == 0 || i == n - 1 ? secant(0) : secant(i);
    const double h_prev = i == 0 || i == n - 1 ? x[n - 1] - x[n - 2] : x[i] - x[i - 1];
    const double h_next = i == 0 || i == n - 1 ? x[1] - x[0] : x[i + 1] - x[i];
    if (d_prev * d_next <= 0.0) return 0.0;
    const double w1 = 2.0 * h_next + h_prev;
    const double w2 = h_next + 2.0 * h_prev;
    return (w1 + w2) / (w1 / d_prev + w2 / d_next);
  };
  const double h = x[k + 1] - x[k];
  const double t = std::clamp((p - x[k]) / h, 0.0, 1.0);
  const double m0 = slope_at(k) * h;
  const double m1 = slope_at(k + 1) * h;
  const double t2 = t * t;
  const double t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * y[k] + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * y[k + 1] +
         (t3 - t2) * m1;
}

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
  g.shank_forward_rad = deg_to_rad(kShankForwardRefDeg) * k;
  g.shank_back_rad = deg_to_rad(kShankBackRefDeg) * k;
  g.toe_off_foot_pitch_rad = -g.shank_back_rad + deg_to_rad(kToeOffPlantarflexionDeg);
  const double u = std::clamp((v - kSwaySlowMps) / (kSwayFastMps - kSwaySlowMps), -0.5, 1.5);
  g.sway_amplitude_m =
      subject.sway_factor * std::max(0.01, kSwayAtSlowM + u * (kSwayAtFastM - kSwayAtSlowM));
  g.speed_fluctuation = kSpeedFluctuation;
  g.calf_yaw_swing_rad = deg_to_rad(kCalfYawSwingDeg);
  return g;
}

double shank_angle_rad(double leg_phase, const GaitParameters& g) {
  const double p = leg_phase - std::floor(leg_phase);
  const double b = g.stance_fraction;
  const double f = g.shank_forward_rad;
  const double back = g.shank_back_rad;
  // Key points of the sagittal shank angle over a cycle (after the normal-gait curves of
  // Winter 2009; timing in fractions of stance u = p / b or of swing u = (p - b) / (1 - b)):
  //   heel strike            u_st = 0     +F
  //   loading response end   u_st = 0.17  0.85 F  (foot flat, knee flexing)
  //   heel off               u_st = 0.65  0.25 B  (tibia rolled over the planted foot)
  //   toe-off                u_st = 1     B      (minimum)
  //   mid-swing              u_sw = 0.45  0      (shank vertical)
  //   terminal swing         u_sw = 0.80  1.1 F  (knee extends, maximum forward)
  //   heel strike            u_sw = 1     +F
  const std::array<double, kKnots> x = {
      0.0, 0.17 * b, kHeelOffStanceFraction * b, b, b + 0.45 * (1.0 - b), b + 0.80 * (1.0 - b),
      1.0};
  const std::array<double, kKnots> y = {f, 0.85 * f, 0.25 * back, back, 0.0, 1.1 * f, f};
  return pchip_periodic(x, y, p);
}

}  // namespace canefollow::sim
