health:
  frame_timeout_s: 0.5
  no_tags_timeout_s: 2.0
  leg_recent_s: 0.25
  max_range_m: 1.2
  view_margin_px: 20.0
