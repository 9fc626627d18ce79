# Walk, stop (feet side by side), walk again: three stops of different lengths.
name: stop-and-go
description: "60 m straight at the subject's speed with stops of 3, 5 and 2 s"
path:
  - {name: straight, type: line, length_m: 60.0}
speed: {mode: subject, trial: path1}
events:
  - {type: stop, t_s: 12.0, duration_s: 3.0}
  - {type: stop, t_s: 27.0, duration_s: 5.0}
  - {type: stop, t_s: 44.0, duration_s: 2.0}
