#pragma once
// Helpers of the GNSS suites: the data folder, running RTKLIB's rnx2rtkp, reading .pos files.
#include <cmath>
#include <numbers>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <imgiv/core/geodesy.h>

#include "rtklib_options.h"

namespace imgiv::gnss::testing {

// The real recordings: $IMGIV_DATA, else their default location beside the source tree.
inline std::filesystem::path dataDir() {
  if (const char* env = std::getenv("IMGIV_DATA")) return std::filesystem::path(env) / "gnss";
  return std::filesystem::path(IMGIV_SOURCE_DIR) / ".." / "shared" / "data" / "gnss";
}

inline std::string rnx2rtkpPath() {
  for (const char* p : {"/usr/bin/rnx2rtkp", "/usr/local/bin/rnx2rtkp"})
    if (std::filesystem::exists(p)) return p;
  return {};
}

inline std::filesystem::path scratchDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("imgiv_gnss_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

using imgiv::testing::writeRtklibOptions;

struct PosRecord {
  int week = 0;
  double tow = 0;
  Eigen::Vector3d ecef = Eigen::Vector3d::Zero();
  int ns = 0;
};

/// Reads an RTKLIB .pos in lat/lon/height with week/tow time.
inline std::vector<PosRecord> readPos(const std::string& path) {
  std::vector<PosRecord> out;
  std::ifstream is(path);
  std::string line;
  while (std::getline(is, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream ss(line);
    PosRecord r;
    double lat, lon, h;
    int q;
    if (!(ss >> r.week >> r.tow >> lat >> lon >> h >> q >> r.ns)) continue;
    r.ecef = geodesy::geodeticToEcef({lat * std::numbers::pi / 180.0, lon * std::numbers::pi / 180.0, h});
    out.push_back(r);
  }
  return out;
}

inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double idx = p * (static_cast<double>(v.size()) - 1.0);
  const std::size_t lo = static_cast<std::size_t>(std::floor(idx));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (idx - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

inline std::string shellQuote(const std::string& s) {
  std::string q(1, '\'');
  q += s;
  q += '\'';
  return q;
}

}  // namespace imgiv::gnss::testing
