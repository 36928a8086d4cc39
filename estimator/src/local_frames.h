#pragma once
// The two rotations the estimator's outputs go through (internal to the estimator).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imgiv/core/geodesy.h"

namespace imgiv::estimator {

/// ECEF → ENU at p_ecef: rows are the east, north and up unit vectors there.
inline Eigen::Matrix3d ecefToEnu(const Eigen::Vector3d& p_ecef) {
  return geodesy::rotationEcefToEnu(geodesy::ecefToGeodetic(p_ecef));
}

/// A rotation by a about the vertical (z) axis.
inline Eigen::Matrix3d rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

}  // namespace imgiv::estimator
