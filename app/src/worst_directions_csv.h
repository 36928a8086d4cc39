#pragma once
// worst_directions.csv (RunOptions::worst_directions; docs/dataset-format.md, "Outputs"): per
// keyframe whose integrity was evaluated, the I mode's worst IMU steps of the monitor
// (estimator::ImuWorstStep; imu_: over every start, imu_window_: the step over the whole test
// window): the horizontal axis and slope, how many keyframes before the newest it starts, and
// the unit 6-vector accelerometer x, y, z [m/s²], gyroscope x, y, z [rad/s] in the body frame;
// empty values where the I mode has no finite worst direction.
#include <fstream>
#include <string>

#include "imgiv/estimator/epoch_result.h"

namespace imgiv::app {

class WorstDirectionsCsv {
 public:
  /// Opens and heads out_dir/worst_directions.csv; with an empty out_dir or !enabled, nothing.
  /// Throws std::runtime_error when it cannot be written.
  WorstDirectionsCsv(const std::string& out_dir, bool enabled);
  /// The row of a keyframe with an evaluated integrity report; other epochs write nothing.
  void write(double t_gps_s, const estimator::EpochResult& r);

 private:
  std::ofstream csv_;
};

}  // namespace imgiv::app
