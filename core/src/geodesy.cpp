#include "imgiv/core/geodesy.h"

#include <cmath>
#include <numbers>

namespace imgiv::geodesy {

namespace {
// Bowring's latitude from the parametric latitude β: tan φ = (z + e'² b sin³β) / (r − e² a cos³β).
double bowringLatitude(double r, double z, double beta) {
  constexpr double a = kSemiMajorAxis, b = kSemiMinorAxis;
  constexpr double ep2 = (a * a - b * b) / (b * b);  // second eccentricity²
  return std::atan2(z + ep2 * b * std::pow(std::sin(beta), 3),
                    r - kEccentricitySquared * a * std::pow(std::cos(beta), 3));
}
}  // namespace

Geodetic ecefToGeodetic(const Eigen::Vector3d& p_e) {
  constexpr double a = kSemiMajorAxis, b = kSemiMinorAxis;
  const double x = p_e.x(), y = p_e.y(), z = p_e.z();
  const double r = std::hypot(x, y);
  Geodetic g;
  if (r == 0.0) {  // the polar axis: the normal there is the axis itself
    g.latitude_rad = z < 0.0 ? -std::numbers::pi / 2.0 : std::numbers::pi / 2.0;
    g.height_m = std::abs(z) - b;
    return g;
  }
  g.longitude_rad = std::atan2(y, x);
  // The parametric latitude as the start, then fixed-point steps on the geodetic latitude
  // (1e-15 rad in 2-3 steps for terrestrial points).
  double lat = bowringLatitude(r, z, std::atan2(z * a, r * b));
  for (int it = 0; it < 5; ++it) {
    const double next =
        bowringLatitude(r, z, std::atan2((1.0 - kFlattening) * std::sin(lat), std::cos(lat)));
    const bool converged = std::abs(next - lat) < 1e-15;
    lat = next;
    if (converged) break;
  }
  g.latitude_rad = lat;
  const double s = std::sin(lat), c = std::cos(lat);
  const double N = a / std::sqrt(1.0 - kEccentricitySquared * s * s);
  // Height from the projection on the normal, well conditioned at all latitudes.
  g.height_m = r * c + z * s - a * a / N;
  return g;
}

Eigen::Vector3d geodeticToEcef(const Geodetic& g) {
  const double s = std::sin(g.latitude_rad), c = std::cos(g.latitude_rad);
  const double N = kSemiMajorAxis / std::sqrt(1.0 - kEccentricitySquared * s * s);
  return Eigen::Vector3d((N + g.height_m) * c * std::cos(g.longitude_rad),
                         (N + g.height_m) * c * std::sin(g.longitude_rad),
                         (N * (1.0 - kEccentricitySquared) + g.height_m) * s);
}

Eigen::Matrix3d rotationEnuToEcef(const Geodetic& g) {
  const double sl = std::sin(g.latitude_rad), cl = std::cos(g.latitude_rad);
  const double so = std::sin(g.longitude_rad), co = std::cos(g.longitude_rad);
  Eigen::Matrix3d R;
  R << -so, -sl * co, cl * co,  //
       co, -sl * so, cl * so,   //
       0.0, cl, sl;
  return R;
}

Eigen::Vector3d ecefToEnu(const Eigen::Vector3d& p_e, const Eigen::Vector3d& origin_e) {
  return rotationEcefToEnu(ecefToGeodetic(origin_e)) * (p_e - origin_e);
}

}  // namespace imgiv::geodesy
