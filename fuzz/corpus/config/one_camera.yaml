cameras:
  - name: front
    width: 320
    height: 240
    fx: 160.0
    fy: 160.0
    cx: 159.5
    cy: 119.5
    distortion: [0.0, 0.0, 0.0, 0.0, 0.0]
    X_body_cam: {xyz_m: [0.1, 0.0, 0.3], rpy_deg: [-90.0, 0.0, -90.0]}
