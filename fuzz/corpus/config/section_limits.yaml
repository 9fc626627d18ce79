limits:
  max_speed_mps: 2.0
  max_wz_radps: 2.5
  max_accel_mps2: 4.0
  max_alpha_radps2: 10.0
  max_jerk_mps3: 60.0
  max_angular_jerk_radps3: 150.0
  stop_decel_mps2: 1.5
