// Replay datasets end to end (imgiv simulate --replay-gnss) on the u-blox F9P static recording
// of $IMGIV_DATA/gnss/f9p-static-hongkong, 60 s: gnss/ holds the recording byte for byte, the
// IMU and the camera cover the replayed epochs, groundtruth.csv is the static point, and
// imgiv run completes on the dataset; without gnss.receiver_noise it takes the documented
// receiver defaults, and an unknown key there is an error naming it. Skipped when the data are absent.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "imgiv/core/geodesy.h"
#include "imgiv/csv/csv_table.h"
#include "imgiv/gnss/rinex_observation_reader.h"
#include "imgiv/sim/dataset_csv.h"
#include "imgiv/sim/replay.h"
#include "csv_split.h"
#include "sim_test_support.h"

#ifndef IMGIV_CLI
#define IMGIV_CLI ""
#endif

namespace {
namespace fs = std::filesystem;
using namespace imgiv;

fs::path dataDir() {
  if (const char* env = std::getenv("IMGIV_DATA")) return fs::path(env) / "gnss";
  return fs::path(IMGIV_SOURCE_DIR) / ".." / "shared" / "data" / "gnss";
}

const fs::path kNoise = fs::path(IMGIV_SOURCE_DIR) / "tests/sim/data/receiver_noise_rtklib_spp.yaml";

std::vector<std::string> f9pNav(const fs::path& d) {
  std::vector<std::string> nav;
  for (const char* h : {"c", "d"})
    for (const char* s : {"n", "g", "l", "b"}) nav.push_back((d / (std::string("hksc155") + h + ".20" + s)).string());
  return nav;
}

int cli(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(IMGIV_CLI) + " " + args + " > " + log.string() + " 2>&1";
  return std::system(cmd.c_str());
}

// `imgiv simulate --quiet --replay-gnss REPLAY_ARGS --out OUT/ds`, then `imgiv run` on it with the
// held yaw and integrity into OUT/run (logs OUT/sim.log, OUT/run.log).
void replayAndRunHeldYaw(const fs::path& out, const std::string& replay_args) {
  ASSERT_EQ(cli("simulate --quiet --replay-gnss " + replay_args + " --out " + (out / "ds").string(), out / "sim.log"), 0)
      << sim::testing::readBytes(out / "sim.log");
  ASSERT_EQ(cli("run " + (out / "ds").string() + " --integrity --hold-yaw --out " + (out / "run").string(), out / "run.log"),
            0)
      << sim::testing::readBytes(out / "run.log");
}

class F9pReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    d_ = dataDir() / "f9p-static-hongkong";
    if (!fs::exists(d_ / "2020_06_03_TST_03.obs")) GTEST_SKIP() << "F9P recording not found in " << d_ << " (set IMGIV_DATA)";
  }
  fs::path d_;
};

