#pragma once
// Helpers of the sim suites: scratch folders and small, independent numerical tools.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace imgiv::sim::testing {

inline std::filesystem::path scratchDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("imgiv_sim_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Sample mean, standard deviation and lag-1 autocorrelation of series that are each
/// contiguous in time (the autocorrelation pairs only neighbours within a series).
struct SeriesStats {
  double mean = 0, sigma = 0, lag1 = 0;
  std::size_t n = 0;
};
inline SeriesStats seriesStats(const std::vector<std::vector<double>>& series) {
  SeriesStats s;
  double sum = 0, sum2 = 0;
  for (const auto& v : series)
    for (double x : v) {
      sum += x;
      sum2 += x * x;
      ++s.n;
    }
  s.mean = sum / s.n;
  s.sigma = std::sqrt(sum2 / s.n - s.mean * s.mean);
  double num = 0, den = 0;
  for (const auto& v : series)
    for (std::size_t i = 0; i + 1 < v.size(); ++i) {
      num += (v[i] - s.mean) * (v[i + 1] - s.mean);
      den += (v[i] - s.mean) * (v[i] - s.mean);
    }
  s.lag1 = den > 0 ? num / den : 0;
  return s;
}

}  // namespace imgiv::sim::testing
