camera_model: omni
intrinsics: [1.8, 1300.0, 1301.0, 376.0, 240.0]
distortion_model: radtan
distortion_coefficients: [-0.06, 0.85, -0.0006, 0.0015]
resolution: [752, 480]
