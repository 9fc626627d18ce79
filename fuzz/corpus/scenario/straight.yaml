# A straight, level walk of 30 m at 1.0 m/s.
name: straight
description: "30 m straight and level at 1.0 m/s"
path:
  - {name: straight, type: line, length_m: 30.0}
speed: {mode: constant, value_mps: 1.0}
start_delay_s: 2.0
