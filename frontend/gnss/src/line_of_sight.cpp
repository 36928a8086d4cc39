#include "imgiv/gnss/line_of_sight.h"

#include <cmath>
#include <numbers>

namespace imgiv::gnss {

ElevationAzimuth elevationAzimuth(const Eigen::Vector3d& rx, const Eigen::Vector3d& sat) {
  ElevationAzimuth out;
  if (rx.norm() < 1.0) {
    out.elevation = std::numbers::pi / 2.0;
    return out;
  }
  const Eigen::Vector3d e = (sat - rx).normalized();
  const Eigen::Vector3d enu = geodesy::rotationEcefToEnu(geodesy::ecefToGeodetic(rx)) * e;
  const double hz = enu.x() * enu.x() + enu.y() * enu.y();
  out.azimuth = hz < 1e-12 ? 0.0 : std::atan2(enu.x(), enu.y());
  if (out.azimuth < 0.0) out.azimuth += 2.0 * std::numbers::pi;
  out.elevation = std::atan2(enu.z(), std::sqrt(hz));
  return out;
}

double sagnacCorrection(const Eigen::Vector3d& rx, const Eigen::Vector3d& sat) {
  return geodesy::kEarthRotationRate * (sat.x() * rx.y() - sat.y() * rx.x()) / geodesy::kSpeedOfLight;
}

double geometricRange(const Eigen::Vector3d& sat, const Eigen::Vector3d& rx, Eigen::Vector3d* los) {
  const Eigen::Vector3d d = sat - rx;
  const double r = d.norm();
  if (los != nullptr) *los = d / r;
  return r + sagnacCorrection(rx, sat);
}

}  // namespace imgiv::gnss
