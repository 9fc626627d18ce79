// The rows of fusion.* (leg state fusion, the person tracker, the per-leg Kalman filter).
#include <algorithm>
#include <string>
#include <vector>

#include "config_params.hpp"

namespace canefollow::config_detail {

void add_fusion_params(Table<Config>& t) {
  using Owner = Config;
  const Table<Config> rows{
      CF_PARAM(fusion.delta1_ms, in_range(1, 10000),
               "eq. 10 delta1: a leg unseen this long means the user has stopped, ms"),
      CF_PARAM(fusion.delta2_ms, in_range(1, 10000),
               "eq. 10 delta2: the last two detections this close allow extrapolation, ms"),
      CF_PARAM(fusion.standing_width_m, from_below(0, 1),
               "eq. 10 d: lateral distance of the legs of a standing user, m"),
      CF_PARAM(fusion.joint_solve, any_value(),
               "one pose solve per leg over all corners of all cameras (auto: improved)"),
      CF_PARAM(fusion.circular_mean, any_value(),
               "circular instead of arithmetic angle means, eqs. 8 and 11 (auto: improved)"),
      CF_PARAM(fusion.reject_flip, any_value(),
               "reject the wrong one of the two IPPE pose solutions (auto: improved)"),
      CF_PARAM(fusion.kalman, any_value(),
               "per-leg constant-velocity Kalman filter instead of the eq. 10 rule table "
               "(auto: improved)"),
      CF_PARAM(fusion.odom_tracker, any_value(),
               "track the person in the odom frame (wheel odometry) with a constant-velocity "
               "Kalman filter instead of low-passing P_hc in the body frame (auto: improved)"),
      CF_PARAM(fusion.heading_from_walking, any_value(),
               "the person's heading is their walking direction (from the tracker's velocity) "
               "rather than the calf yaw, which swings with gait (auto: improved)"),
      CF_PARAM(fusion.track_ankles, any_value(),
               "the person tracker follows the midpoint of the ankles (each calf axis followed "
               "down by person.ankle_below_tag_m) instead of the calves at tag height, which "
               "lead the body by the knee's flexion (auto: improved)"),
      CF_PARAM(fusion.legs_in_odom, any_value(),
               "run the per-leg Kalman filters in the odom frame (wheel odometry), where a "
               "planted foot stands still, instead of the body frame; only with "
               "fusion.kalman and fusion.odom_tracker (auto: improved)"),
      CF_PARAM(fusion.single_leg, any_value(),
               "bench Test 2 only: P_hc is the left leg's state (a single tag on a fixture) "
               "instead of the midpoint of the legs (eq. 11)"),
      CF_PARAM(fusion.tracker.accel_noise_mps2, in_range(0.001, 100),
               "tracker: white-acceleration process noise, m/s^2"),
      CF_PARAM(fusion.tracker.meas_noise_m, in_range(0.0001, 10),
               "tracker: per-axis noise of one P_hc fix about the body's path, m"),
      CF_PARAM(fusion.tracker.gate_m, in_range(0.01, 10),
               "tracker: fixes further than this from the prediction are rejected, m"),
      CF_PARAM(fusion.tracker.reinit_after_gated, in_range(1, 10000),
               "tracker: this many rejected fixes in a row restart the track"),
      CF_PARAM(fusion.tracker.heading_min_speed_mps, in_range(0, 5),
               "tracker: below this speed the heading is the low-passed calf yaw, m/s"),
      CF_PARAM(fusion.tracker.heading_full_speed_mps, in_range(0.01, 5),
               "tracker: from this speed on the heading is the walking direction, m/s"),
      CF_PARAM(fusion.tracker.stand_window_s, in_range(0.01, 10),
               "tracker: the person stands when every fix of this window is near the newest, s"),
      CF_PARAM(fusion.tracker.stand_distance_m, in_range(0.001, 1),
               "tracker: ... within this distance, m"),
      CF_PARAM(fusion.tracker.stand_tau_s, in_range(0.001, 10),
               "tracker: when standing, the estimate settles on the fixes with this time "
               "constant, s"),
      CF_PARAM(fusion.tracker.maneuver_tau_s, in_range(0.001, 10),
               "tracker: time constant of the innovations' running mean, s"),
      CF_PARAM(fusion.tracker.maneuver_bias_m, in_range(0.001, 1),
               "tracker: a running mean beyond this is a manoeuvre (start, stop), m"),
      CF_PARAM(fusion.tracker.maneuver_gain, in_range(1, 1000),
               "tracker: process noise factor during a manoeuvre"),
      CF_PARAM(fusion.tracker.yaw_tau_s, in_range(0.001, 10),
               "tracker: time constant of the calf-yaw low-pass, s"),
      CF_PARAM(fusion.tracker.heading_lead_s, in_range(0, 2),
               "tracker: the walking direction is led by the heading's rate times this (the "
               "smooth track lags a turn), s"),
      CF_PARAM(fusion.tracker.heading_calf_band_deg, in_range(0, 90),
               "tracker: the heading is held within this of the calves' low-passed yaw (the "
               "walking direction lags a tight turn; 0: off), deg"),
      CF_PARAM(fusion.tracker.heading_calf_tau_s, in_range(0.001, 10),
               "tracker: time constant of the calves' yaw low-pass that bounds the heading, s"),
      CF_PARAM(fusion.tracker.feet_window_s, in_range(0, 1),
               "tracker: the track's speed is capped by the faster foot's speed over this "
               "window, both legs seen (0: off), s"),
      CF_PARAM(fusion.tracker.feet_speed_gain, in_range(0.1, 10), "tracker: ... times this factor"),
      CF_PARAM(fusion.tracker.plant_window_s, in_range(0, 1),
               "tracker: both feet still in the odom frame over this window hold the track "
               "(velocity zero, position pulled to the ankles; 0: off), s"),
      CF_PARAM(fusion.tracker.plant_distance_m, in_range(0.001, 0.2),
               "tracker: ... each foot within this distance of its newest detection, m"),
      CF_PARAM(fusion.tracker.plant_tau_s, in_range(0.001, 10),
               "tracker: ... the position is pulled to the ankles with this time constant, s"),
      CF_PARAM(fusion.tracker.coast_after_s, in_range(0, 10),
               "tracker: without fixes the track extrapolates its velocity this long, then "
               "the velocity decays (0: off, constant velocity), s"),
      CF_PARAM(fusion.tracker.coast_tau_s, in_range(0.001, 10),
               "tracker: ... with this time constant, s"),
      CF_PARAM(fusion.max_leg_tilt_deg, above_up_to(0, 90),
               "reject_flip: a pose solution that tilts the calf more than this from upright "
               "is the wrong one, deg"),
      CF_PARAM(fusion.leg_consistency, any_value(),
               "reject outliers inside the detection region: a tag on the other leg's position "
               "goes to that leg, a tag disagreeing with its leg's joint solve is dropped, a "
               "re-acquired leg must be where its foot can have moved (auto: improved)"),
      CF_PARAM(fusion.min_leg_separation_m, in_range(0, 0.5),
               "leg_consistency: a tag whose leg fix lies nearer the other leg than this is "
               "the other leg's (0: off), m"),
      CF_PARAM(fusion.max_tag_residual_px, in_range(0, 100),
               "leg_consistency: a tag whose corners' RMS reprojection error at its leg's joint "
               "solve exceeds this is dropped (0: off), px"),
      CF_PARAM(fusion.kf.accel_noise_mps2, in_range(0.001, 1000),
               "white-acceleration process noise of x and y, m/s^2"),
      CF_PARAM(fusion.kf.yaw_accel_noise_radps2, in_range(0.001, 10000),
               "white-acceleration process noise of theta, rad/s^2"),
      CF_PARAM(fusion.kf.meas_noise_m, in_range(0.00001, 1),
               "per-axis position noise of one leg fix, m"),
      CF_PARAM(fusion.kf.meas_noise_deg, in_range(0.01, 90), "heading noise of one leg fix, deg"),
      CF_PARAM(fusion.kf.gate_chi2, in_range(0.1, 1000),
               "chi-square innovation gate (3 dof; 16.27 is p = 0.001)"),
      CF_PARAM(fusion.kf.max_predict_s, in_range(0.001, 10),
               "beyond this without a fix a leg is held, not extrapolated, s"),
      CF_PARAM(fusion.kf.coast_tau_s, in_range(0, 10),
               "without fixes the predicted velocity decays with this time constant (0: "
               "constant velocity); in the odom frame an unseen swinging foot is about to land "
               "and a planted one stays put, s"),
      CF_PARAM(fusion.kf.reinit_after_gated, in_range(1, 10000),
               "this many gated (rejected) fixes in a row restart the leg's track"),
      CF_PARAM(fusion.kf.max_leg_speed_mps, in_range(0, 20),
               "leg_consistency: a leg re-acquired after max_predict_s must lie within this "
               "speed times its time unseen of where it was last (0: off), m/s"),
  };
  t.insert(t.end(), rows.begin(), rows.end());
}

}  // namespace canefollow::config_detail
