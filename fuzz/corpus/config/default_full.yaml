method: improved
rate_hz: 120.0
align_ticks_to_frames: true
side: right
cameras:
  - name: cam0
    width: 640
    height: 480
    fx: 330.0
    fy: 330.0
    cx: 319.5
    cy: 239.5
    distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]
    X_body_cam:
      xyz_m: [0.08660254037844388, 0.049999999999999996, 0.3]
      rpy_deg: [-90.0, 0.0, -60.0]
  - name: cam1
    width: 640
    height: 480
    fx: 330.0
    fy: 330.0
    cx: 319.5
    cy: 239.5
    distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]
    X_body_cam:
      xyz_m: [6.123233995736766e-18, 0.1, 0.3]
      rpy_deg: [-90.0, 0.0, 0.0]
  - name: cam2
    width: 640
    height: 480
    fx: 330.0
    fy: 330.0
    cx: 319.5
    cy: 239.5
    distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]
    X_body_cam:
      xyz_m: [6.123233995736766e-18, -0.1, 0.3]
      rpy_deg: [-90.0, 0.0, 180.0]
  - name: cam3
    width: 640
    height: 480
    fx: 330.0
    fy: 330.0
    cx: 319.5
    cy: 239.5
    distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]
    X_body_cam:
      xyz_m: [0.08660254037844388, -0.049999999999999996, 0.3]
      rpy_deg: [-90.0, 0.0, -120.0]
tags:
  family: tag36h11
  size_m: 0.04
  left_ids: [0, 1]
  right_ids: [2, 3]
detector:
  decimate: 1.5
  blur_sigma: 0.0
  threads: 1
  refine_edges: true
  sharpening: 0.25
  max_hamming: 1
  min_decision_margin: 20.0
attachment:
  l_t_m: 0.0225
  d_t_m: 0.05
person:
  calf_radius_m: 0.05
  ankle_below_tag_m: 0.23
detection_region:
  x_m: [-0.4, 1.2]
  y_m: [0.1, 1.1]
  z_m: [0.1, 0.6]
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
filter:
  order: 2
  cutoff_hz: 6.0
control:
  target:
    x_m: 0.35
    y_m: 0.45
    theta_deg: 0.0
  pid_x:
    kp: 4.0
    ki: 4.0
    kd: 0.1
    d_cutoff_hz: 10.0
    i_limit: 2.0
    out_limit: 2.0
  pid_y:
    kp: 4.0
    ki: 4.0
    kd: 0.1
    d_cutoff_hz: 10.0
    i_limit: 1.5
    out_limit: 1.5
  pid_theta:
    kp: 1.5
    ki: 0.5
    kd: 0.05
    d_cutoff_hz: 10.0
    i_limit: 2.5
    out_limit: 2.5
  feedforward: auto
  latency_compensation: auto
  turn_coupling: auto
  latency_s: 0.045
limits:
  max_speed_mps: 2.0
  max_wz_radps: 2.5
  max_accel_mps2: 4.0
  max_alpha_radps2: 10.0
  max_jerk_mps3: 60.0
  max_angular_jerk_radps3: 150.0
  stop_decel_mps2: 1.5
base:
  wheel_radius_m: 0.076
  a_plus_b_m: 0.4
  max_wheel_radps: 48.0
  command_timeout_ms: 100
  serial:
    port: /dev/ttyACM0
    baud: 921600
safety:
  lost_timeout_s: 0.5
  reacquire_s: 0.5
  reacquire_max_gap_s: 0.1
  handle_force_limit_n: 120.0
  handle_force_release_n: 60.0
  link_timeout_s: 0.1
  link_giveup_s: 2.0
  resume_window_s: 3.0
  catchup_margin_mps: 0.5
health:
  frame_timeout_s: 0.5
  no_tags_timeout_s: 2.0
  leg_recent_s: 0.25
  max_range_m: 1.2
  view_margin_px: 20.0
