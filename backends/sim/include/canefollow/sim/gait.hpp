#pragma once
// Gait as a function of walking speed (sources in docs/simulation-parameters.md).
//
// Phase conventions: a leg's phase p in [0, 1) starts at its heel strike; it is in stance for
// p < stance_fraction and in swing after. The stride phase of the person is the right leg's
// phase; the left leg is half a stride behind.
#include "canefollow/sim/subject.hpp"

namespace canefollow::sim {

/// Heel-off, as a fraction of stance: the heel leaves the floor and the foot rolls over the
/// forefoot until toe-off (terminal stance begins at about 31 % of the cycle and the heel
/// rises through it, Perry & Burnfield, Gait Analysis, 2nd ed. 2010, ch. 4; 0.65 x a 61 %
/// stance is 40 % of the cycle).
inline constexpr double kHeelOffStanceFraction = 0.65;

struct GaitParameters {
  double speed_mps = 0.0;
  double cadence_steps_per_min = 0.0;
  double step_length_m = 0.0;
  double stride_time_s = 0.0;            // two steps
  double stance_fraction = 0.0;          // of the gait cycle, (64.2 - 3.5 v) %
  double double_support_fraction = 0.0;  // each of the two periods: stance - 0.5
  double step_width_m = 0.0;
  // Heel-up angle of the foot to the floor at toe-off: the shank's backward lean at toe-off in
  // normal-gait data plus the ankle's plantarflexion (gait.cpp). The simulated shank's angle
  // itself is not prescribed; it follows from where the hip-knee-ankle chain puts the knee.
  double toe_off_foot_pitch_rad = 0.0;
  double sway_amplitude_m = 0.0;      // lateral pelvis excursion towards the stance leg
  double vertical_excursion_m = 0.0;  // peak-to-peak rise and fall of the hips over a step
  double speed_fluctuation = 0.0;     // fore-aft pelvis speed swing, fraction of the mean
  double calf_yaw_swing_rad = 0.0;    // amplitude of the calf's axial rotation
};

/// The gait of `subject` at a steady `speed_mps` (> 0; clamped to [0.1, 2.5] m/s, the range
/// the relations were fitted on extended a little).
GaitParameters gait_parameters(const Subject& subject, double speed_mps);

}  // namespace canefollow::sim
