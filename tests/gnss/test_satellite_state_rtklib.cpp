// Satellite positions and clocks from broadcast ephemerides against RTKLIB's own computation:
// rnx2rtkp's level-4 trace prints, for every satellite of an epoch, the ECEF position (mm) and
// the clock (ns) at the transmission time it used. Kepler (G/E/C incl. BeiDou GEO/J) to 1 cm,
// GLONASS after 17-30 min of Runge-Kutta integration to 1 m.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <regex>

#include <imgiv/gnss/rinex_navigation_reader.h>
#include <imgiv/gnss/rinex_navigation_writer.h>
#include <imgiv/gnss/satellite_state.h>

#include "gnss_test_support.h"

namespace imgiv::gnss {
namespace {

using namespace imgiv::gnss::testing;

/// RTKLIB 2.4.3's internal satellite numbers (all systems enabled, as Debian builds it).
std::optional<SatelliteId> fromRtklibSat(int n) {
  if (n >= 1 && n <= 32) return SatelliteId{GnssSystem::kGps, n};
  if (n >= 33 && n <= 59) return SatelliteId{GnssSystem::kGlonass, n - 32};
  if (n >= 60 && n <= 95) return SatelliteId{GnssSystem::kGalileo, n - 59};
  if (n >= 96 && n <= 105) return SatelliteId{GnssSystem::kQzss, n - 95};
  if (n >= 106 && n <= 168) return SatelliteId{GnssSystem::kBeidou, n - 105};
  return std::nullopt;
}

struct TraceState {
  SatelliteId sat;
  GnssTime t_transmit;
  Eigen::Vector3d position;
  double dts_ns;
  int svh;
};

std::vector<TraceState> readTrace(const std::string& path) {
  // "4 2024/06/24 08:21:59.931484 sat= 5 rs=-17381764.628   7667642.562  18413972.102 dts= -177425.282 ..."
  const std::regex re(R"(^4 (\d+)/(\d+)/(\d+) (\d+):(\d+):([\d.]+) sat=\s*(\d+) rs=\s*(\S+)\s+(\S+)\s+(\S+) dts=\s*(\S+) var=\s*\S+ svh=([0-9A-Fa-f]+))");
  std::vector<TraceState> out;
  std::ifstream is(path);
  std::string line;
  std::smatch m;
  while (std::getline(is, line)) {
    if (line.find(" rs=") == std::string::npos || !std::regex_search(line, m, re)) continue;
    auto sat = fromRtklibSat(std::stoi(m[7]));
    if (!sat) continue;
    TraceState s;
    s.sat = *sat;
    s.t_transmit = GnssTime::fromCalendar(std::stoi(m[1]), std::stoi(m[2]), std::stoi(m[3]), std::stoi(m[4]),
                                          std::stoi(m[5]), std::stod(m[6]));
    s.position = {std::stod(m[8]), std::stod(m[9]), std::stod(m[10])};
    s.dts_ns = std::stod(m[11]);
    s.svh = std::stoi(m[12], nullptr, 16);
    if (s.position.norm() < 1e6) continue;  // RTKLIB prints zeros when it has no ephemeris
    out.push_back(s);
  }
  return out;
}

std::vector<TraceState> runTrace(const std::string& name, const std::string& obs, const std::vector<std::string>& navs,
                                 int navsys, const std::string& ts, const std::string& te) {
  const auto dir = scratchDir(name);
  const std::string conf = writeRtklibOptions(dir, navsys, 15.0);
  const std::string pos = (dir / "out.pos").string();
  std::string cmd = rnx2rtkpPath();
  for (const std::string& part : {std::string(" -x 4 -k "), shellQuote(conf), std::string(" -ts "), ts,
                                  std::string(" -te "), te, std::string(" -o "), shellQuote(pos), std::string(" "),
                                  shellQuote(obs)})
    cmd += part;
  for (const auto& n : navs) {
    cmd += ' ';
    cmd += shellQuote(n);
  }
  cmd += " > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  auto states = readTrace(pos + ".trace");
  std::filesystem::remove_all(dir);
  return states;
}

double g_max_kepler = 0, g_max_glonass = 0, g_max_clock_m = 0;

void compare(const NavigationData& nav, const std::vector<TraceState>& states, double tol_kepler_m,
             double tol_glonass_m, double min_glonass_age_s, std::map<GnssSystem, int>& counts) {
  for (const auto& s : states) {
    // RTKLIB selects the ephemeris by the receiver time of the epoch (within 0.1 s of t_tx).
    const SelectedEphemeris sel = nav.select(s.sat, s.t_transmit.rounded(1.0));
    if (!sel) {  // imgiv refuses it (unhealthy): RTKLIB must flag it unhealthy too
      EXPECT_NE(s.svh, 0) << s.sat.toString() << " has no ephemeris in imgiv but a healthy one in RTKLIB";
      continue;
    }
    const SatelliteState st = sel.kepler ? computeSatelliteState(*sel.kepler, s.t_transmit)
                                         : computeSatelliteState(*sel.glonass, s.t_transmit);
    const double dp = (st.position_m - s.position).norm();
    const double ddts_m = std::fabs(st.clock_bias_s * 1e9 - s.dts_ns) * 1e-9 * geodesy::kSpeedOfLight;
    if (sel.glonass) {
      EXPECT_GE(std::fabs(s.t_transmit - sel.glonass->toe), min_glonass_age_s) << s.sat.toString();
      EXPECT_LT(dp, tol_glonass_m) << s.sat.toString() << " at " << s.t_transmit.toString();
    } else {
      EXPECT_LT(dp, tol_kepler_m) << s.sat.toString() << " at " << s.t_transmit.toString();
    }
    EXPECT_LT(ddts_m, 0.01) << s.sat.toString() << " clock";
    ++counts[s.sat.system];
    double& mx = (sel.glonass ? g_max_glonass : g_max_kepler);
    mx = std::max(mx, dp);
    g_max_clock_m = std::max(g_max_clock_m, ddts_m);
  }
  std::cout << "max position difference to RTKLIB: Kepler " << g_max_kepler << " m, GLONASS " << g_max_glonass
            << " m; max clock difference " << g_max_clock_m << " m; compared:";
  for (const auto& [sys, n] : counts) std::cout << " " << systemName(sys) << " " << n;
  std::cout << "\n";
}

TEST(SatelliteStateAgainstRtklib, KeplerFiveSystemsMosaic) {
  const auto dir = dataDir() / "mosaic-x5-static";
  if (!std::filesystem::exists(dir / "rover.obs")) GTEST_SKIP() << "data set absent: " << dir;
  if (rnx2rtkpPath().empty()) GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) is not installed";
  const std::string navp = (dir / "base.nav").string();
  const auto states = runTrace("kepler", (dir / "rover.obs").string(), {navp}, 61, "2024/06/24 08:22:00", "2024/06/24 08:22:02");
  const NavigationData nav = readRinexNavigation(navp);
  std::map<GnssSystem, int> counts;
  compare(nav, states, 0.01, 1.0, 0.0, counts);
  EXPECT_GE(counts[GnssSystem::kGps], 8);
  EXPECT_GE(counts[GnssSystem::kGalileo], 5);
  EXPECT_GE(counts[GnssSystem::kBeidou], 8);
  EXPECT_GE(counts[GnssSystem::kQzss], 2);
  int geo = 0;
  for (const auto& s : states)
    if (s.sat.system == GnssSystem::kBeidou && (s.sat.prn <= 5 || s.sat.prn >= 59)) ++geo;
  EXPECT_GE(geo, 1) << "no BeiDou GEO satellite compared";
  std::cout << "compared " << states.size() << " satellite states (" << geo << " BeiDou GEO) with RTKLIB\n";
}

TEST(SatelliteStateAgainstRtklib, GlonassAfterFifteenMinutes) {
  const auto dir = dataDir() / "f9p-static-hongkong";
  if (!std::filesystem::exists(dir / "2020_06_03_TST_03.obs")) GTEST_SKIP() << "data set absent: " << dir;
  if (rnx2rtkpPath().empty()) GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) is not installed";
  // Keep only GLONASS ephemerides up to 02:45 UTC so that both programs integrate from there
  // to the epochs after 03:02 (17-30 min); written with imgiv's RINEX 3.04 writer.
  NavigationData all = readRinexNavigationFiles({(dir / "hksc155c.20g").string(), (dir / "hksc155d.20g").string()});
  NavigationData old;
  const GnssTime cut = GnssTime::fromUtc({2020, 6, 3, 2, 45, 0.0});
  for (const auto& [sat, list] : all.glonass())
    for (const auto& e : list)
      if (e.toe <= cut + 1.0) old.add(e);
  old.finalize();
  ASSERT_GT(old.size(), 10u);
  const auto scratch = scratchDir("glonass_nav");
  const std::string navp = (scratch / "glonass_0245.rnx").string();
  writeRinexNavigationFile(navp, old);
  const NavigationData reread = readRinexNavigation(navp);
  const auto states = runTrace("glonass", (dir / "2020_06_03_TST_03.obs").string(), {navp}, 4,
                               "2020/06/03 03:03:00", "2020/06/03 03:14:00");
  std::map<GnssSystem, int> counts;
  compare(reread, states, 0.01, 1.0, 15.0 * 60.0, counts);
  EXPECT_GE(counts[GnssSystem::kGlonass], 20);
  std::filesystem::remove_all(scratch);
}

}  // namespace
}  // namespace imgiv::gnss
