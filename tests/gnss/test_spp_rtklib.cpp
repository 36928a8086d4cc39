// SPP on real data against RTKLIB's rnx2rtkp (single mode, same systems, mask and models) and
// against the known static positions; RAIM protection levels against the true errors.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <numbers>

#include <imgiv/core/geodesy.h>
#include <imgiv/gnss/rinex_navigation_reader.h>
#include <imgiv/gnss/rinex_navigation_writer.h>
#include <imgiv/gnss/rinex_observation_reader.h>
#include <imgiv/gnss/rinex_observation_writer.h>
#include <imgiv/gnss/spp.h>

#include "gnss_test_support.h"

namespace imgiv::gnss {
namespace {

using namespace imgiv::gnss::testing;

struct DataSet {
  std::string name;
  std::string folder;
  std::string obs;
  std::vector<std::string> nav;
  std::string systems;  // imgiv letters
  int rtklib_navsys;    // RTKLIB bit mask: G=1 R=4 E=8 J=16 C=32
};

double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

Eigen::Vector3d truthOf(const DataSet& ds, const ObservationHeader& header) {
  const auto dir = dataDir() / ds.folder;
  if (ds.folder == "mosaic-x5-static") {
    std::ifstream is(dir / "rover_position.txt");
    double lat, lon, h;
    is >> lat >> lon >> h;
    return geodesy::geodeticToEcef({lat * std::numbers::pi / 180.0, lon * std::numbers::pi / 180.0, h});
  }
  if (ds.folder == "f9p-static-hongkong") {
    std::ifstream is(dir / "groundTruth_TST.csv");
    std::string line;
    std::getline(is, line);
    double v[5];
    char comma;
    std::istringstream ss(line);
    ss >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3] >> comma >> v[4];
    return geodesy::geodeticToEcef({v[2] * std::numbers::pi / 180.0, v[3] * std::numbers::pi / 180.0, v[4]});
  }
  return header.approx_position_m;  // GEONET: the station coordinate
}

class SppAgainstRtklib : public ::testing::TestWithParam<DataSet> {};

TEST_P(SppAgainstRtklib, MatchesRtklibAndBoundsErrors) {
  const DataSet& ds = GetParam();
  const auto dir = dataDir() / ds.folder;
  if (!std::filesystem::exists(dir / ds.obs)) GTEST_SKIP() << "data set absent: " << (dir / ds.obs);
  const std::string rnx2rtkp = rnx2rtkpPath();
  if (rnx2rtkp.empty()) GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) is not installed";

  std::vector<std::string> nav_paths;
  for (const auto& n : ds.nav) nav_paths.push_back((dir / n).string());
  const std::string obs_path = (dir / ds.obs).string();

  // imgiv through the library.
  const auto t_lib = std::chrono::steady_clock::now();
  const NavigationData nav = readRinexNavigationFiles(nav_paths);
  const ObservationData obs = readRinexObservation(obs_path);
  SppOptions options;
  options.systems.clear();
  for (char c : ds.systems) options.systems.insert(*systemFromLetter(c));
  SppSolver solver(nav, obs.header, options);
  std::map<long long, SppSolution> ours;  // key: RTKLIB-style time tag in 0.1 s
  int ours_valid = 0;
  for (const auto& epoch : obs.epochs) {
    SppSolution sol = solver.solve(epoch);
    if (!sol.valid) continue;
    ++ours_valid;
    double dtr = 0.0;
    if (!sol.clock_bias_m.empty())
      dtr = sol.clock_bias_m.count(GnssSystem::kGps) ? sol.clock_bias_m.at(GnssSystem::kGps) : sol.clock_bias_m.begin()->second;
    const GnssTime t = sol.time - dtr / geodesy::kSpeedOfLight;
    ours[std::llround((t.week() * kSecondsPerWeek + t.tow()) * 10.0)] = std::move(sol);
  }
  const double lib_seconds = seconds(t_lib);

