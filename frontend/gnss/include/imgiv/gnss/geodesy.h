#pragma once
// WGS-84 geodesy: geodetic <-> ECEF, the local ENU rotation, elevation/azimuth, and the
// geometric range with the Sagnac (Earth rotation) correction (IS-GPS-200 20.3.3.4.3.4).
#include <Eigen/Core>

namespace imgiv::gnss {

inline constexpr double kSpeedOfLight = 299792458.0;        // m/s
inline constexpr double kWgs84A = 6378137.0;                // semi-major axis (m)
inline constexpr double kWgs84F = 1.0 / 298.257223563;      // flattening
inline constexpr double kOmegaEarth = 7.2921151467e-5;      // WGS-84 Earth rotation rate (rad/s)
inline constexpr double kPi = 3.14159265358979323846;

/// Geodetic latitude (rad), longitude (rad) and ellipsoidal height (m).
struct Geodetic {
  double lat = 0;
  double lon = 0;
  double h = 0;
};

Geodetic ecefToGeodetic(const Eigen::Vector3d& p_ecef);
Eigen::Vector3d geodeticToEcef(const Geodetic& g);
/// Rows are the east, north and up unit vectors in ECEF: v_enu = R * v_ecef.
Eigen::Matrix3d ecefToEnuRotation(const Geodetic& g);
Eigen::Vector3d ecefToEnu(const Eigen::Vector3d& p_ecef, const Eigen::Vector3d& origin_ecef);

struct ElevationAzimuth {
  double elevation = 0;  // rad
  double azimuth = 0;    // rad, from north, clockwise, in [0, 2 pi)
};
/// Of a satellite seen from a receiver (both ECEF). A receiver at the centre of the Earth
/// (first iteration of a solver) sees every satellite at 90 deg.
ElevationAzimuth elevationAzimuth(const Eigen::Vector3d& rx_ecef, const Eigen::Vector3d& sat_ecef);

/// omega_e (x_s y_r - y_s x_r) / c: the range change from the Earth rotation during the signal
/// travel (m).
double sagnacCorrection(const Eigen::Vector3d& rx_ecef, const Eigen::Vector3d& sat_ecef);

/// |sat - rx| + Sagnac correction; the unit line-of-sight vector rx->sat in los when given.
double geometricRange(const Eigen::Vector3d& sat_ecef, const Eigen::Vector3d& rx_ecef,
                      Eigen::Vector3d* los = nullptr);

}  // namespace imgiv::gnss
