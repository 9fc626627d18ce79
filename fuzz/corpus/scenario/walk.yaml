# A short straight walk for the image mode: the person stands 0.5 s (the robot acquires
# them), then walks 8 s at 1.0 m/s. The far leg is hidden while standing, so the standing
# time is kept short; `straight` stands 2 s first.
name: walk
description: "0.5 s standing, then a straight, level walk at 1.0 m/s (image-mode check)"
path:
  - {name: straight, type: line, length_m: 10.0}
speed: {mode: constant, value_mps: 1.0}
start_delay_s: 0.5
