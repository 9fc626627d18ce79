fusion:
  delta1_ms: 100.0
  delta2_ms: 60.0
  standing_width_m: 0.2
  joint_solve: auto
  circular_mean: auto
  reject_flip: auto
  kalman: auto
  odom_tracker: auto
  heading_from_walking: auto
  track_ankles: auto
  legs_in_odom: auto
  single_leg: false
  tracker:
    accel_noise_mps2: 0.12
    meas_noise_m: 0.18
    gate_m: 0.6
    reinit_after_gated: 12
    heading_min_speed_mps: 0.25
    heading_full_speed_mps: 0.5
    stand_window_s: 0.5
    stand_distance_m: 0.05
    stand_tau_s: 0.1
    maneuver_tau_s: 0.3
    maneuver_bias_m: 0.05
    maneuver_gain: 1.0
    yaw_tau_s: 0.4
  max_leg_tilt_deg: 50.0
  kf:
    accel_noise_mps2: 4.0
    yaw_accel_noise_radps2: 25.0
    meas_noise_m: 0.004
    meas_noise_deg: 3.0
    gate_chi2: 16.27
    max_predict_s: 0.4
    coast_tau_s: 0.06
    reinit_after_gated: 6
