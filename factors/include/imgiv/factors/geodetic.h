#pragma once
// WGS-84 geodetic coordinates and the ENU frame at a point (NIMA TR8350.2; Bowring 1976).
// Used to build R_n^e of the anchor in eq. (6); latitude and longitude in radians.
#include <Eigen/Core>

namespace imgiv::factors {

/// WGS-84 ellipsoid (NIMA TR8350.2, table 3.1) and the constants of the GNSS models.
namespace wgs84 {
inline constexpr double kSemiMajorAxis = 6378137.0;               // a [m]
inline constexpr double kFlattening = 1.0 / 298.257223563;        // f
inline constexpr double kEarthRotationRate = 7.2921151467e-5;     // ω_e [rad/s] (IS-GPS-200)
inline constexpr double kSpeedOfLight = 299792458.0;              // c [m/s]
}  // namespace wgs84

struct Geodetic {
  double latitude_rad = 0.0;
  double longitude_rad = 0.0;
  double height_m = 0.0;  // above the ellipsoid
};

/// ECEF [m] → geodetic. Bowring's start and Newton-like refinement; better than 1e-9 m
/// anywhere outside a few km of the Earth's centre.
Geodetic ecefToGeodetic(const Eigen::Vector3d& p_e);
/// Geodetic → ECEF [m].
Eigen::Vector3d geodeticToEcef(const Geodetic& g);
/// R_n^e: columns are the east, north and up unit vectors at (lat, lon), in ECEF.
Eigen::Matrix3d rotationEnuToEcef(double latitude_rad, double longitude_rad);

}  // namespace imgiv::factors