TEST_F(F9pReplay, GnssIsTheRecordingAndTheSimulatedSensorsCoverItsEpochs) {
  const fs::path out = sim::testing::scratchDir("replay_f9p");
  sim::ReplayOptions o;
  o.observations = (d_ / "2020_06_03_TST_03.obs").string();
  o.navigation = f9pNav(d_);
  o.truth = (d_ / "groundTruth_TST.csv").string();
  o.duration_s = 60.0;
  o.static_motion = sim::StaticMotion::kRigid;
  o.receiver_noise = kNoise.string();
  const sim::ReplayResult r = sim::runReplay(o);
  sim::writeReplayDataset(r, out.string());

  // gnss/: the recording's files under their own names, byte for byte.
  std::vector<std::string> files{o.observations};
  files.insert(files.end(), o.navigation.begin(), o.navigation.end());
  for (const std::string& f : files) {
    const fs::path copy = out / "gnss" / fs::path(f).filename();
    ASSERT_TRUE(fs::exists(copy)) << copy;
    EXPECT_TRUE(sim::testing::readBytes(copy) == sim::testing::readBytes(f)) << copy;
  }
  const YAML::Node cfg = YAML::LoadFile((out / "config.yaml").string());
  EXPECT_EQ(cfg["gnss"]["source"].as<std::string>(), "recorded");
  EXPECT_EQ(cfg["gnss"]["observations"].as<std::string>(), "gnss/2020_06_03_TST_03.obs");
  EXPECT_EQ(cfg["gnss"]["navigation"].size(), 8u);
  EXPECT_FALSE(cfg["gnss"]["pseudorange_sigma_a_m"]) << "no simulated GNSS error parameters";
  EXPECT_FALSE(cfg["gnss"]["multipath_sigma_m"]);
  EXPECT_TRUE(cfg["gnss"]["receiver_noise"]["pseudorange_sigma_a_m"]);

  // The replayed epochs: the recording's first minute (03:02:27.004 to 03:03:27.004 GPST).
  const gnss::ObservationData obs = gnss::readRinexObservation(o.observations);
  const std::int64_t first_ns = obs.epochs.front().time.nanoseconds();
  const std::int64_t last_ns = (obs.epochs.front().time + 60.0).nanoseconds();
  EXPECT_EQ(first_ns, gnss::GnssTime::fromCalendar(2020, 6, 3, 3, 2, 27.004).nanoseconds());
  EXPECT_EQ(cfg["dataset"]["start_t_ns"].as<std::int64_t>(), first_ns);
  EXPECT_EQ(r.epochs_replayed, 61);

  // IMU: from the first epoch, every 5 ms, up to a sample at or after the last replayed epoch.
  const auto imu = sim::readImuCsv((out / "imu.csv").string());
  ASSERT_FALSE(imu.empty());
  EXPECT_EQ(imu.front().t_ns, first_ns);
  EXPECT_GE(imu.back().t_ns, last_ns);
  EXPECT_LT(imu.back().t_ns, last_ns + 5000000 + 1);
  for (std::size_t i = 1; i < imu.size(); ++i) ASSERT_EQ(imu[i].t_ns - imu[i - 1].t_ns, 5000000);
  // At rest: the specific force is gravity (≈ 9.79 m/s² at 22° N), the rates the gyro bias.
  EXPECT_NEAR(imu[100].accel.norm(), 9.79, 0.15);

  // Camera: frames at 20 Hz from the first epoch to the last; every epoch has a frame.
  std::vector<std::int64_t> frames;
  csv::forEachRow((out / "cam0/features.csv").string(), csv::TableFormat{{"t_ns", "feature_id", "u", "v"}},
                  [&](const csv::Row& row) {
                    const std::int64_t t = row.integer(0);
                    if (frames.empty() || frames.back() != t) frames.push_back(t);
                  });
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.front(), first_ns);
  EXPECT_EQ(frames.back(), last_ns);
  EXPECT_EQ(frames.size(), 1201u);

  // groundtruth.csv: the static point of groundTruth_TST.csv (22.299915404° N, 114.177707462° E,
  // 4.89 m) at every sample, through the origin of config.yaml.
  const auto o_ecef = cfg["truth"]["origin_ecef_m"].as<std::vector<double>>();
  const Eigen::Vector3d origin(o_ecef[0], o_ecef[1], o_ecef[2]);
  const Eigen::Matrix3d R = geodesy::rotationEnuToEcef(geodesy::ecefToGeodetic(origin));
  const Eigen::Vector3d antenna = geodesy::geodeticToEcef(
      {22.299915404 * M_PI / 180.0, 114.177707462 * M_PI / 180.0, 4.89});
  const auto gt = sim::readGroundTruthCsv((out / "groundtruth.csv").string());
  ASSERT_EQ(gt.size(), imu.size());
  for (std::size_t i = 0; i < gt.size(); i += 997) EXPECT_LT((origin + R * gt[i].p_w - antenna).norm(), 1e-4) << i;
  fs::remove_all(out);
}

