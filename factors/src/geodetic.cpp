#include "imgiv/factors/geodetic.h"

#include <cmath>

namespace imgiv::factors {

namespace {
constexpr double kE2 = wgs84::kFlattening * (2.0 - wgs84::kFlattening);  // first eccentricity²
}

Geodetic ecefToGeodetic(const Eigen::Vector3d& p_e) {
  const double a = wgs84::kSemiMajorAxis;
  const double b = a * (1.0 - wgs84::kFlattening);
  const double ep2 = (a * a - b * b) / (b * b);  // second eccentricity²
  const double x = p_e.x(), y = p_e.y(), z = p_e.z();
  const double r = std::hypot(x, y);
  Geodetic g;
  g.longitude_rad = std::atan2(y, x);
  // Bowring (1976): parametric latitude as the start, then fixed-point iterations on the
  // geodetic latitude (converges to 1e-15 rad in 2-3 steps for terrestrial points).
  double beta = std::atan2(z * a, r * b);
  double lat = std::atan2(z + ep2 * b * std::pow(std::sin(beta), 3),
                          r - kE2 * a * std::pow(std::cos(beta), 3));
  for (int it = 0; it < 5; ++it) {
    beta = std::atan2((1.0 - wgs84::kFlattening) * std::sin(lat), std::cos(lat));
    const double next = std::atan2(z + ep2 * b * std::pow(std::sin(beta), 3),
                                   r - kE2 * a * std::pow(std::cos(beta), 3));
    if (std::abs(next - lat) < 1e-15) {
      lat = next;
      break;
    }
    lat = next;
  }
  g.latitude_rad = lat;
  const double s = std::sin(lat), c = std::cos(lat);
  const double N = a / std::sqrt(1.0 - kE2 * s * s);
  // Height from the projection on the normal, well conditioned at all latitudes.
  g.height_m = r * c + z * s - a * a / N;
  return g;
}

Eigen::Vector3d geodeticToEcef(const Geodetic& g) {
  const double s = std::sin(g.latitude_rad), c = std::cos(g.latitude_rad);
  const double N = wgs84::kSemiMajorAxis / std::sqrt(1.0 - kE2 * s * s);
  return Eigen::Vector3d((N + g.height_m) * c * std::cos(g.longitude_rad),
                         (N + g.height_m) * c * std::sin(g.longitude_rad),
                         (N * (1.0 - kE2) + g.height_m) * s);
}

Eigen::Matrix3d rotationEnuToEcef(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d R;
  R << -so, -sl * co, cl * co,  //
       co, -sl * so, cl * so,   //
       0.0, cl, sl;
  return R;
}

}  // namespace imgiv::factors
