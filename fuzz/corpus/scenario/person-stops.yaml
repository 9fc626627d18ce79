# The person stops for good in the middle of the path: the robot must stop beside them.
name: person-stops
description: "Walks 10 s on a 60 m straight, then stands until the end"
path:
  - {name: straight, type: line, length_m: 60.0}
speed: {mode: subject, trial: path1}
duration_s: 30.0
events:
  - {type: stop, t_s: 12.0, duration_s: 100.0}
