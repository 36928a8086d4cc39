#pragma once
// The integrity bounds of every evaluated keyframe of one run of the dataset runner (with truth),
// keyed by the keyframe's time in tenths of a second: for tests that compare two configurations
// of the monitor on the same data.
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>

#include "imgiv/app/dataset_runner.h"

namespace imgiv::app::testing {

struct KeyframeBounds {
  std::map<std::string, double> hpeb_of_mode;  // ModePebReport::hpeb by mode name
  double hpeb = 0.0, hpe = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();

  /// The mode's HPEB, NaN when the mode is not allocated.
  double modeHpeb(const std::string& mode) const {
    const auto it = hpeb_of_mode.find(mode);
    return it == hpeb_of_mode.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
  }
};

/// Runs data with integrity on (time budget 1000 s, outputs in data/run_name), configure
/// applied to the integrity options first.
inline std::map<long long, KeyframeBounds> keyframeBounds(
    const std::string& data, const std::string& run_name,
    const std::function<void(estimator::IntegrityOptions&)>& configure) {
  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;
  ro.dataset = data;
  ro.out_dir = data + "/" + run_name;
  ro.estimator.integrity.enabled = true;
  configure(ro.estimator.integrity);
  std::map<long long, KeyframeBounds> out;
  ro.on_epoch = [&](const estimator::EpochResult& r, const Eigen::Vector3d* truth) {
    if (!r.keyframe || !r.integrity.evaluated || !truth) return;
    KeyframeBounds& b = out[std::llround(r.t_s * 10.0)];
    for (const estimator::ModePebReport& m : r.integrity.modes) b.hpeb_of_mode[m.mode] = m.hpeb;
    b.hpeb = r.integrity.hpeb;
    b.hpe = (r.position_enu - *truth).head<2>().norm();
    b.position = r.position_enu;
  };
  runDataset(ro);
  return out;
}

}  // namespace imgiv::app::testing