  // RTKLIB and the imgiv program, timed on the same files.
  const auto scratch = scratchDir(ds.name);
  const std::string conf = writeRtklibOptions(scratch, ds.rtklib_navsys, 15.0);
  const std::string rtk_pos = (scratch / "rtklib.pos").string();
  std::string cmd = shellQuote(rnx2rtkp);
  cmd += " -k ";
  cmd += shellQuote(conf);
  cmd += " -o ";
  cmd += shellQuote(rtk_pos);
  cmd += " ";
  cmd += shellQuote(obs_path);
  for (const auto& n : nav_paths) {
    cmd += ' ';
    cmd += shellQuote(n);
  }
  cmd += " > /dev/null 2>&1";
  const auto t_rtk = std::chrono::steady_clock::now();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const double rtk_seconds = seconds(t_rtk);
  double cli_seconds = NAN;
#ifdef IMGIV_CLI
  {
    std::string c2 = shellQuote(IMGIV_CLI);
    for (const std::string& part : {std::string(" spp --obs "), shellQuote(obs_path), std::string(" --systems "), ds.systems,
                                    std::string(" --out "), shellQuote((scratch / "imgiv.pos").string()),
                                    std::string(" --csv "), shellQuote((scratch / "imgiv.csv").string())})
      c2 += part;
    for (const auto& n : nav_paths) {
      c2 += " --nav ";
      c2 += shellQuote(n);
    }
    c2 += " > /dev/null 2>&1";
    const auto t_cli = std::chrono::steady_clock::now();
    EXPECT_EQ(std::system(c2.c_str()), 0) << c2;
    cli_seconds = seconds(t_cli);
    EXPECT_FALSE(readPos((scratch / "imgiv.pos").string()).empty());
  }
#endif
  const std::vector<PosRecord> rtk = readPos(rtk_pos);
  ASSERT_FALSE(rtk.empty()) << "RTKLIB solved no epoch";

  const Eigen::Vector3d truth = truthOf(ds, obs.header);
  const Eigen::Matrix3d R = geodesy::rotationEcefToEnu(geodesy::ecefToGeodetic(truth));
  std::vector<double> diff3d;
  double h2_ours = 0, v2_ours = 0, h2_rtk = 0, v2_rtk = 0;
  for (const auto& r : rtk) {
    auto it = ours.find(std::llround((r.week * kSecondsPerWeek + r.tow) * 10.0));
    if (it == ours.end()) continue;
    diff3d.push_back((it->second.position_ecef - r.ecef).norm());
    const Eigen::Vector3d eo = R * (it->second.position_ecef - truth), er = R * (r.ecef - truth);
    h2_ours += eo.head<2>().squaredNorm();
    v2_ours += eo.z() * eo.z();
    h2_rtk += er.head<2>().squaredNorm();
    v2_rtk += er.z() * er.z();
  }
  const double n_common = static_cast<double>(diff3d.size());
  ASSERT_GT(n_common, 0) << "no common epoch";
  // Protection levels against the true horizontal error on every valid epoch.
  int hpl_below_he = 0, integrity_unavailable = 0, with_exclusions = 0;
  double h2_all = 0, v2_all = 0;
  for (const auto& [key, sol] : ours) {
    const Eigen::Vector3d e = R * (sol.position_ecef - truth);
    h2_all += e.head<2>().squaredNorm();
    v2_all += e.z() * e.z();
    if (!sol.integrity_available) ++integrity_unavailable;
    if (!sol.excluded.empty()) ++with_exclusions;
    if (!(sol.hpl >= e.head<2>().norm())) ++hpl_below_he;
  }
  // The receivers are static: the Doppler velocity must be near zero.
  std::vector<double> speeds;
  for (const auto& [key, sol] : ours)
    if (sol.velocity_valid) speeds.push_back(sol.velocity_ecef.norm());
  if (!speeds.empty()) {
    std::cout << "[" << ds.name << "] Doppler speed of the static receiver: median " << percentile(speeds, 0.5)
              << " m/s, 95th " << percentile(speeds, 0.95) << " m/s over " << speeds.size() << " epochs\n";
    EXPECT_LT(percentile(speeds, 0.5), 0.1);
    EXPECT_LT(percentile(speeds, 0.95), 0.5);
  }
  const double median = percentile(diff3d, 0.5), p95 = percentile(diff3d, 0.95);
  const double hrms_ours = std::sqrt(h2_ours / n_common), hrms_rtk = std::sqrt(h2_rtk / n_common);
  const double vrms_ours = std::sqrt(v2_ours / n_common), vrms_rtk = std::sqrt(v2_rtk / n_common);
  std::cout << "[" << ds.name << "] epochs " << obs.epochs.size() << ": imgiv solved " << ours_valid
            << " (" << with_exclusions << " with RAIM exclusions, " << integrity_unavailable
            << " without redundancy), RTKLIB solved " << rtk.size() << ", common " << diff3d.size() << "\n"
            << "[" << ds.name << "] 3-D difference imgiv-RTKLIB: median " << median << " m, 95th " << p95 << " m\n"
            << "[" << ds.name << "] common epochs: horizontal RMS imgiv " << hrms_ours << " m vs RTKLIB " << hrms_rtk
            << " m; vertical RMS imgiv " << vrms_ours << " m vs RTKLIB " << vrms_rtk << " m\n"
            << "[" << ds.name << "] all imgiv epochs: horizontal RMS " << std::sqrt(h2_all / ours.size())
            << " m, vertical RMS " << std::sqrt(v2_all / ours.size()) << " m; epochs with HPL < HE: " << hpl_below_he << "\n"
            << "[" << ds.name << "] wall time: rnx2rtkp " << rtk_seconds << " s, imgiv spp " << cli_seconds
            << " s (library read+solve " << lib_seconds << " s)\n";
  EXPECT_LE(median, 0.3);
  EXPECT_LE(p95, 1.0);
  EXPECT_LE(hrms_ours, 1.05 * hrms_rtk);
  EXPECT_EQ(hpl_below_he, 0);
  EXPECT_GE(ours_valid, static_cast<int>(rtk.size()) * 9 / 10);
  std::filesystem::remove_all(scratch);
}

