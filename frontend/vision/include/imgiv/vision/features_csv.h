#pragma once
// cam0/features.csv of the dataset format (docs/dataset-format.md): one row per observation,
//   t_ns,feature_id,u,v
// t_ns integer nanoseconds (GPS time for simulated data; EuRoC stamps as they are), u, v the
// distorted pixel coordinates.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace imgiv::vision {

struct FeatureObservation {
  std::int64_t t_ns = 0;
  std::uint64_t feature_id = 0;
  double u = 0.0;
  double v = 0.0;
};

// Streams rows to a file, header first. Throws std::runtime_error when the file cannot be
// written.
class FeaturesCsvWriter {
 public:
  explicit FeaturesCsvWriter(const std::string& path);
  void write(const FeatureObservation& obs);
  void write(const std::vector<FeatureObservation>& rows);
  void close();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
};

void writeFeaturesCsv(const std::string& path, const std::vector<FeatureObservation>& rows);

// Reads a features.csv; the header line (or any line starting with '#') is skipped.
// Throws std::runtime_error with the file and line on a malformed row.
std::vector<FeatureObservation> readFeaturesCsv(const std::string& path);

}  // namespace imgiv::vision
