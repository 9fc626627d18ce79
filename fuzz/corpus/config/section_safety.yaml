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
