#pragma once
// The dataset's CSV files that sim/ writes and reads back (docs/dataset-format.md):
//   imu.csv          t_ns,w_x,w_y,w_z,a_x,a_y,a_z        (EuRoC order; %.9f: 1e-9 resolution)
//   groundtruth.csv  t_ns,p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x,v_y,v_z,b_g_x..z,b_a_x..z
//                    (p, v: %.6f; q: %.9f; biases: %.9f)
//   cam0/landmarks.csv  landmark_id,x,y,z,kind            (w frame, %.6f)
//   gnss/receiver_clock.csv  t_ns,bias_s,drift_sps,isb_R_s,isb_E_s,isb_C_s (t_ns = epoch tag)
// Lines starting with '#' are comments/headers. The readers are imgiv/csv/csv_table.h's strict
// tables: every row has all its columns, t_ns is integer nanoseconds; they throw
// std::runtime_error naming the file, line and column.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace imgiv::sim {

struct ImuCsvRow {
  std::int64_t t_ns = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
};

struct GroundTruthRow {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_wb = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero();
};

struct LandmarkCsvRow {
  int id = 0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  int kind = 0;
};

void writeImuCsv(const std::string& path, const std::vector<ImuCsvRow>& rows);
std::vector<ImuCsvRow> readImuCsv(const std::string& path);

void writeGroundTruthCsv(const std::string& path, const std::vector<GroundTruthRow>& rows);
std::vector<GroundTruthRow> readGroundTruthCsv(const std::string& path);

void writeLandmarksCsv(const std::string& path, const std::vector<LandmarkCsvRow>& rows);
std::vector<LandmarkCsvRow> readLandmarksCsv(const std::string& path);

}  // namespace imgiv::sim
