cam0:
  model: mei
  width: 752
  height: 480
  intrinsics: [1338.18, 1340.12, 378.79, 217.69]
  distortion: [-0.066, 0.856, -0.00064, 0.0015]
  xi: 1.85
  T_imu_cam: [1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 0.3, 0, 0, 0, 1]
  rate_hz: 20
  sigma_px: 1.0
