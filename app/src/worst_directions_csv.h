#pragma once
// worst_directions.csv (RunOptions::worst_directions; docs/dataset-format.md, "Outputs"): per
// keyframe whose integrity was evaluated, the I mode's worst IMU steps of the monitor
// (estimator::ImuWorstStep; imu_: over every start, imu_window_: the step over the whole test
// window): the horizontal axis and slope, how many keyframes before the newest it starts, and
// the unit 6-vector accelerometer x, y, z [m/s²], gyroscope x, y, z [rad/s] in the body frame;
// empty values where the I mode has no finite worst direction. Then the G and V modes' worst
// measurement faults (estimator::MeasurementWorstFault; gnss_, vision_): valid, the group (a
// satellite "G05"; "feature 17", "frame T" with T its keyframe's time, "camera offset"), the
// horizontal axis and slope, and the profile: per row of u, t_gps_s:kind:id:value:whitened
// (kind p pseudorange [m], d Doppler [m/s], x or y of a vision observation; id the satellite
// or feature; value u σ; rows separated by spaces).
#include <fstream>
#include <string>
#include <vector>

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
  void writeProfile(const std::vector<estimator::WorstFaultRow>& rows);
  std::ofstream csv_;
};

}  // namespace imgiv::app
