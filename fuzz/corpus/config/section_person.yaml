person:
  calf_radius_m: 0.05
  ankle_below_tag_m: 0.23
