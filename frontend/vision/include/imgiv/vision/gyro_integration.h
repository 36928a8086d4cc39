#pragma once
// Rotation of the IMU between two times from gyroscope samples, for the tracker's gyro-aided
// flow prediction: R_i0_i1 = Π exp(ω̄ Δt), ω̄ the mean of the (linearly interpolated) rates
// at the ends of each piece, optionally minus a bias.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace imgiv::vision {

struct GyroSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  // rad/s, IMU frame
};

// samples sorted by time. Returns identity when t1 <= t0 or no sample covers the interval.
Eigen::Matrix3d integrateGyro(const std::vector<GyroSample>& samples, std::int64_t t0_ns,
                              std::int64_t t1_ns,
                              const Eigen::Vector3d& bias = Eigen::Vector3d::Zero());

// Reads the gyro columns of an EuRoC-order IMU CSV (t_ns, w_x, w_y, w_z, a_x, a_y, a_z; all seven
// columns in every row, time stamps increasing). Throws std::runtime_error naming the file, line
// and column (imgiv/csv/csv_table.h).
std::vector<GyroSample> readGyroCsv(const std::string& path);

}  // namespace imgiv::vision
