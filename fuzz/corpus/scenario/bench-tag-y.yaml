# Paper Test 2 (y): the tag carried sideways at 0.25 to 0.75 m/s, alternating direction so
# it stays near the robot's side.
name: bench-tag-y
description: "Test 2, y: a tag carried sideways at 0.25, 0.5, 0.75 m/s, back and forth"
kind: bench-tag
start_delay_s: 2.0
bench_tag:
  tag_id: 0
  motions:
    - {vy_mps: 0.25, duration_s: 4.0}
    - {vy_mps: -0.25, duration_s: 4.0}
    - {vy_mps: 0.5, duration_s: 4.0}
    - {vy_mps: -0.5, duration_s: 4.0}
    - {vy_mps: 0.75, duration_s: 4.0}
    - {vy_mps: -0.75, duration_s: 4.0}