// RTKLIB reading imgiv's RINEX 3.04 files: the same solutions as from the receiver's own files.
TEST(RinexWritersReadByRtklib, SameSolutionsAsOriginalFiles) {
  const auto dir = dataDir() / "mosaic-x5-static";
  if (!std::filesystem::exists(dir / "rover.obs")) GTEST_SKIP() << "data set absent: " << dir;
  const std::string rnx2rtkp = rnx2rtkpPath();
  if (rnx2rtkp.empty()) GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) is not installed";
  const auto scratch = scratchDir("writers");
  const ObservationData obs = readRinexObservation((dir / "rover.obs").string());
  const NavigationData nav = readRinexNavigation((dir / "base.nav").string());
  const std::string obs_w = (scratch / "rover_imgiv.obs").string(), nav_w = (scratch / "base_imgiv.nav").string();
  writeRinexObservationFile(obs_w, obs.header, obs.epochs);
  writeRinexNavigationFile(nav_w, nav);
  const std::string conf = writeRtklibOptions(scratch, 61, 15.0);
  auto run = [&](const std::string& o, const std::string& n, const std::string& out) {
    std::string cmd = shellQuote(rnx2rtkp);
    for (const std::string& part : {std::string(" -k "), shellQuote(conf), std::string(" -o "), shellQuote(out),
                                    std::string(" "), shellQuote(o), std::string(" "), shellQuote(n),
                                    std::string(" > /dev/null 2>&1")})
      cmd += part;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return readPos(out);
  };
  const auto a = run((dir / "rover.obs").string(), (dir / "base.nav").string(), (scratch / "a.pos").string());
  const auto b = run(obs_w, nav_w, (scratch / "b.pos").string());
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 250u);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_DOUBLE_EQ(a[i].tow, b[i].tow);
    EXPECT_EQ(a[i].ns, b[i].ns);
    worst = std::max(worst, (a[i].ecef - b[i].ecef).norm());
  }
  std::cout << "RTKLIB on imgiv-written files vs the originals: largest difference " << worst << " m\n";
  EXPECT_LT(worst, 1e-3);
  std::filesystem::remove_all(scratch);
}

INSTANTIATE_TEST_SUITE_P(
    RealData, SppAgainstRtklib,
    ::testing::Values(
        DataSet{"geonet_0759", "geonet-static", "07590920.05o", {"07590920.05n"}, "G", 1},
        DataSet{"geonet_3040", "geonet-static", "30400920.05o", {"30400920.05n"}, "G", 1},
        DataSet{"mosaic_x5", "mosaic-x5-static", "rover.obs", {"base.nav"}, "GRECJ", 61},
        DataSet{"f9p_hongkong", "f9p-static-hongkong", "2020_06_03_TST_03.obs",
                {"hksc155c.20n", "hksc155c.20g", "hksc155c.20l", "hksc155c.20b", "hksc155d.20n",
                 "hksc155d.20g", "hksc155d.20l", "hksc155d.20b"},
                "GRECJ", 61}),
    [](const ::testing::TestParamInfo<DataSet>& info) { return info.param.name; });

}  // namespace
}  // namespace imgiv::gnss
