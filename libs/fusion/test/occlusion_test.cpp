// Eqs. 9-10: the rule table at its thresholds ([delta1, delta2] = [100, 60] ms, d = 0.20 m,
// spec/system.md section 3, item 5), and the constant-velocity Kalman filter's gate.
#include "canefollow/fusion/occlusion.hpp"

#include <gtest/gtest.h>

#include "canefollow/fusion/leg_kalman.hpp"

namespace canefollow {
namespace {

OcclusionParams paper_params() {
  return OcclusionParams{0.100, 0.060, 0.20, false};
}

// t_{k-1} = 1.95 s at (0.30, 0.50, 0.10), t_k = 2.00 s at (0.35, 0.52, 0.12): dT2 = 50 ms,
// k = (1.0 m/s, 0.4 m/s, 0.4 rad/s).
LegWindow moving_window() {
  LegWindow w;
  w.add(1.95, {0.30, 0.50, 0.10});
  w.add(2.00, {0.35, 0.52, 0.12});
  return w;
}

TEST(Occlusion, JustUnderDelta1ExtrapolatesFromTheNewestSample) {
  const Pose2 other{0.30, 0.35, 0.0};
  const LegStateResult r =
      compensate_missing_leg(Leg::kLeft, moving_window(), 2.0999, &other, paper_params());
  EXPECT_EQ(r.source, LegSource::kExtrapolated);
  // z(t_k) + k dT1 with dT1 = 99.9 ms: 0.35 + 1.0 * 0.0999, 0.52 + 0.4 * 0.0999, 0.12 + 0.4 *
  // 0.0999 (the paper's z(t_{k-1}) + k dT1 would give 0.3999 in x).
  EXPECT_NEAR(r.z.x, 0.4499, 1e-9);
  EXPECT_NEAR(r.z.y, 0.55996, 1e-9);
  EXPECT_NEAR(r.z.theta, 0.15996, 1e-9);
}

TEST(Occlusion, AtDelta1TheMissingLeftLegStandsBesideTheRightLegAtPlusD) {
  const Pose2 right{0.30, 0.35, 0.05};
  const LegStateResult r =
      compensate_missing_leg(Leg::kLeft, moving_window(), 2.100, &right, paper_params());
  EXPECT_EQ(r.source, LegSource::kStanding);
  EXPECT_DOUBLE_EQ(r.z.x, 0.30);
  EXPECT_DOUBLE_EQ(r.z.y, 0.55);  // 0.35 + d: the user's left leg is at +y (body y is left)
  EXPECT_DOUBLE_EQ(r.z.theta, 0.05);
}

TEST(Occlusion, AtDelta1TheMissingRightLegStandsBesideTheLeftLegAtMinusD) {
  // Also for side: left (user on the robot's right, negative y): the left leg is still +y.
  const Pose2 left{0.40, -0.35, 0.0};
  const LegStateResult r =
      compensate_missing_leg(Leg::kRight, moving_window(), 2.100, &left, paper_params());
  EXPECT_EQ(r.source, LegSource::kStanding);
  EXPECT_DOUBLE_EQ(r.z.y, -0.55);
}

TEST(Occlusion, AtDelta1WithTheOtherLegAlsoMissingHoldsItsOwnLastState) {
  const LegStateResult r =
      compensate_missing_leg(Leg::kLeft, moving_window(), 2.100, nullptr, paper_params());
  EXPECT_EQ(r.source, LegSource::kHeld);
  EXPECT_DOUBLE_EQ(r.z.x, 0.35);
}

TEST(Occlusion, SampleGapJustUnderDelta2ExtrapolatesAndAtDelta2Holds) {
  LegWindow under;  // dT2 = 59.9 ms
  under.add(1.0, {0.0, 0.5, 0.0});
  under.add(1.0599, {0.0599, 0.5, 0.0});
  const LegStateResult a =
      compensate_missing_leg(Leg::kLeft, under, 1.1099, nullptr, paper_params());
  EXPECT_EQ(a.source, LegSource::kExtrapolated);
  EXPECT_NEAR(a.z.x, 0.1099, 1e-9);  // 1 m/s for dT1 = 50 ms from 0.0599 m
  LegWindow at;                      // dT2 = 60 ms (1.06 - 1.0 rounds to 60.00000000000005 ms)
  at.add(1.0, {0.0, 0.5, 0.0});
  at.add(1.06, {0.06, 0.5, 0.0});
  const LegStateResult b = compensate_missing_leg(Leg::kLeft, at, 1.11, nullptr, paper_params());
  EXPECT_EQ(b.source, LegSource::kHeld);
  EXPECT_DOUBLE_EQ(b.z.x, 0.06);  // z(t_k), not the paper's z(t_{k-1})
}

TEST(Occlusion, OnePastDetectionIsHeldAndNoneIsLost) {
  LegWindow one;
  one.add(1.0, {0.2, 0.4, 0.1});
  const LegStateResult a = compensate_missing_leg(Leg::kLeft, one, 1.01, nullptr, paper_params());
  EXPECT_EQ(a.source, LegSource::kHeld);
  EXPECT_DOUBLE_EQ(a.z.x, 0.2);
  const LegStateResult b =
      compensate_missing_leg(Leg::kLeft, LegWindow{}, 1.01, nullptr, paper_params());
  EXPECT_EQ(b.source, LegSource::kLost);
}

TEST(Occlusion, WrappedSlopeAcrossPiOnlyWhenAsked) {
  LegWindow w;  // theta from 179 deg to -179 deg in 10 ms: +2 deg, not -358 deg
  w.add(1.00, {0.0, 0.5, deg_to_rad(179.0)});
  w.add(1.01, {0.0, 0.5, deg_to_rad(-179.0)});
  OcclusionParams p = paper_params();
  p.wrap_angles = true;
  const LegStateResult r = compensate_missing_leg(Leg::kLeft, w, 1.02, nullptr, p);
  EXPECT_NEAR(rad_to_deg(r.z.theta), -177.0, 1e-9);
}

TEST(LegKalman, GatesAJumpAndRestartsAfterTooManyGatedFixes) {
  KalmanConfig cfg;  // gate 16.27, meas noise 4 mm, reinit after 6
  LegKalman kf(cfg);
  const double dt = 1.0 / 120.0;
  double t = 0.0;
  for (int i = 0; i < 60; ++i, t += dt) {
    kf.predict(t);
    kf.update(t, {0.3 + 1.0 * t, 0.5, 0.0});
  }
  EXPECT_NEAR(kf.velocity().x(), 1.0, 0.02);  // converged on the 1 m/s track
  // A 0.3 m jump: innovation ~75 sigma of the 4 mm measurement noise, far beyond the gate.
  for (int i = 0; i < cfg.reinit_after_gated - 1; ++i, t += dt) {
    kf.predict(t);
    EXPECT_EQ(kf.update(t, {0.6 + 1.0 * t, 0.5, 0.0}), LegKalman::UpdateResult::kGated) << i;
  }
  kf.predict(t);
  EXPECT_EQ(kf.update(t, {0.6 + 1.0 * t, 0.5, 0.0}), LegKalman::UpdateResult::kInitialised);
  EXPECT_NEAR(kf.state().x, 0.6 + 1.0 * t, 1e-12);
}

/// One second of fixes of a leg moving at 1 m/s along x at 120 Hz; returns the last fix's time.
double track_one_metre_per_second(LegKalman& kf) {
  const double dt = 1.0 / 120.0;
  double t = 0.0;
  for (int i = 0; i < 120; ++i, t += dt) {
    kf.predict(t);
    kf.update(t, {1.0 * t, 0.5, 0.0});
  }
  return t - dt;
}

TEST(LegKalman, PredictionStopsAtTheHorizon) {
  KalmanConfig cfg;
  cfg.max_predict_s = 0.2;
  cfg.coast_tau_s = 0.0;  // constant velocity
  LegKalman kf(cfg);
  const double t_last = track_one_metre_per_second(kf);
  kf.predict(t_last + 1.0);
  // Extrapolated at 1 m/s for 0.2 s only, not 1 s.
  EXPECT_NEAR(kf.state().x, t_last + 0.2, 0.01);
  EXPECT_TRUE(kf.beyond_horizon(t_last + 1.0));
}

TEST(LegKalman, CoastingVelocityDecaysAfterTwoMissedFrames) {
  KalmanConfig cfg;  // coast_tau_s 0.06 by default
  ASSERT_NEAR(cfg.coast_tau_s, 0.06, 1e-12);
  cfg.max_predict_s = 0.4;
  LegKalman kf(cfg);
  const double t_last = track_one_metre_per_second(kf);
  ASSERT_NEAR(kf.velocity().x(), 1.0, 1e-3);
  // 0.2 s without a fix: constant velocity for the first 1/60 s, then v decays with
  // tau = 0.06 s over the remaining 0.18333 s: x = x_last + 1/60 + 0.06 (1 - e^(-0.18333/0.06))
  // = x_last + 0.016667 + 0.057175 = x_last + 0.07384 (constant velocity: + 0.2).
  kf.predict(t_last + 0.2);
  EXPECT_NEAR(kf.state().x, t_last + 0.07384, 0.001);
  EXPECT_NEAR(kf.velocity().x(), std::exp(-0.18333 / 0.06), 0.002);  // 0.047 m/s
}

}  // namespace
}  // namespace canefollow
