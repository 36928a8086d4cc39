model_type: KANNALA_BRANDT
image_width: 640
image_height: 480
projection_parameters:
  k2: 0.01
  k3: -0.002
  k4: 0.0003
  k5: -0.00004
  mu: 300.5
  mv: 301.5
  u0: 320.25
  v0: 240.75
