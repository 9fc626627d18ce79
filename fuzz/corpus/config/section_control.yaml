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
