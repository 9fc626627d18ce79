# canefollow robot configuration (docs/configuration.md).
# A file may give any subset of these keys; the others keep their defaults.
# A `cameras` list replaces the default cameras; each camera gives every key.

method: improved  # the whole pipeline's method: paper (as published) or improved (the project's); the finer `auto` switches follow it (allowed: paper, improved)
rate_hz: 120.0  # control and camera rate (paper: 120), Hz (allowed: [10, 1000])
align_ticks_to_frames: true  # shift the loop's tick phase (by 0.3 periods, at most once a second) while a free-running camera's frames arrive on the tick, none on one tick and two on the next (allowed: true, false)
side: right  # which side of the user the robot walks on; left mirrors y of the target and of the detection region (allowed: right, left)
cameras:  # the cameras, each with the keys cameras[].* below (allowed: 1 to 16, names unique)
  - name: cam0  # unique name of the camera, used in logs (allowed: not empty)
    width: 640  # image width, px (allowed: [8, 8192], at least 8 px after detector.decimate)
    height: 480  # image height, px (allowed: [8, 8192], at least 8 px after detector.decimate)
    fx: 330.0  # focal length along x, px (allowed: [1, 1e+05])
    fy: 330.0  # focal length along y, px (allowed: [1, 1e+05])
    cx: 319.5  # principal point x, px (allowed: [0, width))
    cy: 239.5  # principal point y, px (allowed: [0, height))
    distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]  # OpenCV distortion coefficients (allowed: each in [-100, 100])
    X_body_cam:  # the mount: pose of the camera in the body frame
      xyz_m: [0.08660254037844388, 0.049999999999999996, 0.3]  # position of the optical centre in the body frame, m (allowed: each in [-2, 2])
      rpy_deg: [-90.0, 0.0, -60.0]  # orientation [roll, pitch, yaw] of the camera frame (OpenCV: x right, y down, z forward) in the body frame, R = Rz(yaw) Ry(pitch) Rx(roll), deg (allowed: each in [-360, 360])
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
tags:  # the AprilTags on the calves
  family: tag36h11  # AprilTag family (allowed: one of: tag36h11, tag25h9, tag16h5, tagCircle21h7, tagCircle49h12, tagStandard41h12, tagStandard52h13, tagCustom48h12)
  size_m: 0.04  # edge of the tag's black square (the AprilTag library's tagsize), m (allowed: [0.005, 1])
  left_ids: [0, 1]  # ids of t0, t1 on the left calf (eqs. 3-4) (allowed: 2 distinct ids >= 0, none in tags.right_ids)
  right_ids: [2, 3]  # ids of t2, t3 on the right calf (eqs. 3-4) (allowed: 2 distinct ids >= 0, none in tags.left_ids)
detector:  # AprilTag 3 detector settings
  decimate: 1.5  # apriltag quad_decimate: quads are found in an image decimated by this factor (allowed: [1, 8])
  blur_sigma: 0.0  # apriltag quad_sigma: Gaussian blur of the segmentation image (the wrapper refuses the library's negative sharpening), px (allowed: [0, 10])
  threads: 1  # apriltag nthreads (allowed: [1, 64])
  refine_edges: true  # apriltag refine_edges: snap the quad edges to strong gradients (allowed: true, false)
  sharpening: 0.25  # apriltag decode_sharpening (allowed: [0, 10])
  max_hamming: 1  # detections with more corrected bits are dropped, bits (allowed: [0, 2])
  min_decision_margin: 20.0  # detections with a lower decision margin are dropped (allowed: [0, 255])
attachment:  # the tag attachment on each calf (eqs. 3-4)
  l_t_m: 0.0225  # eqs. 3-4 l_t: attachment size, m (allowed: [0.001, 0.2])
  d_t_m: 0.05  # eqs. 3-4 d_t: attachment size, m (allowed: [0.001, 0.2])
person:  # the user (eqs. 3-4)
  calf_radius_m: 0.05  # eqs. 3-4 l_l: calf radius at tag height, m (allowed: [0.01, 0.2])
  ankle_below_tag_m: 0.23  # fusion.track_ankles: distance along the calf axis from the tag attachment down to the ankle joint (tag height minus ankle height), m (allowed: [0.01, 1])
