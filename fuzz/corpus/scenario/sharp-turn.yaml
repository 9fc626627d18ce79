# A tight 180 deg turn of radius 1.5 m between two straights, to the left (the robot is on
# the outside of the turn for side: right).
name: sharp-turn
description: "10 m, a 180 deg turn of radius 1.5 m, 10 m, at 0.9 m/s"
path:
  - {name: approach, type: line, length_m: 10.0}
  - {name: turn, type: arc, radius_m: 1.5, angle_deg: 180.0}
  - {name: exit, type: line, length_m: 10.0}
speed: {mode: constant, value_mps: 0.9}
