#pragma once
// Satellite position, velocity and clock from broadcast ephemerides, in ECEF (WGS-84 for
// GPS/QZSS, GTRF for Galileo, CGCS2000 for BeiDou, PZ-90.11 for GLONASS; differences ignored).
#include <optional>

#include <Eigen/Core>

#include "imgiv/gnss/ephemeris.h"
#include "imgiv/gnss/navigation_data.h"

namespace imgiv::gnss {

struct SatelliteState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();   // ECEF at transmission time
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero(); // ECEF (rotating frame)
  double clock_bias_s = 0;     // satellite clock offset incl. relativistic correction, no TGD
  double clock_drift_sps = 0;  // s/s
  double ura_m = 0;            // signal-in-space accuracy used for weighting
  int health = 0;
};

/// Keplerian orbit (IS-GPS-200 Table 20-IV; BeiDou GEO per BDS-SIS-ICD-B1I 5.2.4.12) and
/// polynomial clock with the relativistic term -2 sqrt(mu a) e sin(E) / c^2 (IS-GPS-200 20.3.3.3.3.1).
/// t_transmit is the signal transmission time in GPST (the satellite's own time system offset
/// to GPST is applied by the caller only for BeiDou's BDT, which the ephemeris times already carry).
SatelliteState computeSatelliteState(const KeplerEphemeris& eph, const GnssTime& t_transmit);

/// GLONASS: 4th-order Runge-Kutta integration of the PZ-90 equations of motion with J2 and the
/// broadcast luni-solar acceleration (GLONASS ICD A.3.1.2), step at most 60 s.
/// Clock: -tau_n + gamma_n (t - toe).
SatelliteState computeSatelliteState(const GlonassEphemeris& eph, const GnssTime& t_transmit);

/// Selects the ephemeris (NavigationData::select) and computes the state; nullopt when none.
std::optional<SatelliteState> computeSatelliteState(const NavigationData& nav, const SatelliteId& sat,
                                                    const GnssTime& t_transmit);

/// Satellite clock offset only (cheaper, for the transmission time iteration).
double satelliteClockBias(const KeplerEphemeris& eph, const GnssTime& t_transmit);
double satelliteClockBias(const GlonassEphemeris& eph, const GnssTime& t_transmit);

}  // namespace imgiv::gnss
