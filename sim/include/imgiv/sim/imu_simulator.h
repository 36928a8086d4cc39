#pragma once
// ImuSimulator: the IMU measurements the body frame would record along a Trajectory,
//   ω̃ = ω_b + b_g + n_g,   ã = R_wbᵀ (a_w - g_w) + b_a + n_a,
// with white noise n of density σ (discrete σ/√Δt per sample) and biases that are random
// walks of density σ_b (b_{k+1} = b_k + σ_b √Δt ξ), IEEE-Std-952 / Kalibr conventions.
// The initial biases are drawn from N(0, initial_*_bias_sigma²) per axis.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "imgiv/sim/trajectory.h"

namespace imgiv::sim {

struct ImuNoiseModel {
  double gyroscope_noise_density = 1.6968e-04;      // rad/s/√Hz   (ADIS16448, EuRoC sensor.yaml)
  double gyroscope_random_walk = 1.9393e-05;        // rad/s²/√Hz
  double accelerometer_noise_density = 2.0000e-3;   // m/s²/√Hz
  double accelerometer_random_walk = 3.0000e-3;     // m/s³/√Hz
  double initial_gyroscope_bias_sigma = 2.0e-3;     // rad/s per axis
  double initial_accelerometer_bias_sigma = 3.0e-2; // m/s² per axis

  static ImuNoiseModel noiseFree() {
    return {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  }
};

struct ImuSample {
  std::int64_t t_ns = 0;                          // GPS time
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s, body
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // m/s², body (specific force)
};

struct ImuTruthSample {
  std::int64_t t_ns = 0;
  TrajectoryState state;
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero();
};

struct ImuSimulation {
  std::vector<ImuSample> samples;
  std::vector<ImuTruthSample> truth;  // same instants as samples
};

/// Samples at rate_hz from t = 0 to the trajectory's duration (inclusive when it falls on a
/// sample). t0_ns: GPS time of the scenario's start (must make 1e9/rate_hz-ns steps exact).
ImuSimulation simulateImu(const Trajectory& trajectory, double rate_hz, double gravity_mps2,
                          const ImuNoiseModel& noise, std::int64_t t0_ns, std::uint64_t seed);

}  // namespace imgiv::sim
