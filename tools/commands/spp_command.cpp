// imgiv spp: single point positioning with RAIM FDE from RINEX observation and navigation files.
// Writes an RTKLIB-compatible .pos (rtkplot reads it) and a per-epoch CSV.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <imgiv/core/geodesy.h>
#include <imgiv/gnss/rinex_navigation_reader.h>
#include <imgiv/gnss/rinex_observation_reader.h>
#include <imgiv/gnss/spp.h>

#include "command_registry.h"

namespace {

using namespace imgiv::gnss;

struct Opts {
  std::string obs;
  std::vector<std::string> nav;
  std::string systems = "GRECJ";
  std::string out;
  std::string csv;
  double elevation_mask_deg = 15.0;
  double cn0_mask = 0.0;
  double p_fa = 1e-3;
  double p_md = 1e-3;
  double p_hmi = 1e-7;
  bool no_raim = false;
  bool beidou_klobuchar = false;
};

double signedSqrt(double v) { return v < 0.0 ? -std::sqrt(-v) : std::sqrt(v); }

int run(const Opts& o) {
  const auto t0 = std::chrono::steady_clock::now();
  SppOptions options;
  options.systems.clear();
  for (char c : o.systems) {
    auto s = systemFromLetter(c);
    if (!s || c == ' ') throw std::runtime_error(std::string("--systems: unknown constellation letter '") + c + "' (use G R E C J)");
    options.systems.insert(*s);
  }
  options.elevation_mask_rad = o.elevation_mask_deg * std::numbers::pi / 180.0;
  options.cn0_mask_dbhz = o.cn0_mask;
  options.raim.p_fa = o.p_fa;
  options.raim.p_md = o.p_md;
  options.raim.p_hmi = o.p_hmi;
  options.raim.enabled = !o.no_raim;
  options.beidou_klobuchar = o.beidou_klobuchar;

  NavigationReadStats nav_stats;
  const NavigationData nav = readRinexNavigationFiles(o.nav, &nav_stats);
  const ObservationData obs = readRinexObservation(o.obs);
  SppSolver solver(nav, obs.header, options);

  std::unique_ptr<std::ofstream> pos, csv;
  if (!o.out.empty()) {
    pos = std::make_unique<std::ofstream>(o.out);
    if (!*pos) throw std::runtime_error("cannot write '" + o.out + "'");
    *pos << "% program   : imgiv spp\n% inp file  : " << o.obs << "\n";
    for (const auto& n : o.nav) *pos << "% inp file  : " << n << "\n";
    *pos << "% elev mask : " << o.elevation_mask_deg << " deg\n% ionos opt : broadcast\n% tropo opt : saastamoinen\n"
         << "% raim      : " << (o.no_raim ? "off" : "fde") << " P_FA=" << o.p_fa << " P_MD=" << o.p_md << "\n%\n"
         << "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n"
         << "%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n";
  }
  if (!o.csv.empty()) {
    csv = std::make_unique<std::ofstream>(o.csv);
    if (!*csv) throw std::runtime_error("cannot write '" + o.csv + "'");
    *csv << "week,tow,valid,status,lat_deg,lon_deg,h_m,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,"
            "gdop,pdop,hdop,vdop,num_used,excluded,test_statistic,threshold,dof,hpl_m,vpl_m\n";
  }
  int solved = 0;
  for (const auto& epoch : obs.epochs) {
    const SppSolution sol = solver.solve(epoch);
    // RTKLIB time-tags a solution with the receiver time corrected by its clock.
    double dtr_m = 0.0;
    if (!sol.clock_bias_m.empty())
      dtr_m = sol.clock_bias_m.count(GnssSystem::kGps) ? sol.clock_bias_m.at(GnssSystem::kGps)
                                                       : sol.clock_bias_m.begin()->second;
    const GnssTime t = sol.time - dtr_m / imgiv::geodesy::kSpeedOfLight;
    const imgiv::geodesy::Geodetic g = imgiv::geodesy::ecefToGeodetic(sol.position_ecef);
    const double lat_deg = g.latitude_rad * 180.0 / std::numbers::pi;
    const double lon_deg = g.longitude_rad * 180.0 / std::numbers::pi;
    if (sol.valid) ++solved;
    if (pos && sol.valid) {
      const Eigen::Matrix3d& c = sol.covariance_enu;
      char line[256];
      std::snprintf(line, sizeof line,
                    "%4d %10.3f %14.9f %14.9f %10.4f %3d %3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.2f %6.1f\n",
                    t.week(), t.tow(), lat_deg, lon_deg, g.height_m, 5, sol.num_used,
                    std::sqrt(c(1, 1)), std::sqrt(c(0, 0)), std::sqrt(c(2, 2)), signedSqrt(c(1, 0)),
                    signedSqrt(c(0, 2)), signedSqrt(c(2, 1)), 0.0, 0.0);
      *pos << line;
    }
    if (csv) {
      std::string excluded;
      for (const auto& s : sol.excluded) excluded += (excluded.empty() ? "" : ";") + s.toString();
      char line[512];
      std::snprintf(line, sizeof line,
                    "%d,%.3f,%d,\"%s\",%.9f,%.9f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,%d,%s,%.4f,%.4f,%d,%.3f,%.3f\n",
                    t.week(), t.tow(), sol.valid ? 1 : 0, sol.status.c_str(), lat_deg,
                    lon_deg, g.height_m, sol.position_ecef.x(), sol.position_ecef.y(), sol.position_ecef.z(),
                    sol.velocity_valid ? sol.velocity_ecef.x() : NAN, sol.velocity_valid ? sol.velocity_ecef.y() : NAN,
                    sol.velocity_valid ? sol.velocity_ecef.z() : NAN, sol.gdop, sol.pdop, sol.hdop, sol.vdop,
                    sol.num_used, excluded.c_str(), sol.test_statistic, sol.threshold, sol.dof, sol.hpl, sol.vpl);
      *csv << line;
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << "imgiv spp: " << solved << " of " << obs.epochs.size() << " epochs solved ("
            << nav.size() << " ephemerides, skipped: " << obs.skipped_unknown_system << " unknown-system satellites, "
            << obs.skipped_unknown_code << " unknown codes, " << obs.skipped_event_records << " event records) in "
            << secs << " s\n";
  return 0;
}

imgiv::tools::CommandRun setup(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  app.add_option("--obs", o->obs, "RINEX observation file (2.10-3.05)")->required()->check(CLI::ExistingFile);
  app.add_option("--nav", o->nav, "RINEX navigation file(s), repeat for several")->required()->check(CLI::ExistingFile);
  app.add_option("--systems", o->systems, "constellations to use, letters of G R E C J")->capture_default_str();
  app.add_option("--out", o->out, "RTKLIB-compatible solution file (.pos)");
  app.add_option("--csv", o->csv, "per-epoch CSV (position, velocity, DOPs, RAIM, HPL/VPL)");
  app.add_option("--elevation-mask", o->elevation_mask_deg, "elevation mask (deg)")->capture_default_str();
  app.add_option("--cn0-mask", o->cn0_mask, "C/N0 mask (dB-Hz), 0 for none")->capture_default_str();
  app.add_option("--p-fa", o->p_fa, "RAIM false alarm probability")->capture_default_str();
  app.add_option("--p-md", o->p_md, "missed detection probability for HPL/VPL")->capture_default_str();
  app.add_option("--p-hmi", o->p_hmi, "integrity risk for the fault-free term of HPL/VPL")->capture_default_str();
  app.add_flag("--no-raim", o->no_raim, "no fault exclusion (the chi-square test still flags epochs)");
  app.add_flag("--beidou-klobuchar", o->beidou_klobuchar, "BeiDou satellites use the BDS Klobuchar coefficients");
  return [o] { return run(*o); };
}

const imgiv::tools::CommandRegistration kSpp{"spp", "Single point positioning with RAIM FDE", setup};

}  // namespace
