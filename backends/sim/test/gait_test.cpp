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

struct Walk {
  Path path;
  Person person;
  explicit Walk(double length_m, std::uint64_t seed = 1)
      : path({PathSegment{"straight", PathSegment::Type::kLine, length_m, 0, 0, 0}}, Pose2{}),
        person(reference_subject(), path, PersonOptions{}, seed) {}
};

// Sagittal angles of one leg (deg): the thigh and the shank from the vertical (+ when the
// distal end is ahead), the knee's flexion, on a straight path along +x.
struct SagittalAngles {
  double thigh_deg = 0.0;
  double shank_deg = 0.0;
  double knee_flexion_deg = 0.0;
  double hip_knee_m = 0.0;  // in the sagittal plane
};

SagittalAngles sagittal(const LegState& ls) {
  const Vec3& h = ls.p_world_hip;
  const Vec3& k = ls.p_world_knee;
  const Vec3& a = ls.p_world_ankle;
  SagittalAngles s;
  s.thigh_deg = rad_to_deg(std::atan2(k.x() - h.x(), h.z() - k.z()));
  s.shank_deg = rad_to_deg(std::atan2(a.x() - k.x(), k.z() - a.z()));
  s.knee_flexion_deg = s.thigh_deg - s.shank_deg;
  s.hip_knee_m = std::hypot(k.x() - h.x(), k.z() - h.z());
  return s;
}

TEST(Person, TheKneeIsWhereARigidThighAndShankPutItBetweenHipAndAnkle) {
  Walk w(200.0);
  const double dt = 0.002;
  for (int i = 0; i < 3000; ++i) w.person.step(dt, 1.0);
  const Subject& subj = w.person.subject();
  // Winter 2009 Fig. 4.1 for the 1.70 m subject: thigh = hip 0.530 H - knee 0.285 H =
  // 0.4165 m, shank = knee 0.285 H - ankle 0.039 H = 0.4182 m.
  const double thigh = 0.245 * 1.70;
  ASSERT_NEAR(subj.leg_length_m - subj.shank_length_m - subj.ankle_height_m, thigh, 1e-12);
  int bent = 0;
  int straight = 0;
  for (int i = 0; i < 5000; ++i) {
    w.person.step(dt, 1.0);
    for (const LegState& ls : w.person.state().legs) {
      const SagittalAngles s = sagittal(ls);
      ASSERT_NEAR(rad_to_deg(ls.shank_angle_rad), s.shank_deg, 1e-9);
      const double reach = std::hypot(ls.p_world_ankle.x() - ls.p_world_hip.x(),
                                      ls.p_world_hip.z() - ls.p_world_ankle.z());
      if (reach < thigh + subj.shank_length_m) {
        // The thigh keeps its length and the knee bends forward, never backward.
        EXPECT_NEAR(s.hip_knee_m, thigh, 1e-9);
        EXPECT_GE(s.knee_flexion_deg, -1e-6);
        ++bent;
      } else {
        // Out of reach (the real hip would sit a little lower): a straight leg on the
        // hip-ankle line.
        EXPECT_NEAR(s.knee_flexion_deg, 0.0, 1e-6);
        ++straight;
      }
    }
  }
  EXPECT_GT(bent, 5000);
  EXPECT_GT(straight, 500);
}

TEST(Person, SagittalAnglesOverAStrideAreThoseOfNormalGait) {
  for (const double v : {1.0, 1.3}) {
    Walk w(200.0);
    const double dt = 0.002;
    for (int i = 0; i < 3000; ++i) w.person.step(dt, v);
    const double beta = w.person.gait().stance_fraction;
    double shank_lo = 1e9;
    double shank_hi = -1e9;
    double shank_lo_phase = 0.0;
    double shank_hi_phase = 0.0;
    double swing_knee_max = 0.0;
    double loading_knee_max = 0.0;
    double stance_knee_min = 1e9;
    for (int i = 0; i < 5000; ++i) {
      w.person.step(dt, v);
      const PersonState& st = w.person.state();
      const SagittalAngles s = sagittal(st.legs[1]);  // the right leg: its phase is the stride's
      const double p = st.stride_phase;
      if (s.shank_deg < shank_lo) {
        shank_lo = s.shank_deg;
        shank_lo_phase = p;
      }
      if (s.shank_deg > shank_hi) {
        shank_hi = s.shank_deg;
        shank_hi_phase = p;
      }
      if (p > beta) swing_knee_max = std::max(swing_knee_max, s.knee_flexion_deg);
      if (p < 0.2) loading_knee_max = std::max(loading_knee_max, s.knee_flexion_deg);
      if (p > 0.2 && p < 0.4) stance_knee_min = std::min(stance_knee_min, s.knee_flexion_deg);
    }
    // spec/simulation.md: a shank range of about 65-75 deg, forward at heel strike, far back
    // at toe-off (measured: 72.6 deg at 1.0 m/s, 75.5 at 1.3).
    EXPECT_GT(shank_hi - shank_lo, 65.0) << v;
    EXPECT_LT(shank_hi - shank_lo, 77.0) << v;
    EXPECT_GT(shank_hi, 20.0) << v;
    EXPECT_LT(shank_lo, -40.0) << v;
    // The forward maximum from late swing to heel strike (measured 0.94-0.97), the backward
    // minimum around toe-off (0.62-0.66).
    EXPECT_TRUE(shank_hi_phase > 0.85 || shank_hi_phase < 0.05) << v << " " << shank_hi_phase;
    EXPECT_NEAR(shank_lo_phase, beta, 0.08) << v;
    // Knee (Perry & Burnfield 2010; Winter 2009): about 60 deg of flexion in initial swing,
    // 15-20 deg at loading response, nearly straight in mid and terminal stance.
    EXPECT_GT(swing_knee_max, 50.0) << v;
    EXPECT_LT(swing_knee_max, 65.0) << v;
    EXPECT_GT(loading_knee_max, 10.0) << v;
    EXPECT_LT(loading_knee_max, 25.0) << v;
    EXPECT_LT(stance_knee_min, 5.0) << v;
  }
}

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
  // Hand-checked heel rise at 1.0 m/s for the 1.70 m reference subject (person_pose.cpp,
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
  // Standing: the hips at their full height, the legs straight on the hip-ankle line, so
  // the shank leans by the foot's fore-aft offset from the pelvis (at most 1 cm over 0.83 m:
  // 0.7 deg); the pelvis over the midpoint of the feet.
  for (const LegState& ls : s.legs) {
    EXPECT_NEAR(ls.p_world_hip.z(), reference_subject().leg_length_m, 1e-9);
    EXPECT_NEAR(ls.shank_angle_rad,
                std::atan2(ls.p_world_ankle.x() - ls.p_world_hip.x(),
                           ls.p_world_hip.z() - ls.p_world_ankle.z()),
                1e-9);
    EXPECT_LT(std::abs(ls.shank_angle_rad), deg_to_rad(1.0));
  }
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
