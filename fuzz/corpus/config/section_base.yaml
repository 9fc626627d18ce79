base:
  wheel_radius_m: 0.076
  a_plus_b_m: 0.4
  max_wheel_radps: 48.0
  command_timeout_ms: 100
  serial:
    port: /dev/ttyACM0
    baud: 921600
