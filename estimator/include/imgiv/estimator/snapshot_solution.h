#pragma once
// Snapshot least squares on already-corrected SatelliteMeasurements (the SPP model of
// factors/pseudorange_factor.h: the same terms, Sagnac included), for the estimator's
// initialization: ECEF position, one clock per system present, then velocity and clock
// drift from the range rates (the model of factors/doppler_factor.h). The position step is
// SPP's (gnss/position_clock_step.h); unlike SPP (gnss/spp.h) it takes the corrections and
// σ as the measurement builder fixed them at one receiver position, with no masks, variance
// model or RAIM of its own, so that it solves the model the window's factors use.
#include <vector>

#include <Eigen/Core>

#include "imgiv/factors/satellite_measurement.h"

namespace imgiv::estimator {

struct SnapshotSolution {
  bool valid = false;
  bool velocity_valid = false;
  Eigen::Vector3d position_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_ecef = Eigen::Matrix3d::Zero();
  Eigen::Vector4d clocks_m = Eigen::Vector4d::Zero();  // G R E C (0 for absent systems)
  Eigen::Vector3d velocity_ecef = Eigen::Vector3d::Zero();
  double drift_mps = 0.0;
  int used = 0;
};

/// Weighted Gauss-Newton from `initial` (the Earth's centre works); invalid when fewer
/// measurements than unknowns or no convergence in 10 iterations.
SnapshotSolution solveSnapshot(const std::vector<factors::SatelliteMeasurement>& meas,
                               const Eigen::Vector3d& initial = Eigen::Vector3d::Zero());

}  // namespace imgiv::estimator
