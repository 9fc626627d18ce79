# Paper Test 3: the robot stands; the person walks on a treadmill in front of it at 0.5 to
# 1.5 m/s (the paper's five trials), the pelvis fixed in the world and the feet carried
# back at the belt speed.
name: bench-detect
description: "Test 3: treadmill walking at 0.5, 0.75, 1.0, 1.25, 1.5 m/s, 12 s each"
kind: treadmill
path:
  - {name: treadmill, type: line, length_m: 1000.0}
speed: {mode: sweep, from_mps: 0.5, to_mps: 1.5, step_mps: 0.25, step_duration_s: 12.0}
start_delay_s: 2.0
