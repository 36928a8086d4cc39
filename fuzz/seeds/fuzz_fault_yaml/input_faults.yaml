faults:
  - {sensor: imu, component: gyroscope, axes: [z], start: 5, end: 15, shape: ramp, magnitude: 0.1}
  - {sensor: vision, features: {fraction: 0.5}, axes: [u], start: 5, end: 10, magnitude: 3}
  - {sensor: vision, features: {ids: [12, 13]}, start: 5, end: 10, magnitude: 3}
  - {sensor: gnss, satellites: [E11, C20], start: 2, end: 4, magnitude: -7.5}
  - {sensor: gnss, select: {system: G, count: 2}, observable: pseudorange, start: 30, end: 50, magnitude: 15}
