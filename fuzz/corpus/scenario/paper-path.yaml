# The paper's outdoor path (Liu et al. 2023, Fig. 5(A)): 176 m in three named segments.
# The incline's grade and the turn's radius are not given in the paper: a mild 4 % grade
# (sidewalk ramps are below 5 %, ADA 8.33 % max) and a 90 deg arc of 57 m (radius 36.3 m).
name: paper-path
description: "176 m: incline 46 m at 4 %, turn 57 m (90 deg arc), straight 73 m, at the subject's Table I speed"
kind: walk
start: {x_m: 0.0, y_m: 0.0, heading_deg: 0.0}
path:
  - {name: incline, type: line, length_m: 46.0, grade_pct: 4.0}
  - {name: turn, type: arc, radius_m: 36.2873, angle_deg: 90.0}
  - {name: straight, type: line, length_m: 73.0}
speed: {mode: subject, trial: path1}
start_delay_s: 2.0
end_hold_s: 2.0