detection_region:  # the box R1 in the body frame (eq. 2)
  x_m: [-0.4, 1.2]  # eq. 2 region R1 along body x: tags outside are dropped, m (allowed: min <= max, each in [-5, 5])
  y_m: [0.1, 1.1]  # R1 along body y, for side right (mirrored for side left), m (allowed: min <= max, each in [-5, 5])
  z_m: [0.1, 0.6]  # R1 along body z, m (allowed: min <= max, each in [-5, 5])
fusion:  # leg state fusion and occlusion compensation (eqs. 5-10)
  delta1_ms: 100.0  # eq. 10 delta1: a leg unseen this long means the user has stopped, ms (allowed: [1, 10000])
  delta2_ms: 60.0  # eq. 10 delta2: the last two detections this close allow extrapolation, ms (allowed: [1, 10000])
  standing_width_m: 0.2  # eq. 10 d: lateral distance of the legs of a standing user, m (allowed: [0, 1))
  joint_solve: auto  # one pose solve per leg over all corners of all cameras (auto: improved) (allowed: auto, on, off)
  circular_mean: auto  # circular instead of arithmetic angle means, eqs. 8 and 11 (auto: improved) (allowed: auto, on, off)
  reject_flip: auto  # reject the wrong one of the two IPPE pose solutions (auto: improved) (allowed: auto, on, off)
  kalman: auto  # per-leg constant-velocity Kalman filter instead of the eq. 10 rule table (auto: improved) (allowed: auto, on, off)
  odom_tracker: auto  # track the person in the odom frame (wheel odometry) with a constant-velocity Kalman filter instead of low-passing P_hc in the body frame (auto: improved) (allowed: auto, on, off)
  heading_from_walking: auto  # the person's heading is their walking direction (from the tracker's velocity) rather than the calf yaw, which swings with gait (auto: improved) (allowed: auto, on, off)
  track_ankles: auto  # the person tracker follows the midpoint of the ankles (each calf axis followed down by person.ankle_below_tag_m) instead of the calves at tag height, which lead the body by the knee's flexion (auto: improved) (allowed: auto, on, off)
  legs_in_odom: auto  # run the per-leg Kalman filters in the odom frame (wheel odometry), where a planted foot stands still, instead of the body frame; only with fusion.kalman and fusion.odom_tracker (auto: improved) (allowed: auto, on, off)
  single_leg: false  # bench Test 2 only: P_hc is the left leg's state (a single tag on a fixture) instead of the midpoint of the legs (eq. 11) (allowed: true, false)
  tracker:
    accel_noise_mps2: 0.12  # tracker: white-acceleration process noise, m/s^2 (allowed: [0.001, 100])
    meas_noise_m: 0.18  # tracker: per-axis noise of one P_hc fix about the body's path, m (allowed: [1e-04, 10])
    gate_m: 0.6  # tracker: fixes further than this from the prediction are rejected, m (allowed: [0.01, 10])
    reinit_after_gated: 12  # tracker: this many rejected fixes in a row restart the track (allowed: [1, 10000])
    heading_min_speed_mps: 0.25  # tracker: below this speed the heading is the low-passed calf yaw, m/s (allowed: [0, 5])
    heading_full_speed_mps: 0.5  # tracker: from this speed on the heading is the walking direction, m/s (allowed: [0.01, 5])
    stand_window_s: 0.5  # tracker: the person stands when every fix of this window is near the newest, s (allowed: [0.01, 10])
    stand_distance_m: 0.05  # tracker: ... within this distance, m (allowed: [0.001, 1])
    stand_tau_s: 0.1  # tracker: when standing, the estimate settles on the fixes with this time constant, s (allowed: [0.001, 10])
    maneuver_tau_s: 0.3  # tracker: time constant of the innovations' running mean, s (allowed: [0.001, 10])
    maneuver_bias_m: 0.05  # tracker: a running mean beyond this is a manoeuvre (start, stop), m (allowed: [0.001, 1])
    maneuver_gain: 1.0  # tracker: process noise factor during a manoeuvre (allowed: [1, 1000])
    yaw_tau_s: 0.4  # tracker: time constant of the calf-yaw low-pass, s (allowed: [0.001, 10])
  max_leg_tilt_deg: 50.0  # reject_flip: a pose solution that tilts the calf more than this from upright is the wrong one, deg (allowed: (0, 90])
  kf:  # the per-leg Kalman filter (fusion.kalman)
    accel_noise_mps2: 4.0  # white-acceleration process noise of x and y, m/s^2 (allowed: [0.001, 1000])
    yaw_accel_noise_radps2: 25.0  # white-acceleration process noise of theta, rad/s^2 (allowed: [0.001, 10000])
    meas_noise_m: 0.004  # per-axis position noise of one leg fix, m (allowed: [1e-05, 1])
    meas_noise_deg: 3.0  # heading noise of one leg fix, deg (allowed: [0.01, 90])
    gate_chi2: 16.27  # chi-square innovation gate (3 dof; 16.27 is p = 0.001) (allowed: [0.1, 1000])
    max_predict_s: 0.4  # beyond this without a fix a leg is held, not extrapolated, s (allowed: [0.001, 10])
    coast_tau_s: 0.06  # without fixes the predicted velocity decays with this time constant (0: constant velocity); in the odom frame an unseen swinging foot is about to land and a planted one stays put, s (allowed: [0, 10])
    reinit_after_gated: 6  # this many gated (rejected) fixes in a row restart the leg's track (allowed: [1, 10000])
