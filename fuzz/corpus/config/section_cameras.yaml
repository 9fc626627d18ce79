cameras:
  - name: cam0
    width: 640
    height: 480
    fx: 330.0
    fy: 330.0
    cx: 319.5
    cy: 239.5
    distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]
    X_body_cam:
      xyz_m: [0.08660254037844388, 0.049999999999999996, 0.3]
      rpy_deg: [-90.0, 0.0, -60.0]
  - name: cam1
    width: 640
    height: 480
    fx: 330.0
    fy: 330.0
    cx: 319.5
    cy: 239.5
    distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]
    X_body_cam:
      xyz_m: [6.123233995736766e-18, 0.1, 0.3]
      rpy_deg: [-90.0, 0.0, 0.0]
  - name: cam2
    width: 640
    height: 480
    fx: 330.0
    fy: 330.0
    cx: 319.5
    cy: 239.5
    distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]
    X_body_cam:
      xyz_m: [6.123233995736766e-18, -0.1, 0.3]
      rpy_deg: [-90.0, 0.0, 180.0]
  - name: cam3
    width: 640
    height: 480
    fx: 330.0
    fy: 330.0
    cx: 319.5
    cy: 239.5
    distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]
    X_body_cam:
      xyz_m: [0.08660254037844388, -0.049999999999999996, 0.3]
      rpy_deg: [-90.0, 0.0, -120.0]
