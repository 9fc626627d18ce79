# Speed steps from 0.5 to 1.5 m/s, 20 s each, on a long straight (the person changes speed
# within about one step at each change).
name: speed-sweep
description: "0.5 to 1.5 m/s in 0.25 m/s steps of 20 s on a straight"
path:
  - {name: straight, type: line, length_m: 400.0}
speed: {mode: sweep, from_mps: 0.5, to_mps: 1.5, step_mps: 0.25, step_duration_s: 20.0}
start_delay_s: 2.0
duration_s: 102.0