TEST_F(F9pReplay, ImgivRunCompletesOnTheReplayWithOrWithoutReceiverNoise) {
  if (std::string(IMGIV_CLI).empty()) GTEST_SKIP() << "the imgiv program is not built";
  const fs::path out = sim::testing::scratchDir("replay_f9p_cli");
  std::string nav;
  for (const std::string& n : f9pNav(d_)) nav += " --nav " + n;
  const std::string replay = "simulate --quiet --replay-gnss " + (d_ / "2020_06_03_TST_03.obs").string() + nav +
                             " --duration 60";
  const std::string common = replay + " --truth " + (d_ / "groundTruth_TST.csv").string();
  ASSERT_EQ(cli(common + " --receiver-noise " + kNoise.string() + " --out " + (out / "ds").string(), out / "sim.log"), 0)
      << sim::testing::readBytes(out / "sim.log");
  ASSERT_EQ(cli("run " + (out / "ds").string() + " --integrity --out " + (out / "run").string(), out / "run.log"), 0)
      << sim::testing::readBytes(out / "run.log");
  const auto summary = nlohmann::json::parse(sim::testing::readBytes(out / "run" / "summary.json"));
  EXPECT_EQ(summary["gnss_epochs"].get<int>(), 61);
  EXPECT_EQ(summary["output_epochs"].get<int>(), 61);
  EXPECT_TRUE(summary["has_truth"].get<bool>());
  // Standing still, the yaw is never observable: every epoch is the SPP's degraded answer, with
  // its RAIM bound, and no epoch declared available has a horizontal error above its bound.
  EXPECT_EQ(summary["status"]["not_initialized"].get<int>(), 0);
  EXPECT_EQ(summary["status"]["degraded"].get<int>(), 61);
  EXPECT_EQ(summary["yaw_unobservable"]["epochs"].get<int>(), 61);
  EXPECT_EQ(summary["yaw_unobservable"]["errors"]["epochs"].get<int>(), 61);
  EXPECT_EQ(summary["yaw_unobservable"]["integrity"]["misleading_available"].get<int>(), 0);
  EXPECT_EQ(summary["integrity"]["integrity_epochs"].get<int>(), 0) << "the fused monitor never ran";

  // The same replay without gnss.receiver_noise: the u-blox-class defaults, and the same epochs.
  ASSERT_EQ(cli(common + " --out " + (out / "bare").string(), out / "sim2.log"), 0);
  ASSERT_EQ(cli("run " + (out / "bare").string() + " --out " + (out / "run2").string(), out / "run2.log"), 0)
      << sim::testing::readBytes(out / "run2.log");
  const auto bare = nlohmann::json::parse(sim::testing::readBytes(out / "run2" / "summary.json"));
  EXPECT_EQ(bare["output_epochs"].get<int>(), 61);
  // A key that is not a receiver-noise key is named.
  std::ofstream(out / "typo.yaml") << "pseudorange_sigma_x_m: 0.3\n";
  ASSERT_EQ(cli(common + " --receiver-noise " + (out / "typo.yaml").string() + " --out " + (out / "typo").string(),
                out / "sim3.log"),
            0);
  EXPECT_NE(cli("run " + (out / "typo").string() + " --out " + (out / "run3").string(), out / "run3.log"), 0);
  const std::string err = sim::testing::readBytes(out / "run3.log");
  EXPECT_NE(err.find("gnss.receiver_noise.pseudorange_sigma_x_m: unknown key"), std::string::npos) << err;
  // The truth file's error reaches the command line with its file and line.
  std::ofstream(out / "bad.csv") << "270149,270149,22.3,114.2,4.9\n270150,270150,22.3,east,4.9\n";
  EXPECT_NE(cli(replay + " --truth " + (out / "bad.csv").string() + " --out " + (out / "x").string(), out / "bad.log"), 0);
  const std::string bad = sim::testing::readBytes(out / "bad.log");
  EXPECT_NE(bad.find("bad.csv:2:"), std::string::npos) << bad;
  fs::remove_all(out);
}

