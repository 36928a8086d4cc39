#include "imgiv/sim/imu_simulator.h"

#include <cmath>
#include <stdexcept>

#include "imgiv/sim/random.h"

namespace imgiv::sim {

ImuSimulation simulateImu(const Trajectory& trajectory, double rate_hz, double gravity_mps2,
                          const ImuNoiseModel& noise, std::int64_t t0_ns, std::uint64_t seed) {
  const double step_ns_d = 1e9 / rate_hz;
  const auto step_ns = static_cast<std::int64_t>(std::llround(step_ns_d));
  if (std::abs(step_ns_d - static_cast<double>(step_ns)) > 1e-6)
    throw std::invalid_argument("simulateImu: rate " + std::to_string(rate_hz) + " Hz is not a whole number of ns");
  const double dt = static_cast<double>(step_ns) * 1e-9;
  const auto n = static_cast<std::int64_t>(std::floor(trajectory.duration() / dt + 1e-9)) + 1;

  Rng rng = makeRng(seed, RngStream::kImu);
  auto gauss3 = [&rng] { return Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()); };
  Eigen::Vector3d b_g = noise.initial_gyroscope_bias_sigma * gauss3();
  Eigen::Vector3d b_a = noise.initial_accelerometer_bias_sigma * gauss3();
  const double sg = noise.gyroscope_noise_density / std::sqrt(dt);
  const double sa = noise.accelerometer_noise_density / std::sqrt(dt);
  const double sbg = noise.gyroscope_random_walk * std::sqrt(dt);
  const double sba = noise.accelerometer_random_walk * std::sqrt(dt);
  const Eigen::Vector3d g_w(0.0, 0.0, -gravity_mps2);

  ImuSimulation out;
  out.samples.reserve(n);
  out.truth.reserve(n);
  for (std::int64_t k = 0; k < n; ++k) {
    const std::int64_t t_ns = t0_ns + k * step_ns;
    const TrajectoryState st = trajectory.evaluate(static_cast<double>(k * step_ns) * 1e-9);
    ImuSample s;
    s.t_ns = t_ns;
    // Draw order fixed: gyro noise, accel noise, gyro walk, accel walk.
    s.gyro = st.omega_b + b_g + sg * gauss3();
    s.accel = st.R_wb.transpose() * (st.a_w - g_w) + b_a + sa * gauss3();
    out.samples.push_back(s);
    out.truth.push_back({t_ns, st, b_g, b_a});
    b_g += sbg * gauss3();
    b_a += sba * gauss3();
  }
  return out;
}

}  // namespace imgiv::sim
