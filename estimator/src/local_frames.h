#pragma once
// The two rotations the estimator's outputs go through (internal to the estimator).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imgiv/factors/geodetic.h"

namespace imgiv::estimator {

/// ECEF → ENU at p_ecef: rows are the east, north and up unit vectors there.
inline Eigen::Matrix3d ecefToEnu(const Eigen::Vector3d& p_ecef) {
  const factors::Geodetic g = factors::ecefToGeodetic(p_ecef);
  return factors::rotationEnuToEcef(g.latitude_rad, g.longitude_rad).transpose();
}

/// A rotation by a about the vertical (z) axis.
inline Eigen::Matrix3d rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

}  // namespace imgiv::estimator