// The F9P recording's first minute in Hong Kong (non-line-of-sight satellites biased by 40-120 m
// at C/N0 below 35 dB-Hz) with --hold-yaw and the recorded receiver's default noise: the fused
// (yaw-held) epochs are at least as accurate as imgiv spp with RAIM over the same minute, both
// against the README's static point, and no fused epoch has a horizontal error above a finite
// bound. With every satellite used (no C/N0 mask, τ 15 s) the fused mean was 13.0 m against
// the SPP's 3.4 m, and 10 epochs had their error above the bound.
TEST_F(F9pReplay, HeldYawFusedSolutionIsAsAccurateAsSppAndBounded) {
  if (std::string(IMGIV_CLI).empty()) GTEST_SKIP() << "the imgiv program is not built";
  const fs::path out = sim::testing::scratchDir("replay_f9p_held");
  std::string nav;
  for (const std::string& n : f9pNav(d_)) nav += " --nav " + n;
  const std::string obs = (d_ / "2020_06_03_TST_03.obs").string();
  ASSERT_NO_FATAL_FAILURE(replayAndRunHeldYaw(
      out, obs + nav + " --duration 60 --static-motion rigid --truth " + (d_ / "groundTruth_TST.csv").string()));
  ASSERT_EQ(cli("spp --obs " + obs + nav + " --csv " + (out / "spp.csv").string(), out / "spp.log"), 0)
      << sim::testing::readBytes(out / "spp.log");
  const Eigen::Vector3d antenna =
      geodesy::geodeticToEcef({22.299915404 * M_PI / 180.0, 114.177707462 * M_PI / 180.0, 4.89});
  const Eigen::Matrix3d R_enu_ecef = geodesy::rotationEnuToEcef(geodesy::ecefToGeodetic(antenna)).transpose();

  std::ifstream spp_in(out / "spp.csv");
  std::string line = imgiv::testing::csvHeaderLine(spp_in);
  std::map<std::string, std::size_t> col = imgiv::testing::csvColumns(line);
  double spp_sum = 0;
  int spp_n = 0;
  while (std::getline(spp_in, line) && spp_n < 61) {
    const std::vector<std::string> f = imgiv::testing::splitCsv(line);
    const Eigen::Vector3d x(std::stod(f[col["x_m"]]), std::stod(f[col["y_m"]]), std::stod(f[col["z_m"]]));
    spp_sum += (R_enu_ecef * (x - antenna)).head<2>().norm();
    ++spp_n;
  }
  std::ifstream in(out / "run" / "epochs.csv");
  line = imgiv::testing::csvHeaderLine(in);
  col = imgiv::testing::csvColumns(line);
  double fused_sum = 0;
  int fused_n = 0, misleading = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = imgiv::testing::splitCsv(line);
    if (f[col["reason"]].find("yaw held") == std::string::npos) continue;
    const double hpe = std::hypot(std::stod(f[col["err_e"]]), std::stod(f[col["err_n"]]));
    fused_sum += hpe;
    ++fused_n;
    const double hpeb = f[col["hpeb"]] == "inf" || f[col["hpeb"]].empty() ? INFINITY : std::stod(f[col["hpeb"]]);
    if (hpe > hpeb) ++misleading;
  }
  ASSERT_EQ(spp_n, 61);
  ASSERT_GE(fused_n, 55);
  const double fused_mean = fused_sum / fused_n, spp_mean = spp_sum / spp_n;
  std::cout << "fused H mean " << fused_mean << " m over " << fused_n << " epochs, SPP " << spp_mean << " m\n";
  EXPECT_LE(fused_mean, spp_mean);
  EXPECT_EQ(misleading, 0);
  fs::remove_all(out);
}

// The other two recordings of $IMGIV_DATA/gnss, replayed with a static truth given on the
// command line: gnss/ is byte-identical and imgiv run goes through every replayed epoch.
struct OtherRecording {
  const char* folder;
  const char* obs;
  const char* nav;
  const char* truth;
  const char* duration;
  int epochs;  // replayed: 1 Hz for 60 s; 30 s for 601 s (its epochs drift to .001 s)
};