filter:  # the Butterworth low-pass on P_hc (eq. 11 output)
  order: 2  # order of the Butterworth low-pass on P_hc (allowed: [1, 8])
  cutoff_hz: 6.0  # cutoff of the Butterworth low-pass on P_hc (the paper's 100 Hz at 120 Hz is above Nyquist), Hz (allowed: [0.1, rate_hz / 2))
control:  # the following controller
  target:  # the following rule: the person's pose in the body frame
    x_m: 0.35  # following rule: the person's x in the body frame, m (allowed: [-2, 2])
    y_m: 0.45  # following rule: the person's y, for side right (mirrored for left), m (allowed: [-2, 2])
    theta_deg: 0.0  # following rule: the person's heading, for side right (mirrored for left), deg (allowed: [-180, 180])
  pid_x:  # vx from the x error
    kp: 4.0  # proportional gain, m/s per m (allowed: [0, 100])
    ki: 4.0  # integral gain, m/s per m s (allowed: [0, 100])
    kd: 0.1  # derivative gain, m/s per m/s (allowed: [0, 10])
    d_cutoff_hz: 10.0  # cutoff of the first-order filter on the derivative, Hz (allowed: [0.1, rate_hz / 2))
    i_limit: 2.0  # cap on |integral contribution| (anti-windup), m/s (allowed: [0, 10])
    out_limit: 2.0  # cap on |output|, m/s (allowed: [0.01, 10])
  pid_y:  # vy from the y error
    kp: 4.0  # proportional gain, m/s per m (allowed: [0, 100])
    ki: 4.0  # integral gain, m/s per m s (allowed: [0, 100])
    kd: 0.1  # derivative gain, m/s per m/s (allowed: [0, 10])
    d_cutoff_hz: 10.0  # cutoff of the first-order filter on the derivative, Hz (allowed: [0.1, rate_hz / 2))
    i_limit: 1.5  # cap on |integral contribution| (anti-windup), m/s (allowed: [0, 10])
    out_limit: 1.5  # cap on |output|, m/s (allowed: [0.01, 10])
  pid_theta:  # wz from the heading error
    kp: 1.5  # proportional gain, rad/s per rad (allowed: [0, 100])
    ki: 0.5  # integral gain, rad/s per rad s (allowed: [0, 100])
    kd: 0.05  # derivative gain, rad/s per rad/s (allowed: [0, 10])
    d_cutoff_hz: 10.0  # cutoff of the first-order filter on the derivative, Hz (allowed: [0.1, rate_hz / 2))
    i_limit: 2.5  # cap on |integral contribution| (anti-windup), rad/s (allowed: [0, 10])
    out_limit: 2.5  # cap on |output|, rad/s (allowed: [0.01, 10])
  feedforward: auto  # feed the person's estimated velocity forward (auto: improved) (allowed: auto, on, off)
  latency_compensation: auto  # predict the person to when the command takes effect (auto: improved) (allowed: auto, on, off)
  turn_coupling: auto  # account for the shift that turning puts on the person (auto: improved) (allowed: auto, on, off)
  latency_s: 0.045  # latency compensation: command to wheel response, s (allowed: [0, 1])
