#include "imgiv/gnss/rinex_navigation_writer.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "imgiv/gnss/rinex_observation_writer.h"

namespace imgiv::gnss {
namespace {

std::string fmt(const char* format, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, args...);
  return buf;
}

std::string num(double v) { return fmt("%19.12E", v); }

std::string epochText(const SatelliteId& sat, const CalendarTime& c) {
  return fmt("%s %04d %02d %02d %02d %02d %02d", sat.toString().c_str(), c.year, c.month, c.day,
             c.hour, c.minute, static_cast<int>(c.second + 0.5));
}

void orbitLine(std::ostream& os, double a, double b, double c, double d) {
  os << "    " << num(a) << num(b) << num(c) << num(d) << "\n";
}

void writeKepler(std::ostream& os, const KeplerEphemeris& e) {
  CalendarTime toc;
  if (e.sat.system == GnssSystem::kBeidou)
    toc = (e.toc.rounded(1.0) - kGpsMinusBdtSeconds).toCalendar();  // BDT
  else
    toc = e.toc.rounded(1.0).toCalendar();
  os << epochText(e.sat, toc) << num(e.af0) << num(e.af1) << num(e.af2) << "\n";
  orbitLine(os, e.iode, e.crs, e.delta_n, e.m0);
  orbitLine(os, e.cuc, e.e, e.cus, e.sqrt_a);
  orbitLine(os, e.toe_sow, e.cic, e.omega0, e.cis);
  orbitLine(os, e.i0, e.crc, e.omega, e.omega_dot);
  switch (e.sat.system) {
    case GnssSystem::kGalileo:
      orbitLine(os, e.idot, e.data_source, e.week, 0.0);
      orbitLine(os, e.ura_m, e.health, e.tgd[0], e.tgd[1]);
      os << "    " << num(e.transmission_time_sow) << "\n";
      break;
    case GnssSystem::kBeidou:
      orbitLine(os, e.idot, 0.0, e.week, 0.0);
      orbitLine(os, e.ura_m, e.health, e.tgd[0], e.tgd[1]);
      os << "    " << num(e.transmission_time_sow) << num(e.iodc) << "\n";
      break;
    default:  // GPS, QZSS
      orbitLine(os, e.idot, e.code_on_l2, e.week, e.l2p_flag);
      orbitLine(os, e.ura_m, e.health, e.tgd[0], e.iodc);
      os << "    " << num(e.transmission_time_sow) << num(e.fit_interval_h) << "\n";
      break;
  }
}

void writeGlonass(std::ostream& os, const GlonassEphemeris& e) {
  const GnssTime toe = e.toe.rounded(1.0);
  const CalendarTime utc = toe.toUtc();
  // Message frame time: seconds of the UTC week (RINEX 3.04 Table A10).
  const GnssTime frame_utc = e.frame_time - static_cast<double>(leapSecondsAt(e.frame_time));
  os << epochText(e.sat, utc) << num(-e.tau_n) << num(e.gamma_n) << num(frame_utc.tow()) << "\n";
  const Eigen::Vector3d p = e.position_m / 1e3, v = e.velocity_mps / 1e3, a = e.acceleration_mps2 / 1e3;
  orbitLine(os, p.x(), v.x(), a.x(), e.health);
  orbitLine(os, p.y(), v.y(), a.y(), e.frequency_channel);
  orbitLine(os, p.z(), v.z(), a.z(), e.age_days);
}

void ionoLine(std::ostream& os, const char* label, const std::array<double, 4>& c) {
  os << rinexHeaderLine(fmt("%-4s %12.4E%12.4E%12.4E%12.4E", label, c[0], c[1], c[2], c[3]),
                        "IONOSPHERIC CORR");
}

}  // namespace

void writeRinexNavigation(std::ostream& os, const NavigationData& nav, const std::string& program) {
  os << rinexHeaderLine(fmt("%9.2f%11s%-20s%-20s", 3.04, "", "N: GNSS NAV DATA", "M: MIXED"),
                        "RINEX VERSION / TYPE");
  os << rinexHeaderLine(fmt("%-20.20s%-20.20s%-20.20s", program.c_str(), "", ""), "PGM / RUN BY / DATE");
  if (nav.gps_klobuchar) {
    ionoLine(os, "GPSA", nav.gps_klobuchar->alpha);
    ionoLine(os, "GPSB", nav.gps_klobuchar->beta);
  }
  if (nav.galileo_nequick) {
    const auto& g = *nav.galileo_nequick;
    ionoLine(os, "GAL", {g[0], g[1], g[2], 0.0});
  }
  if (nav.beidou_klobuchar) {
    ionoLine(os, "BDSA", nav.beidou_klobuchar->alpha);
    ionoLine(os, "BDSB", nav.beidou_klobuchar->beta);
  }
  if (nav.leap_seconds) os << rinexHeaderLine(fmt("%6d", *nav.leap_seconds), "LEAP SECONDS");
  os << rinexHeaderLine("", "END OF HEADER");
  for (const auto& [sat, list] : nav.kepler())
    for (const auto& e : list) writeKepler(os, e);
  for (const auto& [sat, list] : nav.glonass())
    for (const auto& e : list) writeGlonass(os, e);
}

void writeRinexNavigationFile(const std::string& path, const NavigationData& nav,
                              const std::string& program) {
  std::ofstream os(path);
  if (!os) throw std::runtime_error("RINEX navigation writer: cannot open '" + path + "'");
  writeRinexNavigation(os, nav, program);
}

}  // namespace imgiv::gnss