class OtherReplay : public ::testing::TestWithParam<OtherRecording> {};

TEST_P(OtherReplay, GnssIsTheRecordingAndImgivRunCompletes) {
  if (std::string(IMGIV_CLI).empty()) GTEST_SKIP() << "the imgiv program is not built";
  const OtherRecording& rec = GetParam();
  const fs::path d = dataDir() / rec.folder;
  if (!fs::exists(d / rec.obs)) GTEST_SKIP() << "recording not found in " << d << " (set IMGIV_DATA)";
  const fs::path out = sim::testing::scratchDir(std::string("replay_") + rec.folder);
  ASSERT_EQ(cli("simulate --quiet --replay-gnss " + (d / rec.obs).string() + " --nav " + (d / rec.nav).string() +
                    " --truth " + rec.truth + " --duration " + rec.duration + " --static-motion rigid --receiver-noise " +
                    kNoise.string() + " --out " + (out / "ds").string(),
                out / "sim.log"),
            0)
      << sim::testing::readBytes(out / "sim.log");
  for (const char* f : {rec.obs, rec.nav})
    EXPECT_TRUE(sim::testing::readBytes(out / "ds/gnss" / f) == sim::testing::readBytes(d / f)) << f;
  ASSERT_EQ(cli("run " + (out / "ds").string() + " --integrity --out " + (out / "run").string(), out / "run.log"), 0)
      << sim::testing::readBytes(out / "run.log");
  const auto summary = nlohmann::json::parse(sim::testing::readBytes(out / "run" / "summary.json"));
  EXPECT_EQ(summary["output_epochs"].get<int>(), rec.epochs);
  EXPECT_EQ(summary["status"]["not_initialized"].get<int>(), 0);
  EXPECT_EQ(summary["yaw_unobservable"]["epochs"].get<int>(), rec.epochs);
  EXPECT_EQ(summary["yaw_unobservable"]["integrity"]["misleading_available"].get<int>(), 0);
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(
    Recordings, OtherReplay,
    ::testing::Values(OtherRecording{"mosaic-x5-static", "rover.obs", "base.nav", "static:35.13469901,136.97757549,104.8626",
                                     "60", 61},
                      OtherRecording{"geonet-static", "07590920.05o", "07590920.05n",
                                     "static-ecef:-3976219.5082,3382372.5671,3652512.9849", "601", 21}),
    [](const ::testing::TestParamInfo<OtherRecording>& i) { return std::string(i.param.folder[0] == 'm' ? "mosaic" : "geonet"); });

// The GEONET recording (GPS only, 30 s epochs, no Doppler, a receiver clock drifting 1.4 ppm)
// replayed for 20 min with the hand-held sway, --hold-yaw --integrity: every epoch after the
// first (the SPP's) is the yaw-held window's and solved. The window was rank deficient from
// 14.5 min on (the GLONASS, Galileo and BeiDou clocks, reached by no pseudorange, lost the
// marginalization prior's information), and every epoch "repaired" a 0.0417 ms clock jump
// that was the drift a Doppler-less start predicted as 0 (and withheld its bound). Each
// epoch's horizontal error against the station coordinate (epochs.csv's err_e, err_n) is
// within a finite bound where there is one.
TEST(GeonetReplay, EveryEpochPastTheFormerRankDeficiencySolvesWithoutClockRepairs) {
  if (std::string(IMGIV_CLI).empty()) GTEST_SKIP() << "the imgiv program is not built";
  const fs::path d = dataDir() / "geonet-static";
  if (!fs::exists(d / "07590920.05o")) GTEST_SKIP() << "recording not found in " << d << " (set IMGIV_DATA)";
  const fs::path out = sim::testing::scratchDir("replay_geonet_held");
  ASSERT_NO_FATAL_FAILURE(replayAndRunHeldYaw(
      out, (d / "07590920.05o").string() + " --nav " + (d / "07590920.05n").string() +
               " --truth static-ecef:-3976219.5082,3382372.5671,3652512.9849 --duration 1200 --receiver-noise " +
               kNoise.string()));
  std::ifstream in(out / "run" / "epochs.csv");
  std::string line = imgiv::testing::csvHeaderLine(in);
  std::map<std::string, std::size_t> col = imgiv::testing::csvColumns(line);
  int rows = 0, held = 0, failed = 0, repaired = 0, bounded = 0, misleading = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = imgiv::testing::splitCsv(line);
    ASSERT_EQ(f.size(), col.size()) << line;
    ++rows;
    const std::string& reason = f[col["reason"]];
    failed += f[col["status"]] == "failed";
    repaired += reason.find("clock jump") != std::string::npos;
    if (reason.find("yaw held") == std::string::npos) continue;
    ++held;
    const double hpe = std::hypot(std::stod(f[col["err_e"]]), std::stod(f[col["err_n"]]));
    const double hpeb = f[col["hpeb"]] == "inf" || f[col["hpeb"]].empty() ? INFINITY : std::stod(f[col["hpeb"]]);
    if (!std::isfinite(hpeb)) continue;
    ++bounded;
    misleading += hpe > hpeb;
  }
  std::cout << rows << " epochs, " << held << " yaw-held, " << failed << " failed, " << repaired << " clock repairs, "
            << bounded << " bounded, " << misleading << " misleading\n";
  EXPECT_EQ(rows, 40);  // 0 to 1170 s, 30 s apart: 11 epochs past the first that failed (870 s)
  EXPECT_EQ(failed, 0);
  EXPECT_EQ(held, rows - 1);
  EXPECT_EQ(repaired, 0);
  EXPECT_GE(bounded, 5);
  EXPECT_EQ(misleading, 0);
  fs::remove_all(out);
}

