#pragma once
// The paper's six participants (Liu et al. 2023, Table I) and the body dimensions the
// simulator derives from them. Sources of every derived number: docs/simulation-parameters.md.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace canefollow::sim {

/// One simulated person. The first block is the paper's Table I; the rest is derived
/// (anthropometry) or individual (a per-subject seeded variation of the gait that stays the
/// same in every trial of that subject, as a real person's walk does).
struct Subject {
  // Table I.
  std::string name;  // "P1" .. "P6", "I1" .. "I3"
  char sex = 'M';    // 'M' or 'F'
  int age_years = 0;
  double height_m = 0.0;
  double weight_kg = 0.0;
  double speed_exp1_path1_mps = 0.0;        // "Speed in Exp 1, path 1"
  double speed_exp1_path2_mps = 0.0;        // "Speed in Exp 1, path 2"
  std::array<double, 7> speeds_exp2_mps{};  // Exp 2's seven self-selected speeds
  bool has_exp2 = false;                    // only P1, P3, P6 took part in Exp 2

  // Anthropometry (Winter, Biomechanics and Motor Control of Human Movement, 4th ed.,
  // 2009, Fig. 4.1 segment lengths as fractions of height H).
  double leg_length_m = 0.0;    // greater trochanter to floor, 0.530 H
  double shank_length_m = 0.0;  // knee to ankle, 0.285 H - 0.039 H = 0.246 H
  double ankle_height_m = 0.0;  // lateral malleolus above the floor, 0.039 H
  double calf_radius_m = 0.0;   // at tag height, see subject.cpp (true value, eqs. 3-4 l_l)
  double step_width_m = 0.0;    // 0.13 x leg length (spec/simulation.md)

  // Individual gait traits (seeded per subject, fixed across trials).
  double walk_ratio_m_per_spm = 0.0;  // step length / cadence, m per (steps/min)
  double shank_range_factor = 1.0;    // scales the toe-off lean (the heel rise)
  double sway_factor = 1.0;           // scales the pelvis' lateral sway
  // Step-to-step variability (drawn with the trial's seed at every step).
  double step_length_cv = 0.025;   // coefficient of variation of step length
  double step_width_sd_m = 0.015;  // standard deviation of step width
  double stride_time_cv = 0.02;    // coefficient of variation of the stride time

  // Gait variability of the world's gait_variability switch (realism.hpp, person.hpp), drawn
  // from the person's second generator. Defaults: healthy adults (docs/simulation-parameters.md).
  // Published totals of stride time CV and step width SD: the switch adds, in quadrature, what
  // the step-to-step draws above leave out (nothing for a healthy subject).
  double stride_time_cv_total = 0.02;
  double step_width_sd_total_m = 0.015;
  // Stride length of the pelvis, drawn independently of the stride time: the pelvis's speed
  // over a stride is (1 + e_length) / (1 + e_time) of the mean (stride-speed CV about
  // sqrt(length CV^2 + time CV^2)).
  double stride_length_cv = 0.02;
  double pelvic_rotation_deg = 4.0;   // transverse, amplitude at the stride frequency
  double pelvic_obliquity_deg = 4.0;  // frontal, amplitude at the stride frequency
  // The walking line wanders about the path: lateral offset (stationary SD) and the length of
  // each of its three smoothing stages in strides.
  double wander_sd_m = 0.03;
  double wander_length_strides = 1.0;
  // Gait termination: the deceleration to rest spreads over this many steps.
  double stop_steps = 1.0;

  /// Table I's speed for a trial: "path1", "path2" (Exp 1), or "exp2-1" .. "exp2-7".
  /// Throws std::invalid_argument naming the trial and the allowed ones.
  double speed_for_trial(std::string_view trial) const;
};

/// P1 .. P6 in Table I order.
const std::array<Subject, 6>& paper_subjects();

/// Impaired-gait presets beside the paper's subjects: I1 an older adult, I2 post-stroke
/// (chronic hemiparesis, limited community ambulator), I3 Parkinsonian (mild to moderate): slower,
/// shorter steps, a wider base, more variable (docs/simulation-parameters.md).
const std::array<Subject, 3>& impaired_subjects();

/// Every built-in subject's name: the paper's, then the impaired-gait presets.
const std::vector<std::string>& subject_names();

/// "P1" .. "P6" or "I1" .. "I3" (case-insensitive). Throws std::invalid_argument naming the
/// value and the allowed names.
const Subject& subject_by_name(std::string_view name);

/// Fills the derived fields of a subject from its Table I fields. `individual_seed` seeds
/// the per-subject traits (the built-in subjects use 1000 + their number).
void derive_subject(Subject& subject, std::uint32_t individual_seed);

}  // namespace canefollow::sim
