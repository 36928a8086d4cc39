faults:
  - sensor: vision
    features: all
    axes: [u, v]
    start: 180
    end: 200
    magnitude: 5
  - sensor: imu
    start: 0.5
    end: 1.5
    magnitude: 0.15