// The mosaic recording replayed still (the hand-held sway), with --hold-yaw: from its second epoch every
// epoch is the yaw-held window's (degraded, "yaw unobservable: yaw held"), the camera frames are
// used, and no epoch with a finite fused bound has a horizontal error above it (epochs.csv's
// hpe, recomputed from its err_e and err_n columns).
TEST(HeldYawReplay, AStaticReceiverIsFusedFromItsFirstSecondsWithItsBoundAboveTheError) {
  if (std::string(IMGIV_CLI).empty()) GTEST_SKIP() << "the imgiv program is not built";
  const fs::path d = dataDir() / "mosaic-x5-static";
  if (!fs::exists(d / "rover.obs")) GTEST_SKIP() << "recording not found in " << d << " (set IMGIV_DATA)";
  const fs::path out = sim::testing::scratchDir("replay_held_yaw");
  ASSERT_NO_FATAL_FAILURE(replayAndRunHeldYaw(out, (d / "rover.obs").string() + " --nav " + (d / "base.nav").string() +
                                                     " --truth static:35.13469901,136.97757549,104.8626 --duration 60"));
  std::ifstream in(out / "run" / "epochs.csv");
  std::string line = imgiv::testing::csvHeaderLine(in);
  std::map<std::string, std::size_t> col = imgiv::testing::csvColumns(line);
  int row = 0, first_held = -1, held = 0, bounded = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = imgiv::testing::splitCsv(line);
    ASSERT_EQ(f.size(), col.size()) << line;
    const bool is_held = f[col["reason"]].find("yaw unobservable: yaw held") != std::string::npos;
    if (is_held && first_held < 0) first_held = row;
    held += is_held;
    ++row;
    if (!is_held) continue;
    EXPECT_EQ(f[col["status"]], "degraded");
    const double hpe = std::hypot(std::stod(f[col["err_e"]]), std::stod(f[col["err_n"]]));
    const double hpeb = f[col["hpeb"]] == "inf" || f[col["hpeb"]].empty() ? INFINITY : std::stod(f[col["hpeb"]]);
    if (!std::isfinite(hpeb)) continue;
    ++bounded;
    EXPECT_LE(hpe, hpeb) << line;
  }
  const auto summary = nlohmann::json::parse(sim::testing::readBytes(out / "run" / "summary.json"));
  std::cout << held << " yaw-held epochs of " << row << ", from row " << first_held << "; " << bounded << " bounded\n";
  EXPECT_GE(first_held, 0);
  EXPECT_LE(first_held, 2) << "held from the first seconds (1 s of standstill levels)";
  EXPECT_EQ(held, row - first_held) << "every epoch from then on";
  EXPECT_EQ(summary["yaw_unobservable"]["yaw_held_epochs"].get<int>(), held);
  // Most have none: an IMU step is not bounded standing still (the I mode's bound is infinite at
  // most keyframes, and 13–40 m where it is finite, a step from inside an interval included).
  EXPECT_GE(bounded, 3);
  EXPECT_GT(summary["vision"]["frames_taken"].get<int>(), 20);
  fs::remove_all(out);
}

