#include "worst_directions_csv.h"

#include <filesystem>
#include <iomanip>
#include <stdexcept>

namespace imgiv::app {

WorstDirectionsCsv::WorstDirectionsCsv(const std::string& out_dir, bool enabled) {
  if (out_dir.empty() || !enabled) return;
  std::filesystem::create_directories(out_dir);
  const std::filesystem::path path = std::filesystem::path(out_dir) / "worst_directions.csv";
  csv_.open(path);
  if (!csv_) throw std::runtime_error(path.string() + ": cannot write");
  csv_ << "t_gps_s";
  for (const char* p : {"imu", "imu_window"})
    for (const char* c : {"valid", "axis", "slope", "keyframes_back", "accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y",
                          "gyro_z"})
      csv_ << "," << p << "_" << c;
  for (const char* p : {"gnss", "vision"})
    for (const char* c : {"valid", "group", "axis", "slope", "profile"}) csv_ << "," << p << "_" << c;
  csv_ << "\n" << std::setprecision(10);
}

// t_gps_s:kind:id:value:whitened per row, rows separated by spaces.
void WorstDirectionsCsv::writeProfile(const std::vector<estimator::WorstFaultRow>& rows) {
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const estimator::WorstFaultRow& r = rows[i];
    csv_ << (i ? " " : "") << std::fixed << std::setprecision(3) << r.t_s << std::defaultfloat << std::setprecision(10)
         << ":" << r.kind << ":" << r.id << ":" << r.value << ":" << r.whitened;
  }
}

void WorstDirectionsCsv::write(double t_gps_s, const estimator::EpochResult& r) {
  if (!csv_.is_open() || !r.keyframe || !r.integrity.evaluated) return;
  csv_ << std::fixed << std::setprecision(3) << t_gps_s << std::defaultfloat << std::setprecision(10);
  for (const estimator::ImuWorstStep* w : {&r.integrity.imu_worst, &r.integrity.imu_worst_window}) {
    csv_ << "," << (w->valid ? 1 : 0);
    if (!w->valid) {
      csv_ << ",,,,,,,,,";
      continue;
    }
    csv_ << "," << w->axis << "," << w->slope << "," << w->keyframes_back;
    for (double x : w->vector) csv_ << "," << x;
  }
  for (const estimator::MeasurementWorstFault* w : {&r.integrity.gnss_worst, &r.integrity.vision_worst}) {
    csv_ << "," << (w->valid ? 1 : 0);
    if (!w->valid) {
      csv_ << ",,,,";
      continue;
    }
    csv_ << "," << w->group << "," << w->axis << "," << w->slope << ",";
    writeProfile(w->rows);
  }
  csv_ << "\n";
}

}  // namespace imgiv::app
