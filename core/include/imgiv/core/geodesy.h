#pragma once
// WGS-84 geodesy: the ellipsoid and the constants of the GNSS models, geodetic ↔ ECEF, and the
// local east-north-up (ENU) frame at a point. Latitude and longitude in radians, lengths in m.
// The ellipsoid is NIMA TR8350.2 (table 3.1); ω_e and c are the values IS-GPS-200 uses
// (20.3.3.4.3, 20.3.4.3), which are WGS-84's.
#include <Eigen/Core>

namespace imgiv::geodesy {

inline constexpr double kSemiMajorAxis = 6378137.0;           // a [m]
inline constexpr double kFlattening = 1.0 / 298.257223563;    // f
inline constexpr double kSemiMinorAxis = kSemiMajorAxis * (1.0 - kFlattening);  // b [m]
inline constexpr double kEccentricitySquared = kFlattening * (2.0 - kFlattening);  // e² (first)
inline constexpr double kEarthRotationRate = 7.2921151467e-5;  // ω_e [rad/s]
inline constexpr double kSpeedOfLight = 299792458.0;           // c [m/s]

struct Geodetic {
  double latitude_rad = 0.0;
  double longitude_rad = 0.0;
  double height_m = 0.0;  // above the ellipsoid
};

/// ECEF → geodetic: Bowring's (1976) start, then fixed-point steps on the latitude; within
/// 1e-15 rad and 1e-15 |p| m of the exact solution from 50 km off the centre outwards. Inside
/// the ellipsoid's evolute (within e²a ≈ 42.7 km of the centre, where a point lies on several
/// normals) the steps need not converge and the result, finite, can be kilometres off. On the
/// polar axis, the centre included (a solver's start), the result is exact: latitude ±π/2
/// (+π/2 for z = 0), longitude 0, height |z| − b.
Geodetic ecefToGeodetic(const Eigen::Vector3d& p_e);
/// Geodetic → ECEF [m].
Eigen::Vector3d geodeticToEcef(const Geodetic& g);
/// R_n^e at g's latitude and longitude: its columns are the east, north and up unit vectors
/// in ECEF, v_ecef = R_n^e v_enu.
Eigen::Matrix3d rotationEnuToEcef(const Geodetic& g);
/// R_e^n = (R_n^e)ᵀ: its rows are the east, north and up unit vectors, v_enu = R_e^n v_ecef.
inline Eigen::Matrix3d rotationEcefToEnu(const Geodetic& g) { return rotationEnuToEcef(g).transpose(); }
/// ENU coordinates of p_e in the frame at origin_e (both ECEF).
Eigen::Vector3d ecefToEnu(const Eigen::Vector3d& p_e, const Eigen::Vector3d& origin_e);

}  // namespace imgiv::geodesy
