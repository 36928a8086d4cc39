#include "imgiv/gnss/satellite_state.h"

#include <cmath>
#include <numbers>

#include "imgiv/core/geodesy.h"

namespace imgiv::gnss {
namespace {

// Gravitational constants and Earth rotation rates of each system's ICD.
constexpr double kMuGps = 3.9860050e14;       // IS-GPS-200 20.3.3.4.3
constexpr double kMuGalileo = 3.986004418e14; // Galileo OS SIS ICD 5.1.1
constexpr double kMuBeidou = 3.986004418e14;  // BDS-SIS-ICD-B1I 5.2.4.10 (CGCS2000)
constexpr double kOmegaGps = 7.2921151467e-5;
constexpr double kOmegaGalileo = 7.2921151467e-5;
constexpr double kOmegaBeidou = 7.292115e-5;
// GLONASS ICD 3.1.3 (PZ-90).
constexpr double kMuGlonass = 3.9860044e14;
constexpr double kJ2Glonass = 1.0826257e-3;
constexpr double kReGlonass = 6378136.0;
constexpr double kOmegaGlonass = 7.292115e-5;

struct KeplerPosition {
  Eigen::Vector3d p;
  double ecc_anomaly_sin = 0;  // sin(E) for the relativistic term
  double mu = 0;
  double a = 0;
};

KeplerPosition keplerPosition(const KeplerEphemeris& eph, const GnssTime& t) {
  double mu = kMuGps, omge = kOmegaGps;
  if (eph.sat.system == GnssSystem::kGalileo) { mu = kMuGalileo; omge = kOmegaGalileo; }
  if (eph.sat.system == GnssSystem::kBeidou) { mu = kMuBeidou; omge = kOmegaBeidou; }
  const double a = eph.sqrt_a * eph.sqrt_a;
  const double tk = t - eph.toe;  // IS-GPS-200 Table 20-IV: t_k = t - t_oe
  const double n = std::sqrt(mu / (a * a * a)) + eph.delta_n;
  const double m = eph.m0 + n * tk;
  // Kepler's equation M = E - e sin E by Newton iterations.
  double ek = m, e_prev = 0.0;
  for (int i = 0; i < 30 && std::fabs(ek - e_prev) > 1e-13; ++i) {
    e_prev = ek;
    ek -= (ek - eph.e * std::sin(ek) - m) / (1.0 - eph.e * std::cos(ek));
  }
  const double sin_e = std::sin(ek), cos_e = std::cos(ek);
  double u = std::atan2(std::sqrt(1.0 - eph.e * eph.e) * sin_e, cos_e - eph.e) + eph.omega;
  double r = a * (1.0 - eph.e * cos_e);
  double i = eph.i0 + eph.idot * tk;
  const double sin2u = std::sin(2.0 * u), cos2u = std::cos(2.0 * u);
  u += eph.cus * sin2u + eph.cuc * cos2u;
  r += eph.crs * sin2u + eph.crc * cos2u;
  i += eph.cis * sin2u + eph.cic * cos2u;
  const double x = r * std::cos(u), y = r * std::sin(u), cos_i = std::cos(i);
  KeplerPosition out;
  out.ecc_anomaly_sin = sin_e;
  out.mu = mu;
  out.a = a;
  if (eph.isBeidouGeo()) {
    // BDS-SIS-ICD-B1I 5.2.4.12: the orbit in the inertial frame, then R_Z(omega_e tk) R_X(-5 deg).
    const double o = eph.omega0 + eph.omega_dot * tk - omge * eph.toe_sow;
    const double so = std::sin(o), co = std::cos(o);
    const double xg = x * co - y * cos_i * so;
    const double yg = x * so + y * cos_i * co;
    const double zg = y * std::sin(i);
    const double sino = std::sin(omge * tk), coso = std::cos(omge * tk);
    const double minus5 = -5.0 * std::numbers::pi / 180.0;
    const double s5 = std::sin(minus5), c5 = std::cos(minus5);
    out.p = {xg * coso + yg * sino * c5 + zg * sino * s5,
             -xg * sino + yg * coso * c5 + zg * coso * s5,
             -yg * s5 + zg * c5};
  } else {
    const double o = eph.omega0 + (eph.omega_dot - omge) * tk - omge * eph.toe_sow;
    const double so = std::sin(o), co = std::cos(o);
    out.p = {x * co - y * cos_i * so, x * so + y * cos_i * co, y * std::sin(i)};
  }
  return out;
}

using State6 = Eigen::Matrix<double, 6, 1>;

// GLONASS ICD A.3.1.2: equations of motion in PZ-90 (rotating), with J2 and the broadcast
// luni-solar acceleration held constant.
State6 glonassDerivative(const State6& x, const Eigen::Vector3d& acc) {
  const double r2 = x.head<3>().squaredNorm();
  State6 d = State6::Zero();
  if (r2 <= 0.0) return d;
  const double r3 = r2 * std::sqrt(r2), omg2 = kOmegaGlonass * kOmegaGlonass;
  const double a = 1.5 * kJ2Glonass * kMuGlonass * kReGlonass * kReGlonass / r2 / r3;
  const double b = 5.0 * x(2) * x(2) / r2;
  const double c = -kMuGlonass / r3 - a * (1.0 - b);
  d.head<3>() = x.tail<3>();
  d(3) = (c + omg2) * x(0) + 2.0 * kOmegaGlonass * x(4) + acc.x();
  d(4) = (c + omg2) * x(1) - 2.0 * kOmegaGlonass * x(3) + acc.y();
  d(5) = (c - 2.0 * a) * x(2) + acc.z();
  return d;
}

void glonassRk4Step(double h, State6& x, const Eigen::Vector3d& acc) {
  const State6 k1 = glonassDerivative(x, acc);
  const State6 k2 = glonassDerivative(x + 0.5 * h * k1, acc);
  const State6 k3 = glonassDerivative(x + 0.5 * h * k2, acc);
  const State6 k4 = glonassDerivative(x + h * k3, acc);
  x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace

double satelliteClockBias(const KeplerEphemeris& eph, const GnssTime& t) {
  // IS-GPS-200 20.3.3.3.3.1, t - toc corrected by the clock itself (two iterations).
  const double ts = t - eph.toc;
  double dt = ts;
  for (int i = 0; i < 2; ++i) dt = ts - (eph.af0 + eph.af1 * dt + eph.af2 * dt * dt);
  return eph.af0 + eph.af1 * dt + eph.af2 * dt * dt;
}

double satelliteClockBias(const GlonassEphemeris& eph, const GnssTime& t) {
  const double ts = t - eph.toe;
  double dt = ts;
  for (int i = 0; i < 2; ++i) dt = ts - (-eph.tau_n + eph.gamma_n * dt);
  return -eph.tau_n + eph.gamma_n * dt;
}

SatelliteState computeSatelliteState(const KeplerEphemeris& eph, const GnssTime& t) {
  SatelliteState s;
  const KeplerPosition kp = keplerPosition(eph, t);
  // Velocity by a central difference of the closed-form orbit (error ~1e-6 m/s at 1 ms step).
  constexpr double kStep = 1e-3;
  const Eigen::Vector3d p1 = keplerPosition(eph, t + kStep).p;
  const Eigen::Vector3d p0 = keplerPosition(eph, t - kStep).p;
  s.position_m = kp.p;
  s.velocity_mps = (p1 - p0) / (2.0 * kStep);
  const double dt = t - eph.toc;
  const double rel = -2.0 * std::sqrt(kp.mu * kp.a) * eph.e * kp.ecc_anomaly_sin /
                     (geodesy::kSpeedOfLight * geodesy::kSpeedOfLight);
  s.clock_bias_s = satelliteClockBias(eph, t) + rel;
  s.clock_drift_sps = eph.af1 + 2.0 * eph.af2 * dt;
  s.ura_m = eph.ura_m;
  s.health = eph.health;
  return s;
}

SatelliteState computeSatelliteState(const GlonassEphemeris& eph, const GnssTime& t) {
  SatelliteState s;
  constexpr double kMaxStep = 60.0;
  double remaining = t - eph.toe;
  State6 x;
  x.head<3>() = eph.position_m;
  x.tail<3>() = eph.velocity_mps;
  double h = remaining < 0.0 ? -kMaxStep : kMaxStep;
  while (std::fabs(remaining) > 1e-9) {
    if (std::fabs(remaining) < kMaxStep) h = remaining;
    glonassRk4Step(h, x, eph.acceleration_mps2);
    remaining -= h;
  }
  s.position_m = x.head<3>();
  s.velocity_mps = x.tail<3>();
  s.clock_bias_s = satelliteClockBias(eph, t);
  s.clock_drift_sps = eph.gamma_n;
  s.ura_m = 5.0;  // RTKLIB ERREPH_GLO
  s.health = eph.health;
  return s;
}

std::optional<SatelliteState> computeSatelliteState(const NavigationData& nav, const SatelliteId& sat,
                                                    const GnssTime& t) {
  const SelectedEphemeris sel = nav.select(sat, t);
  if (sel.kepler != nullptr) return computeSatelliteState(*sel.kepler, t);
  if (sel.glonass != nullptr) return computeSatelliteState(*sel.glonass, t);
  return std::nullopt;
}

}  // namespace imgiv::gnss
