#pragma once
// The truth of a replayed recording (`imgiv simulate --replay-gnss`, docs/dataset-format.md):
// a static point or a time-tagged list of antenna positions, read from
//   * `static:LAT,LON,H` (degrees, degrees, metres above the ellipsoid) or `static-ecef:X,Y,Z` (m);
//   * a `week, tow, lat, lon, h` CSV (GraphGNSSLib's groundTruth_*.csv): GPS week and seconds of
//     week; a first column equal to the second (TOW written twice) leaves the week to the
//     reference time (the recording's first epoch), taking the week that puts the row within
//     half a week of it;
//   * an RTKLIB `.pos` (`%` header lines; time `yyyy/mm/dd hh:mm:ss.sss` or `week tow`, in GPST;
//     then latitude/longitude/height in degrees and metres, or ECEF x/y/z in metres, as its
//     last header line names them);
//   * our own `groundtruth.csv` (t_ns and the IMU position in the w frame of the config.yaml
//     beside it, whose truth.origin_ecef_m and truth.yaw_w_to_enu_rad place it).
// Errors at the boundary are std::runtime_error "file:line: field: what".
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imgiv/gnss/gnss_time.h"

namespace imgiv::sim {

struct TruthFix {
  gnss::GnssTime time;
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();
};

struct ReplayTruth {
  bool is_static = false;
  std::vector<TruthFix> fixes;  // static: one fix (its time unused); else in time order
  std::string source;           // the --truth text, for config.yaml
};

/// The truth named by `spec` (see the header); `reference` resolves a CSV written with TOW only.
ReplayTruth readReplayTruth(const std::string& spec, const gnss::GnssTime& reference);

std::vector<TruthFix> readWeekTowCsv(const std::string& path, const gnss::GnssTime& reference);
std::vector<TruthFix> readRtklibPos(const std::string& path);
std::vector<TruthFix> readDatasetGroundTruth(const std::string& path);

}  // namespace imgiv::sim
