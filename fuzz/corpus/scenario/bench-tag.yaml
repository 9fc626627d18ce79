# Paper Test 2 (x): a single fixed tag (tag 0 as worn on the left calf) at the following
# target, carried forward at 0.5 to 1.5 m/s (the paper's 13 trials span this range; here
# three speeds, 10 s each); the robot must keep its pose to it.
name: bench-tag
description: "Test 2, x: a tag carried at 0.5, 1.0, 1.5 m/s for 10 s each"
kind: bench-tag
start_delay_s: 2.0
bench_tag:
  tag_id: 0
  motions:
    - {vx_mps: 0.5, duration_s: 10.0}
    - {vx_mps: 1.0, duration_s: 10.0}
    - {vx_mps: 1.5, duration_s: 10.0}