// A moving truth: a simulated sports-field run replayed through its own obs.rnx, nav.rnx and
// groundtruth.csv (with the simulator's GNSS noise stated as the receiver's) gives the original's
// figures within the noise of a new IMU and camera realization: the replay path adds no error.
TEST(SimulatedReplay, AMovingRunReplayedGivesTheOriginalFigures) {
  if (std::string(IMGIV_CLI).empty()) GTEST_SKIP() << "the imgiv program is not built";
  const fs::path out = sim::testing::scratchDir("replay_moving");
  ASSERT_EQ(cli("simulate --quiet --duration 60 --out " + (out / "sim").string(), out / "a.log"), 0);
  std::ofstream(out / "noise.yaml") << "pseudorange_sigma_a_m: 0.25\npseudorange_sigma_b_m: 0.25\nmultipath_sigma_m: 0.3\n"
                                       "multipath_correlation_s: 15\ncn0_mask_dbhz: 0\ndoppler_sigma_a_mps: 0.03\ndoppler_sigma_b_mps: 0.03\n"
                                       "troposphere_zenith_residual_m: 0.03\ntroposphere_correlation_s: 1800\n"
                                       "ionosphere_relative_residual: 0.15\nionosphere_correlation_s: 1800\n"
                                       "receiver_clock_q_bias_s2_per_s: 1.0e-19\nreceiver_clock_q_drift_s2_per_s3: 1.0e-20\n";
  ASSERT_EQ(cli("simulate --quiet --replay-gnss " + (out / "sim/gnss/obs.rnx").string() + " --nav " +
                    (out / "sim/gnss/nav.rnx").string() + " --truth " + (out / "sim/groundtruth.csv").string() +
                    " --receiver-noise " + (out / "noise.yaml").string() + " --out " + (out / "replay").string(),
                out / "b.log"),
            0)
      << sim::testing::readBytes(out / "b.log");
  const YAML::Node cfg = YAML::LoadFile((out / "replay/config.yaml").string());
  EXPECT_EQ(cfg["truth"]["replay_truth_kind"].as<std::string>(), "moving");
  for (const char* d : {"sim", "replay"})
    ASSERT_EQ(cli(std::string("run ") + (out / d).string() + " --out " + (out / (std::string("run_") + d)).string(),
                  out / "run.log"),
              0)
        << sim::testing::readBytes(out / "run.log");
  const auto a = nlohmann::json::parse(sim::testing::readBytes(out / "run_sim/summary.json"));
  const auto b = nlohmann::json::parse(sim::testing::readBytes(out / "run_replay/summary.json"));
  const int ok_a = a["status"]["ok"].get<int>(), ok_b = b["status"]["ok"].get<int>();
  EXPECT_GT(ok_a, 300);
  EXPECT_NEAR(ok_b, ok_a, 0.05 * ok_a);
  const double h_a = a["smoother"]["horizontal"]["rms"].get<double>(), h_b = b["smoother"]["horizontal"]["rms"].get<double>();
  EXPECT_LT(h_b, 1.5 * h_a + 0.2) << "original " << h_a << " m, replay " << h_b << " m";
  fs::remove_all(out);
}

}  // namespace
