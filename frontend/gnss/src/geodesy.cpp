#include "imgiv/gnss/geodesy.h"

#include <algorithm>
#include <cmath>

namespace imgiv::gnss {

Geodetic ecefToGeodetic(const Eigen::Vector3d& p) {
  // Iterative solution (converges to < 1e-4 m in a few steps).
  const double e2 = kWgs84F * (2.0 - kWgs84F);
  const double r2 = p.x() * p.x() + p.y() * p.y();
  double z = p.z(), zk = 0.0, v = kWgs84A, sinp = 0.0;
  for (int i = 0; i < 20 && std::fabs(z - zk) >= 1e-4; ++i) {
    zk = z;
    sinp = z / std::sqrt(r2 + z * z);
    v = kWgs84A / std::sqrt(1.0 - e2 * sinp * sinp);
    z = p.z() + v * e2 * sinp;
  }
  Geodetic g;
  g.lat = r2 > 1e-12 ? std::atan(z / std::sqrt(r2)) : (p.z() > 0.0 ? kPi / 2.0 : -kPi / 2.0);
  g.lon = r2 > 1e-12 ? std::atan2(p.y(), p.x()) : 0.0;
  g.h = std::sqrt(r2 + z * z) - v;
  return g;
}

Eigen::Vector3d geodeticToEcef(const Geodetic& g) {
  const double e2 = kWgs84F * (2.0 - kWgs84F);
  const double sinp = std::sin(g.lat), cosp = std::cos(g.lat);
  const double v = kWgs84A / std::sqrt(1.0 - e2 * sinp * sinp);
  return {(v + g.h) * cosp * std::cos(g.lon), (v + g.h) * cosp * std::sin(g.lon),
          (v * (1.0 - e2) + g.h) * sinp};
}

Eigen::Matrix3d ecefToEnuRotation(const Geodetic& g) {
  const double sp = std::sin(g.lat), cp = std::cos(g.lat), sl = std::sin(g.lon), cl = std::cos(g.lon);
  Eigen::Matrix3d R;
  R << -sl, cl, 0.0,
       -sp * cl, -sp * sl, cp,
       cp * cl, cp * sl, sp;
  return R;
}

Eigen::Vector3d ecefToEnu(const Eigen::Vector3d& p, const Eigen::Vector3d& origin) {
  return ecefToEnuRotation(ecefToGeodetic(origin)) * (p - origin);
}

ElevationAzimuth elevationAzimuth(const Eigen::Vector3d& rx, const Eigen::Vector3d& sat) {
  ElevationAzimuth out;
  const Geodetic g = ecefToGeodetic(rx);
  if (g.h <= -kWgs84A) {
    out.elevation = kPi / 2.0;
    return out;
  }
  const Eigen::Vector3d e = (sat - rx).normalized();
  const Eigen::Vector3d enu = ecefToEnuRotation(g) * e;
  const double hz = enu.x() * enu.x() + enu.y() * enu.y();
  out.azimuth = hz < 1e-12 ? 0.0 : std::atan2(enu.x(), enu.y());
  if (out.azimuth < 0.0) out.azimuth += 2.0 * kPi;
  out.elevation = std::atan2(enu.z(), std::sqrt(hz));
  return out;
}

double sagnacCorrection(const Eigen::Vector3d& rx, const Eigen::Vector3d& sat) {
  return kOmegaEarth * (sat.x() * rx.y() - sat.y() * rx.x()) / kSpeedOfLight;
}

double geometricRange(const Eigen::Vector3d& sat, const Eigen::Vector3d& rx, Eigen::Vector3d* los) {
  const Eigen::Vector3d d = sat - rx;
  const double r = d.norm();
  if (los != nullptr) *los = d / r;
  return r + sagnacCorrection(rx, sat);
}

}  // namespace imgiv::gnss
