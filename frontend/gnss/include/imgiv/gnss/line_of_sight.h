#pragma once
// The line of sight from a receiver to a satellite (both ECEF, WGS-84 from core/geodesy.h):
// elevation and azimuth, and the geometric range with the Sagnac (Earth rotation) correction
// (IS-GPS-200 20.3.3.4.3.4).
#include <Eigen/Core>

#include "imgiv/core/geodesy.h"

namespace imgiv::gnss {

struct ElevationAzimuth {
  double elevation = 0;  // rad
  double azimuth = 0;    // rad, from north, clockwise, in [0, 2 pi)
};
/// Of a satellite seen from a receiver. A receiver less than 1 m from the centre of the
/// Earth (a solver's start at the centre) sees every satellite at 90 deg.
ElevationAzimuth elevationAzimuth(const Eigen::Vector3d& rx_ecef, const Eigen::Vector3d& sat_ecef);

/// omega_e (x_s y_r - y_s x_r) / c: the range change from the Earth rotation during the signal
/// travel (m).
double sagnacCorrection(const Eigen::Vector3d& rx_ecef, const Eigen::Vector3d& sat_ecef);

/// |sat - rx| + Sagnac correction; the unit line-of-sight vector rx->sat in los when given.
double geometricRange(const Eigen::Vector3d& sat_ecef, const Eigen::Vector3d& rx_ecef,
                      Eigen::Vector3d* los = nullptr);

}  // namespace imgiv::gnss
