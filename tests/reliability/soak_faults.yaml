# The soak run's faults: the paper's fault modes (section V, sim/src/fault_schedule.cpp's
# built-in magnitudes) one after the other on the 1500 s sports field, 20 s each with at least
# 180 s of fault-free data between them, then a 60 s GNSS outage. Mode "none" is
# the time between them.
faults:
  # imu: accelerometer +0.15 m/s², gyroscope +0.02 rad/s, all axes
  - {sensor: imu, component: accelerometer, magnitude: 0.15, start: 200, end: 220}
  - {sensor: imu, component: gyroscope, magnitude: 0.02, start: 200, end: 220}
  # gnss: +15 m on every pseudorange of one GPS satellite
  - {sensor: gnss, observable: pseudorange, select: {system: G, count: 1}, magnitude: 15, start: 400, end: 420}
  # gnss+imu
  - {sensor: imu, component: accelerometer, magnitude: 0.15, start: 600, end: 620}
  - {sensor: imu, component: gyroscope, magnitude: 0.02, start: 600, end: 620}
  - {sensor: gnss, observable: pseudorange, select: {system: G, count: 1}, magnitude: 15, start: 600, end: 620}
  # vision: +5 px on u and v of every feature
  - {sensor: vision, axes: [u, v], magnitude: 5, start: 800, end: 820}
  # vision+imu
  - {sensor: imu, component: accelerometer, magnitude: 0.15, start: 1000, end: 1020}
  - {sensor: imu, component: gyroscope, magnitude: 0.02, start: 1000, end: 1020}
  - {sensor: vision, axes: [u, v], magnitude: 5, start: 1000, end: 1020}
  # a 60 s GNSS outage: every satellite removed
  - {sensor: gnss, observable: outage, start: 1200, end: 1260}
