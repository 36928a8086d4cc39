#pragma once
// Broadcast ephemerides as they come in RINEX navigation files (RINEX 3.04 Tables A6-A16).
// Times are GPST (GnssTime); BeiDou and GLONASS times are converted on reading, the raw
// broadcast reference values are kept alongside where the orbit formulas need them.
#include <Eigen/Core>

#include "imgiv/gnss/gnss_time.h"
#include "imgiv/gnss/satellite_id.h"

namespace imgiv::gnss {

/// Which navigation message an ephemeris came from.
enum class EphemerisSource : std::uint8_t {
  kUnknown = 0,
  kGpsLnav,
  kQzssLnav,
  kGalileoInav,  // data source bits 0 (E1-B) or 2 (E5b-I)
  kGalileoFnav,  // data source bit 1 (E5a-I)
  kBeidouD1,     // MEO/IGSO
  kBeidouD2,     // GEO
};

/// Keplerian broadcast ephemeris of GPS, QZSS, Galileo and BeiDou (IS-GPS-200 20.3.3.4,
/// Galileo OS SIS ICD 5.1.1, BDS-SIS-ICD-B1I 5.2.4). Angles in rad, rates in rad/s.
struct KeplerEphemeris {
  SatelliteId sat;
  GnssTime toc;         // clock reference time (GPST)
  GnssTime toe;         // ephemeris reference time (GPST)
  double toe_sow = 0;   // toe as broadcast, seconds of week in the system's own time (BDT for BeiDou)
  int week = 0;         // week as broadcast (GPS week for G/J/E as in RINEX, BDT week for C)
  double transmission_time_sow = 0;  // transmission time of message, seconds of week (as broadcast)

  double sqrt_a = 0;     // sqrt(m)
  double e = 0;          // eccentricity
  double i0 = 0;         // inclination at toe
  double omega0 = 0;     // longitude of ascending node at weekly epoch
  double omega = 0;      // argument of perigee
  double m0 = 0;         // mean anomaly at toe
  double delta_n = 0;    // mean motion difference (rad/s)
  double idot = 0;       // rate of inclination (rad/s)
  double omega_dot = 0;  // rate of right ascension (rad/s)
  double cuc = 0, cus = 0;  // argument of latitude corrections (rad)
  double crc = 0, crs = 0;  // orbit radius corrections (m)
  double cic = 0, cis = 0;  // inclination corrections (rad)

  double af0 = 0;  // clock bias (s)
  double af1 = 0;  // clock drift (s/s)
  double af2 = 0;  // clock drift rate (s/s^2)

  /// Group delays (s). GPS/QZSS: tgd[0] = TGD (L1/L2). Galileo: tgd[0] = BGD E5a/E1,
  /// tgd[1] = BGD E5b/E1. BeiDou: tgd[0] = TGD1 (B1I/B3I), tgd[1] = TGD2 (B2I/B3I).
  double tgd[2] = {0, 0};

  int iode = 0;    // IODE (GPS/QZSS), IODnav (Galileo), AODE (BeiDou)
  int iodc = 0;    // IODC (GPS/QZSS), AODC (BeiDou)
  int health = 0;  // SV health (GPS 6 bits, Galileo health/DVS bits, BeiDou SatH1); 0 = healthy
  double ura_m = 0;           // URA (GPS/QZSS/BeiDou) or SISA (Galileo), metres
  double fit_interval_h = 0;  // fit interval (hours, GPS/QZSS); 0 = unknown (4 h assumed)
  int code_on_l2 = 0;         // GPS codes on L2 channel
  int l2p_flag = 0;           // GPS L2 P data flag
  int data_source = 0;        // Galileo data sources field (RINEX 3.04 A8), raw bits
  EphemerisSource source = EphemerisSource::kUnknown;

  /// BeiDou GEO satellites use the rotated frame of BDS-SIS-ICD-B1I Table 5-11 (C01-C05, C59-C63).
  bool isBeidouGeo() const {
    return sat.system == GnssSystem::kBeidou && (sat.prn <= 5 || sat.prn >= 59);
  }
};

/// GLONASS broadcast ephemeris (GLONASS ICD 5.1, RINEX 3.04 Table A10), PZ-90 Cartesian state
/// at toe, stored in metres (RINEX gives km).
struct GlonassEphemeris {
  SatelliteId sat;
  GnssTime toe;            // reference time of the state (GPST; RINEX gives UTC)
  GnssTime frame_time;     // message frame time tk (GPST)
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();  // luni-solar acceleration
  double tau_n = 0;        // clock bias tau_n (s); the satellite clock offset is -tau_n + gamma_n * dt
  double gamma_n = 0;      // relative frequency bias
  int frequency_channel = 0;  // k, -7..+6
  int health = 0;          // Bn (0 = healthy)
  int age_days = 0;        // En, age of operational information
};

}  // namespace imgiv::gnss
