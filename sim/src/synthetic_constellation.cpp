#include "imgiv/sim/synthetic_constellation.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include <Eigen/Geometry>

#include "imgiv/gnss/satellite_state.h"
#include "imgiv/sim/random.h"

namespace imgiv::sim {
namespace {
using gnss::GnssSystem;
using gnss::GnssTime;
using gnss::KeplerEphemeris;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kMu = 3.986004418e14;      // Galileo, BeiDou (CGCS2000)
constexpr double kMuGps = 3.9860050e14;     // IS-GPS-200 (what the orbit formulas use for GPS)
constexpr double kOmegaE = 7.2921151467e-5;
constexpr double kOmegaBds = 7.292115e-5;

// What a RINEX D19.12 field holds: 13 significant digits.
double rinexRound(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12E", v);
  return std::strtod(buf, nullptr);
}

void roundRecord(KeplerEphemeris& e) {
  for (double* v : {&e.sqrt_a, &e.e, &e.i0, &e.omega0, &e.omega, &e.m0, &e.delta_n, &e.idot, &e.omega_dot,
                    &e.af0, &e.af1, &e.af2, &e.tgd[0], &e.tgd[1], &e.ura_m})
    *v = rinexRound(*v);
}

double wrap2pi(double a) {
  a = std::fmod(a, 2.0 * kPi);
  return a < 0 ? a + 2.0 * kPi : a;
}
double wrapPi(double a) {
  a = wrap2pi(a);
  return a > kPi ? a - 2.0 * kPi : a;
}

struct Orbit {
  double a, e, i, node_ecef_at_ref, omega, m_at_ref;  // node: ECEF longitude at the reference time
  bool geo = false;
  double geo_lon = 0.0;
};

// A Keplerian record of `orbit` (defined at reference time ref) for reference epoch toe.
KeplerEphemeris keplerRecord(const gnss::SatelliteId& sat, const Orbit& o, const GnssTime& ref,
                             const GnssTime& toe, double toe_sow, int week, double af0_ref, double af1,
                             double tgd0, double tgd1, int iode, gnss::EphemerisSource source) {
  KeplerEphemeris e;
  e.sat = sat;
  e.toe = toe;
  e.toc = toe;
  e.toe_sow = toe_sow;
  e.week = week;
  e.transmission_time_sow = toe_sow - 60.0 < 0 ? toe_sow : toe_sow - 60.0;
  const double dt = toe - ref;
  const double omge = sat.system == GnssSystem::kBeidou ? kOmegaBds : kOmegaE;
  // Mean motion with the constant of the system's ICD, so that records of different toe describe
  // the same orbit.
  const double mu = sat.system == GnssSystem::kGps ? kMuGps : kMu;
  const double n = std::sqrt(mu / (o.a * o.a * o.a));
  e.sqrt_a = std::sqrt(o.a);
  e.e = o.e;
  e.omega = o.omega;
  if (o.geo) {
    // BDS GEO frame (BDS-SIS-ICD-B1I 5.2.4.12 as gnss::computeSatelliteState implements it):
    // with i0 = 5° and Ω0 - ω_e toe = π the rotated orbit is equatorial and the longitude is
    // u - ω_e t_k + π; a = geostationary radius makes it constant.
    e.i0 = 5.0 * kDeg;
    e.omega0 = wrapPi(kPi + omge * toe_sow);
    e.omega_dot = 0.0;
    e.m0 = wrapPi(o.geo_lon - kPi - o.omega);
  } else {
    const double omega_dot = -8.0e-9;
    e.i0 = o.i;
    e.omega_dot = omega_dot;
    // ECEF node longitude at toe = node at ref + (Ω̇ - ω_e) dt; Ω0 = node_toe + ω_e toe_sow.
    const double node_toe = o.node_ecef_at_ref + (omega_dot - omge) * dt;
    e.omega0 = wrapPi(node_toe + omge * toe_sow);
    e.m0 = wrapPi(o.m_at_ref + n * dt);
  }
  e.af0 = af0_ref + af1 * dt;
  e.af1 = af1;
  e.af2 = 0.0;
  e.tgd[0] = tgd0;
  e.tgd[1] = tgd1;
  e.iode = iode;
  e.iodc = iode;
  e.health = 0;
  e.ura_m = 2.0;
  e.fit_interval_h = sat.system == GnssSystem::kGps ? 4.0 : 0.0;
  e.source = source;
  if (sat.system == GnssSystem::kGalileo) e.data_source = 517;  // I/NAV E1-B + E5b, clock E5b/E1
  roundRecord(e);
  return e;
}

// Reference epochs of one system on a grid of `step` seconds of its own week, covering the span.
template <typename F>
void forEachToe(const GnssTime& first, const GnssTime& last, double step, double system_offset_s, F&& f) {
  // system_offset_s: GPST - system time (14 s for BDT).
  const GnssTime sys_first = first - system_offset_s;
  const double k0 = std::floor(sys_first.tow() / step);
  for (int k = 0;; ++k) {
    const GnssTime toe_sys = GnssTime::fromWeekTow(sys_first.week(), (k0 + k) * step);
    const GnssTime toe = toe_sys + system_offset_s;
    f(toe, k);
    if (toe > last) break;
  }
}

constexpr int kGlonassChannels[24] = {1, -4, 5, 6, 1, -4, 5, 6, -2, -7, 0, -1,
                                      -2, -7, 0, -1, 4, -3, 3, 2, 4, -3, 3, 2};
}  // namespace

int syntheticGlonassChannel(int slot) { return (slot >= 1 && slot <= 24) ? kGlonassChannels[slot - 1] : 0; }

gnss::NavigationData makeSyntheticConstellation(const GnssTime& start, double duration_s, std::uint64_t seed,
                                                const ConstellationSelection& systems) {
  gnss::NavigationData nav;
  Rng rng = makeRng(seed, RngStream::kConstellation);
  const GnssTime first = start - 3600.0, last = start + duration_s + 3600.0;
  const GnssTime ref = start;

  // Typical broadcast Klobuchar coefficients (a mid-activity day); used for every system.
  gnss::KlobucharCoefficients klob;
  klob.alpha = {1.1176e-08, 7.4506e-09, -5.9605e-08, -5.9605e-08};
  klob.beta = {9.0112e+04, 1.6384e+04, -1.9661e+05, -6.5536e+04};
  nav.gps_klobuchar = klob;
  nav.beidou_klobuchar = klob;
  nav.leap_seconds = gnss::leapSecondsAt(start);

  auto clockAndDelays = [&rng](double tgd_sigma, double* af0, double* af1, double* t0, double* t1) {
    *af0 = rng.uniform(-5e-4, 5e-4);
    *af1 = 1e-11 * rng.gaussian();
    *t0 = tgd_sigma * rng.gaussian();
    *t1 = tgd_sigma * rng.gaussian();
  };
  auto meoOrbit = [&rng](double a, double inc, double node, double m) {
    Orbit o;
    o.a = a + rng.uniform(-2000.0, 2000.0);
    o.e = rng.uniform(0.001, 0.015);
    o.i = (inc + rng.uniform(-1.0, 1.0)) * kDeg;
    o.node_ecef_at_ref = node;
    o.omega = rng.uniform(-kPi, kPi);
    o.m_at_ref = m - o.omega;  // argument of latitude at ref ≈ m (e small)
    return o;
  };

  if (systems.gps) {
    const double node0 = rng.uniform(0.0, 2.0 * kPi);
    for (int p = 0; p < 6; ++p)
      for (int s = 0; s < 5; ++s) {
        const int prn = p * 5 + s + 1;
        const Orbit o = meoOrbit(26559.7e3, 55.0, node0 + p * 60.0 * kDeg,
                                 (s * 72.0 + p * 12.0 + rng.uniform(-4.0, 4.0)) * kDeg);
        double af0, af1, t0, t1;
        clockAndDelays(3e-9, &af0, &af1, &t0, &t1);
        forEachToe(first, last, 7200.0, 0.0, [&](const GnssTime& toe, int k) {
          nav.add(keplerRecord({GnssSystem::kGps, prn}, o, ref, toe, toe.tow(), toe.week(), af0, af1, t0, 0.0,
                               (k * 7 + prn) % 256, gnss::EphemerisSource::kGpsLnav));
        });
      }
  }
  if (systems.galileo) {
    static const int kPrns[24] = {1, 2, 3, 4, 5, 7, 8, 9, 11, 12, 13, 14, 15, 19, 21, 24, 25, 26, 27, 30, 31, 33, 34, 36};
    const double node0 = rng.uniform(0.0, 2.0 * kPi);
    for (int p = 0; p < 3; ++p)
      for (int s = 0; s < 8; ++s) {
        const int prn = kPrns[p * 8 + s];
        const Orbit o = meoOrbit(29600.3e3, 56.0, node0 + p * 120.0 * kDeg, (s * 45.0 + p * 15.0) * kDeg);
        double af0, af1, t0, t1;
        clockAndDelays(1.5e-9, &af0, &af1, &t0, &t1);
        forEachToe(first, last, 3600.0, 0.0, [&](const GnssTime& toe, int k) {
          nav.add(keplerRecord({GnssSystem::kGalileo, prn}, o, ref, toe, toe.tow(), toe.week(), af0, af1, t0, t1,
                               (k * 5 + prn) % 1024, gnss::EphemerisSource::kGalileoInav));
        });
      }
  }
  if (systems.beidou) {
    auto addBds = [&](int prn, const Orbit& o) {
      double af0, af1, t0, t1;
      clockAndDelays(4e-9, &af0, &af1, &t0, &t1);
      const bool geo = o.geo;
      forEachToe(first, last, 3600.0, gnss::kGpsMinusBdtSeconds, [&](const GnssTime& toe, int k) {
        const GnssTime bdt = toe - gnss::kGpsMinusBdtSeconds;
        nav.add(keplerRecord({GnssSystem::kBeidou, prn}, o, ref, toe, bdt.tow(), bdt.week() - gnss::kBdtWeekOffset,
                             af0, af1, t0, t1, (k + 1) % 32,
                             geo ? gnss::EphemerisSource::kBeidouD2 : gnss::EphemerisSource::kBeidouD1));
      });
    };
    const double a_geo = std::cbrt(kMu / (kOmegaBds * kOmegaBds));
    const double geo_lon[5] = {140.0, 80.0, 110.5, 160.0, 58.75};
    for (int k = 0; k < 5; ++k) {
      Orbit o{};
      o.a = a_geo;
      o.e = 2e-4;
      o.omega = rng.uniform(-kPi, kPi);
      o.geo = true;
      o.geo_lon = geo_lon[k] * kDeg;
      addBds(k + 1, o);
    }
    // IGSO: node longitude at ref and argument of latitude u0 with node + u0 = 118° E, so that
    // each crosses the equator northwards at 118° E (n ≈ ω_e).
    const int igso[7] = {6, 7, 8, 9, 10, 13, 16};
    for (int k = 0; k < 7; ++k) {
      Orbit o{};
      o.a = a_geo;
      o.e = rng.uniform(0.002, 0.008);
      o.i = 55.0 * kDeg;
      o.node_ecef_at_ref = (118.0 + k * 360.0 / 7.0) * kDeg;
      o.omega = rng.uniform(-kPi, kPi);
      o.m_at_ref = -k * 360.0 / 7.0 * kDeg - o.omega;
      addBds(igso[k], o);
    }
    static const int kMeo[24] = {11, 12, 14, 19, 20, 21, 22, 23, 24, 25, 26, 27,
                                 28, 29, 30, 32, 33, 34, 35, 36, 37, 41, 42, 43};
    const double node0 = rng.uniform(0.0, 2.0 * kPi);
    for (int p = 0; p < 3; ++p)
      for (int s = 0; s < 8; ++s)
        addBds(kMeo[p * 8 + s], meoOrbit(27906.1e3, 55.0, node0 + p * 120.0 * kDeg, (s * 45.0 + p * 15.0) * kDeg));
  }
  if (systems.glonass) {
    // First toe: the UTC quarter hour hh:15 or hh:45 at or before `first`.
    const int leap = gnss::leapSecondsAt(start);
    const GnssTime first_utc = first - leap;  // as a GPST-scale value holding UTC
    const double half_hour = 1800.0;
    const double base = std::floor((first_utc.tow() - 900.0) / half_hour) * half_hour + 900.0;
    const double node0 = rng.uniform(0.0, 2.0 * kPi);
    for (int slot = 1; slot <= 24; ++slot) {
      const int p = (slot - 1) / 8, s = (slot - 1) % 8;
      const double a = 25508.0e3 + rng.uniform(-1000.0, 1000.0);
      const double inc = (64.8 + rng.uniform(-0.5, 0.5)) * kDeg;
      const double node = node0 + p * 120.0 * kDeg;   // ECEF node longitude at the first toe
      const double u = (s * 45.0 + p * 15.0) * kDeg;   // argument of latitude at the first toe
      const double e = rng.uniform(0.0005, 0.002);
      const double w = rng.uniform(-kPi, kPi);
      // Inertial state at the first toe (frame aligned with ECEF at that instant), then ECEF.
      const double m = u - w;
      double E = m;
      for (int it = 0; it < 20; ++it) E -= (E - e * std::sin(E) - m) / (1.0 - e * std::cos(E));
      const double nu = std::atan2(std::sqrt(1 - e * e) * std::sin(E), std::cos(E) - e);
      const double r = a * (1 - e * std::cos(E));
      const double pp = a * (1 - e * e), h = std::sqrt(kMu * pp);
      const double arg = nu + w;
      const Eigen::Vector3d p_orb(r * std::cos(arg), r * std::sin(arg), 0.0);
      const Eigen::Vector3d v_orb(-kMu / h * (std::sin(arg) + e * std::sin(w)),
                                  kMu / h * (std::cos(arg) + e * std::cos(w)), 0.0);
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(node, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(inc, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      const Eigen::Vector3d r_i = R * p_orb, v_i = R * v_orb;
      const Eigen::Vector3d omega(0.0, 0.0, kOmegaE);
      gnss::GlonassEphemeris g;
      g.sat = {GnssSystem::kGlonass, slot};
      g.toe = GnssTime::fromWeekTow(first_utc.week(), base) + leap;
      g.frame_time = g.toe - 900.0;
      g.position_m = r_i;
      g.velocity_mps = v_i - omega.cross(r_i);
      g.tau_n = rinexRound(rng.uniform(-3e-4, 3e-4));
      g.gamma_n = rinexRound(1e-12 * std::round(rng.gaussian() * 2.0));
      g.frequency_channel = syntheticGlonassChannel(slot);
      g.health = 0;
      g.age_days = 0;
      // RINEX holds km with 13 digits.
      for (int c = 0; c < 3; ++c) {
        g.position_m[c] = rinexRound(g.position_m[c] / 1e3) * 1e3;
        g.velocity_mps[c] = rinexRound(g.velocity_mps[c] / 1e3) * 1e3;
      }
      nav.add(g);
      while (g.toe <= last) {
        const gnss::SatelliteState st = gnss::computeSatelliteState(g, g.toe + half_hour);
        const double clk_dt = half_hour;
        g.toe = g.toe + half_hour;
        g.frame_time = g.toe - 900.0;
        for (int c = 0; c < 3; ++c) {
          g.position_m[c] = rinexRound(st.position_m[c] / 1e3) * 1e3;
          g.velocity_mps[c] = rinexRound(st.velocity_mps[c] / 1e3) * 1e3;
        }
        g.tau_n = rinexRound(g.tau_n - g.gamma_n * clk_dt);
        nav.add(g);
      }
    }
  }
  nav.finalize();
  return nav;
}

}  // namespace imgiv::sim
