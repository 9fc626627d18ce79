# Paper Test 1: the base alone follows sinusoidal velocity profiles of amplitude 0.5, 1.0
# and 1.5 m/s at 0.2 and 0.5 Hz, five cycles each, on flat ground; x, then y, then the
# rotation (the paper does not give the rotation's amplitudes: the same numbers in rad/s).
# The loop commands scenario.bench_command(t) directly.
name: bench-velocity
description: "Test 1: sinusoids 0.5/1.0/1.5 at 0.2/0.5 Hz, five cycles, on x, y and yaw"
kind: bench-velocity
bench_velocity:
  pause_s: 2.0
  segments:
    - {axis: x, amplitude: 0.5, frequency_hz: 0.2, cycles: 5}
    - {axis: x, amplitude: 0.5, frequency_hz: 0.5, cycles: 5}
    - {axis: x, amplitude: 1.0, frequency_hz: 0.2, cycles: 5}
    - {axis: x, amplitude: 1.0, frequency_hz: 0.5, cycles: 5}
    - {axis: x, amplitude: 1.5, frequency_hz: 0.2, cycles: 5}
    - {axis: x, amplitude: 1.5, frequency_hz: 0.5, cycles: 5}
    - {axis: y, amplitude: 0.5, frequency_hz: 0.2, cycles: 5}
    - {axis: y, amplitude: 0.5, frequency_hz: 0.5, cycles: 5}
    - {axis: y, amplitude: 1.0, frequency_hz: 0.2, cycles: 5}
    - {axis: y, amplitude: 1.0, frequency_hz: 0.5, cycles: 5}
    - {axis: y, amplitude: 1.5, frequency_hz: 0.2, cycles: 5}
    - {axis: y, amplitude: 1.5, frequency_hz: 0.5, cycles: 5}
    - {axis: yaw, amplitude: 0.5, frequency_hz: 0.2, cycles: 5}
    - {axis: yaw, amplitude: 0.5, frequency_hz: 0.5, cycles: 5}
    - {axis: yaw, amplitude: 1.0, frequency_hz: 0.2, cycles: 5}
    - {axis: yaw, amplitude: 1.0, frequency_hz: 0.5, cycles: 5}
    - {axis: yaw, amplitude: 1.5, frequency_hz: 0.2, cycles: 5}
    - {axis: yaw, amplitude: 1.5, frequency_hz: 0.5, cycles: 5}
