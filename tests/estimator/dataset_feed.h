#pragma once
// A simulated dataset fed to an Estimator epoch by epoch, as the dataset runner does without
// its file outputs: the IMU samples up to each GNSS epoch, then the epoch's corrected
// measurements when SPP has a fix there.
#include <string>
#include <vector>

#include "imgiv/estimator/estimator.h"
#include "imgiv/estimator/gnss_measurement_builder.h"
#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/gnss/rinex_observation_reader.h"
#include "imgiv/gnss/spp.h"
#include "imgiv/sim/dataset_csv.h"

namespace imgiv::estimator::testing {

/// Feeds est the IMU samples of dir up to imu_lead_s after each GNSS epoch, and calls
/// on_epoch(t, measurements) at each epoch with an SPP fix (it calls est.addGnss); on_epoch
/// returns false to stop.
template <class OnEpoch>
void feedDataset(const std::string& dir, Estimator& est, double imu_lead_s, OnEpoch on_epoch) {
  const auto imu = sim::readImuCsv(dir + "/imu.csv");
  const gnss::NavigationData nav = gnss::readRinexNavigationFiles({dir + "/gnss/nav.rnx"});
  const gnss::ObservationData obs = gnss::readRinexObservation(dir + "/gnss/obs.rnx");
  gnss::SppSolver spp(nav, obs.header);
  GnssMeasurementBuilder builder(nav, obs.header);
  std::size_t ii = 0;
  for (const auto& epoch : obs.epochs) {
    const double t = epoch.time.gpsSeconds();
    while (ii < imu.size() && static_cast<double>(imu[ii].t_ns) * 1e-9 <= t + imu_lead_s) {
      est.addImu({static_cast<double>(imu[ii].t_ns) * 1e-9, imu[ii].accel, imu[ii].gyro});
      ++ii;
    }
    const auto sol = spp.solve(epoch);
    if (!sol.valid) continue;
    if (!on_epoch(t, builder.build(epoch, sol.position_ecef))) return;
  }
}

}  // namespace imgiv::estimator::testing
