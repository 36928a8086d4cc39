cam0:
  camera_model: pinhole
  intrinsics: [190.97, 190.97, 254.93, 256.89]
  distortion_model: equidistant
  distortion_coeffs: [0.0034, 0.0007, -0.0020, 0.0002]
  resolution: [512, 512]
  T_cam_imu:
  - [0, 1, 0, 0.5]
  - [-1, 0, 0, 0.0]
  - [0, 0, 1, 0.0]
  - [0, 0, 0, 1]
