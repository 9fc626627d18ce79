// Gait and person model: the formulas at a hand-checked speed, and the kinematic behaviour
// of a long walk (advance at the commanded speed, planted stance feet, standing width).
#include "canefollow/sim/gait.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "canefollow/sim/person.hpp"

namespace canefollow::sim {
namespace {

Subject reference_subject() {
  Subject s = subject_by_name("P1");
  s.walk_ratio_m_per_spm = 0.0065;  // a round walk ratio for hand-checked numbers
  s.shank_range_factor = 1.0;
  return s;
}

TEST(Gait, CadenceStepLengthAndStanceAtOneMetrePerSecondMatchTheFormulas) {
  const GaitParameters g = gait_parameters(reference_subject(), 1.0);
  // Walk ratio W = 0.0065 m/(steps/min): C = sqrt(60 v / W) = sqrt(9230.8) = 96.08 steps/min,
  // L = sqrt(60 v W) = sqrt(0.39) = 0.6245 m, and L C / 60 = v.
  EXPECT_NEAR(g.cadence_steps_per_min, 96.08, 0.01);
  EXPECT_NEAR(g.step_length_m, 0.6245, 0.0001);
  EXPECT_NEAR(g.step_length_m * g.cadence_steps_per_min / 60.0, 1.0, 1e-9);
  EXPECT_NEAR(g.stride_time_s, 120.0 / 96.08, 0.001);
  // Stance (64.2 - 3.5 v) % = 60.7 %; each double support 10.7 %.
  EXPECT_NEAR(g.stance_fraction, 0.607, 1e-9);
  EXPECT_NEAR(g.double_support_fraction, 0.107, 1e-9);
  // Step width 0.13 x leg length = 0.13 x 0.53 x 1.70 m = 0.1171 m.
  EXPECT_NEAR(g.step_width_m, 0.1171, 0.0001);
}

TEST(Gait, ShankIsForwardAtHeelStrikeBackAtToeOffWithAboutSeventyDegreesRange) {
  const GaitParameters g = gait_parameters(reference_subject(), 1.3);
  // At the reference speed 1.3 m/s: +20 deg at heel strike, -50 deg at toe-off.
  EXPECT_NEAR(rad_to_deg(shank_angle_rad(0.0, g)), 20.0, 1e-6);
  EXPECT_NEAR(rad_to_deg(shank_angle_rad(g.stance_fraction, g)), -50.0, 1e-6);
  double lo = 1e9;
  double hi = -1e9;
  for (int i = 0; i < 1000; ++i) {
    const double a = rad_to_deg(shank_angle_rad(i / 1000.0, g));
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  // Terminal swing overshoots to 1.1 x 20 = 22 deg: range 72 deg (spec: 65-75).
  EXPECT_NEAR(hi - lo, 72.0, 0.5);
}

struct Walk {
  Path path;
  Person person;
  explicit Walk(double length_m, std::uint64_t seed = 1)
      : path({PathSegment{"straight", PathSegment::Type::kLine, length_m, 0, 0, 0}}, Pose2{}),
        person(reference_subject(), path, PersonOptions{}, seed) {}
};

TEST(Person, PelvisAdvancesAtTheCommandedMeanSpeed) {
  Walk w(500.0);
  const double dt = 0.002;
  for (int i = 0; i < 5000; ++i) w.person.step(dt, 1.2);  // 10 s to settle
  const double s0 = w.person.state().s_m;
  for (int i = 0; i < 25000; ++i) w.person.step(dt, 1.2);  // 50 s
  // 50 s x 1.2 m/s = 60 m; the step-frequency fluctuation averages out over strides.
  EXPECT_NEAR(w.person.state().s_m - s0, 60.0, 0.1);
}

TEST(Person, StanceAnkleStaysFixedUntilHeelOffThenRollsOverTheForefoot) {
  Walk w(100.0);
  const double dt = 0.002;
  for (int i = 0; i < 2000; ++i) w.person.step(dt, 1.0);
  const GaitParameters& g = w.person.gait();
  const Subject& subj = w.person.subject();
  // Hand-checked heel rise at 1.0 m/s for the 1.70 m reference subject (person.cpp,
  // gait.cpp): forefoot pivot d = 0.076 x 1.70 = 0.1292 m ahead of the ankle, ankle height
  // a = 0.039 x 1.70 = 0.0663 m; toe-off foot angle = the shank's back lean
  // 50 x (1.0 / 1.3)^0.25 = 46.83 deg plus 15 deg of plantarflexion = 61.83 deg. The ankle
  // rises by d sin(phi) - a (1 - cos(phi)) = 0.0789 m and moves forward by
  // d (1 - cos(phi)) + a sin(phi) = 0.1266 m by toe-off.
  EXPECT_NEAR(rad_to_deg(g.toe_off_foot_pitch_rad), 61.83, 0.01);
  EXPECT_NEAR(subj.height_m, 1.70, 1e-12);
  int fixed_checked = 0;
  int toe_offs = 0;
  std::array<Vec3, 2> flat{};
  std::array<bool, 2> have_flat{false, false};
  for (int i = 0; i < 5000; ++i) {
    const PersonState before = w.person.state();
    w.person.step(dt, 1.0);
    const PersonState& after = w.person.state();
    for (std::size_t leg = 0; leg < 2; ++leg) {
      const auto& a = before.legs[leg];
      const auto& b = after.legs[leg];
      if (a.stance && b.stance && b.foot_pitch_rad == 0.0) {
        // Foot flat: planted.
        EXPECT_LT((a.p_world_ankle - b.p_world_ankle).norm(), 1e-12);
        flat[leg] = b.p_world_ankle;
        have_flat[leg] = true;
        ++fixed_checked;
      }
      if (a.stance && !b.stance && have_flat[leg]) {
        // Toe-off: the last stance ankle against the flat-foot ankle (the last tick reaches
        // the toe-off angle to within about 1 deg: 2 mm).
        const Vec3 d = a.p_world_ankle - flat[leg];
        EXPECT_NEAR(d.x(), 0.1266, 0.005);  // the path runs along +x
        EXPECT_NEAR(d.z(), 0.0789, 0.005);
        // The swing leaves from there, moving: no jump between the ticks.
        EXPECT_LT((b.p_world_ankle - a.p_world_ankle).norm(), 0.01);
        EXPECT_GT(b.p_world_ankle.x(), a.p_world_ankle.x());
        ++toe_offs;
        have_flat[leg] = false;
      }
    }
  }
  EXPECT_GT(fixed_checked, 3000);  // the foot is flat for about 0.65 of a 61 % stance
  EXPECT_GE(toe_offs, 14);         // 10 s at 1.3 s per stride, both legs
}

TEST(Person, LegMidpointOscillatesAroundThePelvisByAboutHalfAStep) {
  Walk w(200.0);
  const double dt = 0.002;
  for (int i = 0; i < 3000; ++i) w.person.step(dt, 1.0);
  const double L = w.person.gait().step_length_m;
  double sum = 0.0;
  double lo = 1e9;
  double hi = -1e9;
  double max_ankle_gap = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    w.person.step(dt, 1.0);
    const PersonState& s = w.person.state();
    const Vec3 mid = 0.5 * (s.legs[0].p_world_ankle + s.legs[1].p_world_ankle);
    const double fore = mid.x() - s.X_world_pelvis.x;
    sum += fore;
    lo = std::min(lo, fore);
    hi = std::max(hi, fore);
    max_ankle_gap = std::max(max_ankle_gap,
                             std::abs(s.legs[0].p_world_ankle.x() - s.legs[1].p_world_ankle.x()));
  }
  // Midway between the feet in double support, the pelvis passes over the stance foot in
  // single support: the midpoint swings about +-L/4 around it, on average near zero.
  EXPECT_LT(std::abs(sum / n), 0.1 * L);
  EXPECT_GT(hi - lo, 0.3 * L);
  EXPECT_LT(hi - lo, 1.0 * L);
  // At heel strike the feet are one step length apart (+ step-length variability).
  EXPECT_NEAR(max_ankle_gap, L, 0.15 * L);
}

TEST(Person, StandsWithFeetStepWidthApartAfterStopping) {
  Walk w(100.0);
  const double dt = 0.002;
  for (int i = 0; i < 5000; ++i) w.person.step(dt, 1.0);
  for (int i = 0; i < 2000; ++i) w.person.step(dt, 0.0);  // 4 s: stop within about a step
  const PersonState& s = w.person.state();
  EXPECT_EQ(s.mode, PersonMode::kStanding);
  const Vec3 d = s.legs[0].p_world_ankle - s.legs[1].p_world_ankle;
  // Straight path along +x: left foot at +w/2, right at -w/2, side by side. Width SD of
  // the model is 1.5 cm: 3 SD tolerance.
  EXPECT_NEAR(d.y(), reference_subject().step_width_m, 0.045);
  EXPECT_NEAR(d.x(), 0.0, 0.01);
  // Standing: shanks vertical, the pelvis over the midpoint of the feet.
  EXPECT_NEAR(s.legs[0].shank_angle_rad, 0.0, 1e-9);
  EXPECT_NEAR(0.5 * (s.legs[0].p_world_ankle.x() + s.legs[1].p_world_ankle.x()), s.X_world_pelvis.x,
              0.01);
}

TEST(Person, EndsStandingAtTheEndOfThePath) {
  Walk w(20.0);
  const double dt = 0.002;
  for (int i = 0; i < 20000 && !w.person.finished(); ++i) w.person.step(dt, 1.0);
  EXPECT_TRUE(w.person.finished());
  EXPECT_NEAR(w.person.state().s_m, 20.0, 0.01);
}

TEST(Person, AttachmentIsAtTagHeightWhenTheShankIsVertical) {
  Walk w(20.0);
  // Standing at the start: shanks vertical, attachment at 0.30 m above the level floor.
  EXPECT_NEAR(w.person.state().legs[1].X_world_leg.translation().z(), 0.30, 1e-12);
  EXPECT_NEAR(w.person.calf_axis_at_height(LegSide::kLeft, 0.30).translation().z(), 0.30, 1e-12);
}

}  // namespace
}  // namespace canefollow::sim