limits:  # motion limits, whatever the estimator says
  max_speed_mps: 2.0  # cap on |(vx, vy)|, m/s (allowed: [0.01, 5])
  max_wz_radps: 2.5  # cap on |wz|, rad/s (allowed: [0.01, 20])
  max_accel_mps2: 4.0  # cap on the linear acceleration, m/s^2 (allowed: [0.01, 20])
  max_alpha_radps2: 10.0  # cap on the angular acceleration, rad/s^2 (allowed: [0.01, 100])
  max_jerk_mps3: 60.0  # cap on the linear jerk, m/s^3 (allowed: [0.1, 1000])
  max_angular_jerk_radps3: 150.0  # cap on the angular jerk, rad/s^3 (allowed: [0.1, 10000])
  stop_decel_mps2: 1.5  # deceleration of the controlled stop (person lost or stopped), m/s^2 (allowed: [0.01, limits.max_accel_mps2])
base:  # the Mecanum base (eq. 12)
  wheel_radius_m: 0.076  # eq. 12 r: Mecanum wheel radius, m (allowed: [0.01, 1])
  a_plus_b_m: 0.4  # eq. 12 a + b: half wheelbase plus half track, m (allowed: [0.05, 5])
  max_wheel_radps: 48.0  # cap on each wheel's speed, rad/s (allowed: [0.1, 1000])
  command_timeout_ms: 100  # WHEEL_CMD timeout_ms: the MCU stops the wheels after this silence, ms (allowed: [1, 500])
  serial:  # the link to the microcontroller (protocol.md)
    port: /dev/ttyACM0  # serial device of the microcontroller link (allowed: not empty)
    baud: 921600  # serial baud rate, bit/s (allowed: one of: 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600, 1000000, 1152000, 1500000, 2000000, 3000000, 4000000)
safety:  # the safety supervisor
  lost_timeout_s: 0.5  # no leg detected this long: controlled stop, s (allowed: [0.01, 60])
  reacquire_s: 0.5  # both legs seen this long before following again, s (allowed: [0.001, 60])
  reacquire_max_gap_s: 0.1  # longest detection gap that does not break the reacquire run, s (allowed: [0.001, 10])
  handle_force_limit_n: 120.0  # handle load (magnitude of the 3-axis force) that brakes and holds the robot, N (allowed: [1, 2000])
  handle_force_release_n: 60.0  # the handle load must fall below this to release the hold, N (allowed: [1, safety.handle_force_limit_n))
  link_timeout_s: 0.1  # STATUS silence that counts as a lost link, s (allowed: [0.001, 10])
  link_giveup_s: 2.0  # a lost link not back this long (the serial base reconnects meanwhile) ends the run, exit 1, s (allowed: (0, 60])
  resume_window_s: 3.0  # after following resumes from a stop, the catch-up cap holds this long, s (allowed: [0, 60])
  catchup_margin_mps: 0.5  # the catch-up cap: the person's estimated speed plus this, m/s (allowed: (0, 5])
health:  # camera health events (kept apart from the safety events)
  frame_timeout_s: 0.5  # a camera that delivers no frame this long raises a health event, s (allowed: (0, 60])
  no_tags_timeout_s: 2.0  # a camera that yields no tag this long while a leg is in its view raises a health event, s (allowed: (0, 600])
  leg_recent_s: 0.25  # a leg counts as in a camera's view only while some camera detected it this recently, s (allowed: (0, 10])
  max_range_m: 1.2  # a leg farther than this from a camera is not in its view, m (allowed: (0, 20])
  view_margin_px: 20.0  # a leg projected closer than this to the image border is not in its view, px (allowed: [0, 200])
