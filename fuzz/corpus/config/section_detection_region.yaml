detection_region:
  x_m: [-0.4, 1.2]
  y_m: [0.1, 1.1]
  z_m: [0.1, 0.6]
