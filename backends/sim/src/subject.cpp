#include "canefollow/sim/subject.hpp"

#include <algorithm>
#include <cctype>
#include <random>
#include <stdexcept>

namespace canefollow::sim {

namespace {

// Winter (2009), Fig. 4.1: segment lengths as fractions of body height.
constexpr double kLegLengthPerHeight = 0.530;    // hip (greater trochanter) height
constexpr double kKneeHeightPerHeight = 0.285;   // knee joint centre height
constexpr double kAnkleHeightPerHeight = 0.039;  // ankle joint centre height
// spec/simulation.md: step width about 0.13 x leg length (e.g. 0.12 m for a 0.9 m leg;
// healthy young adults walk with 0.08-0.13 m, Owings & Grabiner 2004).
constexpr double kStepWidthPerLegLength = 0.13;

// Walk ratio (step length / cadence) of healthy young adults: about 0.0065 m/(steps/min),
// nearly constant over free walking speeds and larger for taller people (Sekiya & Nagasaki,
// Gait & Posture 1998; Rota et al. 2011). Scaled with height: 0.0039 H gives 0.0066 for a
// 1.70 m man and 0.0062 for a 1.60 m woman.
constexpr double kWalkRatioPerHeight = 0.0039;

// Calf radius at tag height (mid-shank, 0.30 m above the floor). Estimate: a young adult of
// BMI 21 has a mid-shank circumference of about 31.5 cm (radius 50 mm, the config's default
// and the size the paper's attachment was made for); circumference grows about 0.9 cm per
// BMI unit (soft tissue; an estimate in line with the calf-circumference/BMI regressions of
// anthropometric surveys) and men have about 1.2 cm more at equal BMI (muscle mass). This
// gives 46-55 mm for the six subjects (BMI 18.9-23.1).
constexpr double kCalfRadiusAtBmi21M = 0.050;
constexpr double kCalfRadiusPerBmiM = 0.0015;
constexpr double kCalfRadiusSexOffsetM = 0.002;  // + for men, - for women

Subject table_entry(const char* name, char sex, int age, double height_m, double weight_kg,
                    double s1, double s2, std::array<double, 7> exp2, bool has_exp2) {
  Subject s;
  s.name = name;
  s.sex = sex;
  s.age_years = age;
  s.height_m = height_m;
  s.weight_kg = weight_kg;
  s.speed_exp1_path1_mps = s1;
  s.speed_exp1_path2_mps = s2;
  s.speeds_exp2_mps = exp2;
  s.has_exp2 = has_exp2;
  return s;
}

std::array<Subject, 6> make_subjects() {
  // Liu et al. 2023, Table I.
  std::array<Subject, 6> s = {
      table_entry("P1", 'M', 24, 1.70, 65, 1.02, 1.02, {0.75, 0.93, 0.94, 1.06, 1.10, 1.30, 1.40},
                  true),
      table_entry("P2", 'M', 23, 1.73, 69, 1.02, 1.02, {}, false),
      table_entry("P3", 'F', 24, 1.60, 50, 1.08, 1.06, {0.84, 0.97, 1.00, 1.07, 1.10, 1.37, 1.47},
                  true),
      table_entry("P4", 'M', 24, 1.72, 56, 1.03, 0.96, {}, false),
      table_entry("P5", 'M', 26, 1.70, 55, 1.00, 1.00, {}, false),
      table_entry("P6", 'F', 26, 1.64, 60, 0.82, 0.82, {0.74, 0.82, 0.97, 1.07, 1.19, 1.30, 1.39},
                  true),
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    derive_subject(s[i], static_cast<std::uint32_t>(1001 + i));
  }
  return s;
}

// Exp 2's seven self-selected speeds as fractions of the Exp 1 path 1 speed: the mean of
// P1, P3 and P6's ratios (Table I), for the presets, which have a preferred speed only.
constexpr std::array<double, 7> kExp2SpeedRatios = {0.805, 0.937, 1.010, 1.112,
                                                    1.183, 1.376, 1.476};

struct ImpairedGait {
  const char* name;
  char sex;
  int age_years;
  double height_m;
  double weight_kg;
  double preferred_speed_mps;
  double walk_ratio_factor;    // x the healthy walk ratio of the same height
  double step_width_per_leg;   // x leg length
  double stride_time_cv;       // published total
  double stride_length_cv;     // of the pelvis
  double step_width_sd_m;      // published total
  double pelvic_rotation_deg;  // amplitude
  double pelvic_obliquity_deg;
  double wander_sd_m;
  double stop_steps;
};

std::array<Subject, 3> make_impaired() {
  // Sources and the reasoning for each number: docs/simulation-parameters.md ("Impaired-gait
  // presets").
  constexpr std::array<ImpairedGait, 3> presets = {{
      // Older adult, 75-79 years (Hollman et al., Gait Posture 2011, normative older-adult
      // gait; Hausdorff et al. 1997 / Beauchet et al. 2009 variability).
      {"I1", 'F', 77, 1.60, 66, 0.90, 0.88, 0.15, 0.030, 0.030, 0.025, 3.5, 4.0, 0.04, 1.5},
      // Post-stroke, chronic hemiparesis, limited community ambulator (Perry et al., Stroke
      // 1995; Balasubramanian et al., Clin Biomech 2009).
      {"I2", 'M', 63, 1.74, 80, 0.65, 0.80, 0.20, 0.050, 0.050, 0.035, 5.0, 6.0, 0.05, 2.0},
      // Parkinsonian, mild to moderate, on medication (Hausdorff, Hum Mov Sci 2007; Morris et
      // al., Brain 1994: the stride-length deficit).
      {"I3", 'M', 69, 1.70, 72, 0.80, 0.78, 0.14, 0.040, 0.045, 0.025, 2.5, 3.0, 0.04, 2.0},
  }};
  std::array<Subject, 3> out;
  for (std::size_t i = 0; i < presets.size(); ++i) {
    const ImpairedGait& g = presets[i];
    std::array<double, 7> exp2{};
    for (std::size_t k = 0; k < exp2.size(); ++k)
      exp2[k] = g.preferred_speed_mps * kExp2SpeedRatios[k];
    Subject s = table_entry(g.name, g.sex, g.age_years, g.height_m, g.weight_kg,
                            g.preferred_speed_mps, g.preferred_speed_mps, exp2, true);
    derive_subject(s, static_cast<std::uint32_t>(2001 + i));
    // The group's walk ratio, not an individual draw about the healthy one.
    s.walk_ratio_m_per_spm = kWalkRatioPerHeight * s.height_m * g.walk_ratio_factor;
    s.step_width_m = g.step_width_per_leg * s.leg_length_m;
    s.stride_time_cv_total = g.stride_time_cv;
    s.stride_length_cv = g.stride_length_cv;
    s.step_width_sd_total_m = g.step_width_sd_m;
    s.pelvic_rotation_deg = g.pelvic_rotation_deg;
    s.pelvic_obliquity_deg = g.pelvic_obliquity_deg;
    s.wander_sd_m = g.wander_sd_m;
    s.stop_steps = g.stop_steps;
    out[i] = s;
  }
  return out;
}

}  // namespace

void derive_subject(Subject& s, std::uint32_t individual_seed) {
  s.leg_length_m = kLegLengthPerHeight * s.height_m;
  s.shank_length_m = (kKneeHeightPerHeight - kAnkleHeightPerHeight) * s.height_m;
  s.ankle_height_m = kAnkleHeightPerHeight * s.height_m;
  const double bmi = s.weight_kg / (s.height_m * s.height_m);
  s.calf_radius_m = kCalfRadiusAtBmi21M + kCalfRadiusPerBmiM * (bmi - 21.0) +
                    (s.sex == 'M' ? kCalfRadiusSexOffsetM : -kCalfRadiusSexOffsetM);
  s.step_width_m = kStepWidthPerLegLength * s.leg_length_m;

  // Individual traits: between-subject spread of the walk ratio is about 8 % (Sekiya &
  // Nagasaki 1998: SD 0.0005 on 0.0064); of the shank excursion and pelvic sway an estimate
  // of 5 % and 15 %. Clamped to two standard deviations.
  std::mt19937 rng(individual_seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto draw = [&](double sd) { return 1.0 + std::clamp(n01(rng), -2.0, 2.0) * sd; };
  s.walk_ratio_m_per_spm = kWalkRatioPerHeight * s.height_m * draw(0.08);
  s.shank_range_factor = draw(0.05);
  s.sway_factor = draw(0.15);
}

double Subject::speed_for_trial(std::string_view trial) const {
  if (trial == "path1") return speed_exp1_path1_mps;
  if (trial == "path2") return speed_exp1_path2_mps;
  if (trial.size() == 6 && trial.substr(0, 5) == "exp2-" && trial[5] >= '1' && trial[5] <= '7') {
    if (!has_exp2) {
      throw std::invalid_argument("subject " + name + " has no Exp 2 speeds (only P1, P3, P6)");
    }
    return speeds_exp2_mps[static_cast<std::size_t>(trial[5] - '1')];
  }
  throw std::invalid_argument("speed.trial = '" + std::string(trial) +
                              "': allowed path1, path2, exp2-1 .. exp2-7");
}

const std::array<Subject, 6>& paper_subjects() {
  static const std::array<Subject, 6> subjects = make_subjects();
  return subjects;
}

const std::array<Subject, 3>& impaired_subjects() {
  static const std::array<Subject, 3> subjects = make_impaired();
  return subjects;
}

const std::vector<std::string>& subject_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Subject& s : paper_subjects()) n.push_back(s.name);
    for (const Subject& s : impaired_subjects()) n.push_back(s.name);
    return n;
  }();
  return names;
}

const Subject& subject_by_name(std::string_view name) {
  std::string upper(name);
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const Subject& s : paper_subjects()) {
    if (s.name == upper) return s;
  }
  for (const Subject& s : impaired_subjects()) {
    if (s.name == upper) return s;
  }
  std::string allowed;
  for (const std::string& n : subject_names()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw std::invalid_argument("subject '" + std::string(name) + "': allowed " + allowed);
}

}  // namespace canefollow::sim
