// The dataset as a whole: byte-identical per seed, faults injected exactly where, on what and by
// how much they are said to be (compared with the same seed's fault-free run), fault files
// parsed and clipped, faults.yaml and config.yaml complete, CSVs read back without loss.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <set>
#include <vector>

#include "imgiv/sim/dataset_csv.h"
#include "imgiv/sim/simulator.h"
#include "sim_test_support.h"

namespace imgiv::sim {
namespace {
namespace fs = std::filesystem;

SimulationOptions shortRun(double duration, const std::string& faults = "none") {
  SimulationOptions o;
  o.duration_s = duration;
  o.faults = faults;
  return o;
}

// Each entry, as the second of a fault file dir/bad.yaml, is refused by loadFaults with a message
// naming the file, the entry (faults[1]) and its field.
void expectFaultEntriesRefused(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& bad) {
  for (const auto& [entry, field] : bad) {
    std::ofstream(dir / "bad.yaml") << "faults:\n  - {sensor: gnss, start: 1, end: 2, magnitude: 3}\n" << entry;
    try {
      loadFaults((dir / "bad.yaml").string());
      ADD_FAILURE() << "accepted: " << entry;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bad.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find("faults[1]"), std::string::npos) << what;
      EXPECT_NE(what.find(field), std::string::npos) << what;
    }
  }
}

TEST(SimDataset, SameSeedGivesByteIdenticalFiles) {
  const auto a = testing::scratchDir("det_a"), b = testing::scratchDir("det_b"), c = testing::scratchDir("det_c");
  writeDataset(runSimulation(shortRun(15.0)), a.string());
  writeDataset(runSimulation(shortRun(15.0)), b.string());
  SimulationOptions other = shortRun(15.0);
  other.seed = 2;
  writeDataset(runSimulation(other), c.string());
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    EXPECT_EQ(testing::readBytes(e.path()), testing::readBytes(b / rel)) << rel << " differs between two runs";
    ++files;
  }
  EXPECT_GE(files, 9u);
  EXPECT_NE(testing::readBytes(a / "imu.csv"), testing::readBytes(c / "imu.csv"));
  EXPECT_NE(testing::readBytes(a / "gnss/obs.rnx"), testing::readBytes(c / "gnss/obs.rnx"));
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

TEST(SimDataset, ImuFaultIsTheStepOfThePaperOnAllAxes) {
  SimulationOptions o = shortRun(300.0, "imu");
  o.simulate_camera = false;
  o.simulate_gnss = false;
  const SimulationResult f = runSimulation(o);
  o.faults = "none";
  const SimulationResult n = runSimulation(o);
  ASSERT_EQ(f.imu.samples.size(), n.imu.samples.size());
  std::size_t faulty = 0;
  for (std::size_t k = 0; k < f.imu.samples.size(); ++k) {
    const double t = (f.imu.samples[k].t_ns - f.t0_ns) * 1e-9;
    const bool in = t >= 270.0 && t < 290.0;
    const Eigen::Vector3d dg = f.imu.samples[k].gyro - n.imu.samples[k].gyro;
    const Eigen::Vector3d da = f.imu.samples[k].accel - n.imu.samples[k].accel;
    for (int a = 0; a < 3; ++a) {
      ASSERT_NEAR(dg[a], in ? 0.02 : 0.0, 1e-12) << "t=" << t;
      ASSERT_NEAR(da[a], in ? 0.15 : 0.0, 1e-12) << "t=" << t;
    }
    faulty += in;
  }
  EXPECT_EQ(faulty, 4000u);  // 20 s at 200 Hz
  // The second window (1110-1130 s) is past the end: dropped, with a warning.
  ASSERT_EQ(f.faults.faults.size(), 2u);
  ASSERT_EQ(f.faults.dropped.size(), 2u);
  EXPECT_EQ(f.faults.warnings.size(), 2u);
  const YAML::Node y = YAML::Load(faultsYaml(f));
  ASSERT_EQ(y["faults"].size(), 2u);
  EXPECT_EQ(y["faults"][0]["sensor"].as<std::string>(), "imu");
  EXPECT_EQ(y["faults"][0]["component"].as<std::string>(), "accelerometer");
  EXPECT_DOUBLE_EQ(y["faults"][0]["magnitude"].as<double>(), 0.15);
  EXPECT_DOUBLE_EQ(y["faults"][1]["magnitude"].as<double>(), 0.02);
  EXPECT_DOUBLE_EQ(y["faults"][0]["start"].as<double>(), 270.0);
  EXPECT_EQ(y["faults"][0]["start_t_ns"].as<std::int64_t>(), f.t0_ns + 270'000'000'000);
  EXPECT_EQ(y["faults"][0]["affected_measurements"].as<int>(), 4000);
  EXPECT_EQ(y["dropped"].size(), 2u);
}

TEST(SimDataset, GnssFaultAddsFifteenMetresToOneGpsSatellite) {
  SimulationOptions o = shortRun(400.0, "gnss");
  o.simulate_camera = false;
  GnssNoiseModel gm;
  gm.rate_hz = 1.0;  // keeps the test short; the fault logic does not depend on the rate
  o.gnss_noise = gm;
  const SimulationResult f = runSimulation(o);
  o.faults = "none";
  const SimulationResult n = runSimulation(o);
  ASSERT_EQ(f.faults.faults.size(), 1u);
  const auto& spec = f.faults.faults[0];
  ASSERT_EQ(spec.satellites.size(), 1u);
  EXPECT_EQ(spec.satellites[0][0], 'G');
  std::set<std::string> changed;
  std::size_t count = 0;
  ASSERT_EQ(f.gnss.epochs.size(), n.gnss.epochs.size());
  for (std::size_t k = 0; k < f.gnss.epochs.size(); ++k) {
    const auto& ef = f.gnss.epochs[k].epoch;
    const auto& en = n.gnss.epochs[k].epoch;
    ASSERT_EQ(ef.satellites.size(), en.satellites.size());
    for (std::size_t i = 0; i < ef.satellites.size(); ++i) {
      const bool bds = ef.satellites[i].sat.system == gnss::GnssSystem::kBeidou;
      const std::string code = bds ? "C2I" : "C1C", dcode = bds ? "D2I" : "D1C";
      const double d = ef.satellites[i].find(code)->value - en.satellites[i].find(code)->value;
      const double t = f.gnss.epochs[k].t_s;
      if (std::abs(d) > 1e-6) {
        EXPECT_NEAR(d, 15.0, 1e-6);
        EXPECT_TRUE(t >= 380.0 && t < 400.0) << t;
        changed.insert(ef.satellites[i].sat.toString());
        ++count;
      }
      EXPECT_DOUBLE_EQ(ef.satellites[i].find(dcode)->value, en.satellites[i].find(dcode)->value);
    }
  }
  EXPECT_EQ(changed, std::set<std::string>{spec.satellites[0]});
  EXPECT_EQ(count, 20u);  // tracked throughout the 20 s window, 1 Hz here
  EXPECT_EQ(spec.affected_measurements, 20);
}

TEST(SimDataset, VisionFaultShiftsEveryFeatureByFivePixels) {
  SimulationOptions o = shortRun(200.5, "vision");
  o.simulate_gnss = false;
  const SimulationResult f = runSimulation(o);
  o.faults = "none";
  const SimulationResult n = runSimulation(o);
  ASSERT_EQ(f.features.size(), n.features.size());
  std::size_t faulty = 0;
  for (std::size_t i = 0; i < f.features.size(); ++i) {
    const double t = (f.features[i].t_ns - f.t0_ns) * 1e-9;
    const bool in = t >= 180.0 && t < 200.0;
    const Eigen::Vector2d d = f.features[i].uv - n.features[i].uv;
    ASSERT_NEAR(d.x(), in ? 5.0 : 0.0, 1e-9);
    ASSERT_NEAR(d.y(), in ? 5.0 : 0.0, 1e-9);
    ASSERT_EQ(f.features[i].feature_id, n.features[i].feature_id);
    faulty += in;
  }
  EXPECT_GT(faulty, 400u * 60u);
  EXPECT_EQ(static_cast<std::size_t>(f.faults.faults[0].affected_measurements), faulty);
}

TEST(SimDataset, FaultFileGivesRampsSubsetsAndSatellites) {
  const auto dir = testing::scratchDir("fault_file");
  const auto file = dir / "faults.yaml";
  SimulationOptions o = shortRun(20.0);
  const SimulationResult n = runSimulation(o);
  // A Galileo and a BeiDou satellite seen at 2-4 s.
  std::string e_sat, c_sat;
  for (const auto& tr : n.gnss.epochs[25].truth) {
    if (e_sat.empty() && tr.sat.system == gnss::GnssSystem::kGalileo) e_sat = tr.sat.toString();
    if (c_sat.empty() && tr.sat.system == gnss::GnssSystem::kBeidou) c_sat = tr.sat.toString();
  }
  ASSERT_FALSE(e_sat.empty() || c_sat.empty());
  {
    std::ofstream os(file);
    os << "faults:\n"
          "  - {sensor: imu, component: gyroscope, axes: [z], start: 5, end: 15, shape: ramp, magnitude: 0.1}\n"
          "  - {sensor: vision, features: {fraction: 0.5}, axes: [u], start: 5, end: 10, magnitude: 3}\n"
          "  - {sensor: gnss, satellites: [" << e_sat << ", " << c_sat << "], start: 2, end: 4, magnitude: -7.5}\n"
          "  - {sensor: imu, start: 50, end: 60, magnitude: 1}\n";
  }
  o.faults = file.string();
  const SimulationResult f = runSimulation(o);
  ASSERT_EQ(f.faults.faults.size(), 3u);
  ASSERT_EQ(f.faults.dropped.size(), 1u);  // 50-60 s is past the 20 s run
  // Ramp on gyro z only: 0 at 5 s, 0.1·(t-5)/10 inside.
  for (std::size_t k = 0; k < f.imu.samples.size(); k += 7) {
    const double t = (f.imu.samples[k].t_ns - f.t0_ns) * 1e-9;
    const Eigen::Vector3d d = f.imu.samples[k].gyro - n.imu.samples[k].gyro;
    const double expect = (t >= 5 && t < 15) ? 0.1 * (t - 5) / 10 : 0.0;
    ASSERT_NEAR(d.z(), expect, 1e-12) << t;
    ASSERT_NEAR(d.x(), 0.0, 1e-15);
    ASSERT_NEAR((f.imu.samples[k].accel - n.imu.samples[k].accel).norm(), 0.0, 1e-15);
  }
  // Vision: about half the features (by id), u only.
  std::size_t shifted = 0, in_window = 0;
  for (std::size_t i = 0; i < f.features.size(); ++i) {
    const double t = (f.features[i].t_ns - f.t0_ns) * 1e-9;
    const Eigen::Vector2d d = f.features[i].uv - n.features[i].uv;
    ASSERT_NEAR(d.y(), 0.0, 1e-12);
    if (t >= 5 && t < 10) {
      ++in_window;
      if (std::abs(d.x() - 3.0) < 1e-9) ++shifted;
      else ASSERT_NEAR(d.x(), 0.0, 1e-12);
    } else {
      ASSERT_NEAR(d.x(), 0.0, 1e-12);
    }
  }
  EXPECT_NEAR(static_cast<double>(shifted) / in_window, 0.5, 0.15);
  // GNSS: the two named satellites, -7.5 m, 2-4 s.
  std::set<std::string> sats;
  for (std::size_t k = 0; k < f.gnss.epochs.size(); ++k)
    for (std::size_t i = 0; i < f.gnss.epochs[k].truth.size(); ++i)
      if (f.gnss.epochs[k].truth[i].fault_m != 0.0) {
        EXPECT_DOUBLE_EQ(f.gnss.epochs[k].truth[i].fault_m, -7.5);
        sats.insert(f.gnss.epochs[k].truth[i].sat.toString());
        const double t = f.gnss.epochs[k].t_s;
        EXPECT_TRUE(t >= 2 && t < 4);
      }
  EXPECT_EQ(sats, (std::set<std::string>{c_sat, e_sat}));

  // Bad files are refused with the entry and field named.
  {
    std::ofstream os(dir / "bad.yaml");
    os << "faults:\n  - {sensor: imu, start: 5, end: 15, shape: sawtooth, magnitude: 1}\n";
  }
  try {
    loadFaults((dir / "bad.yaml").string());
    ADD_FAILURE() << "a bad shape was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("faults[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sawtooth"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadFaults("imu+gnss+vision"), std::invalid_argument);
  fs::remove_all(dir);
}

// component: vector: each sample inside the window carries exactly valueAt(t) · the vector (a
// step and a ramp of both sensors on every axis at once), nothing outside it; faults.yaml gives
// the vector back; a wrong vector is refused with the file, the entry and the field named.
TEST(SimDataset, ImuFaultVectorOnBothSensorsEveryAxis) {
  const auto dir = testing::scratchDir("imu_vector");
  const auto file = dir / "faults.yaml";
  SimulationOptions o = shortRun(12.0);
  o.simulate_camera = false;
  o.simulate_gnss = false;
  const SimulationResult n = runSimulation(o);
  const std::array<double, 6> v{0.3, -0.2, 0.1, 0.01, -0.03, 0.02};
  {
    std::ofstream os(file);
    os << "faults:\n"
          "  - {sensor: imu, component: vector, vector: [0.3, -0.2, 0.1, 0.01, -0.03, 0.02], magnitude: 2, start: 2, end: 5}\n"
          "  - {sensor: imu, component: vector, vector: [0.3, -0.2, 0.1, 0.01, -0.03, 0.02], shape: ramp, magnitude: 0.5, "
          "start: 7, end: 11}\n";
  }
  o.faults = file.string();
  const SimulationResult f = runSimulation(o);
  ASSERT_EQ(f.imu.samples.size(), n.imu.samples.size());
  std::size_t in_step = 0;
  for (std::size_t k = 0; k < f.imu.samples.size(); ++k) {
    const double t = (f.imu.samples[k].t_ns - f.t0_ns) * 1e-9;
    const double scale = (t >= 2 && t < 5) ? 2.0 : (t >= 7 && t < 11) ? 0.5 * (t - 7) / 4 : 0.0;
    in_step += t >= 2 && t < 5;
    const Eigen::Vector3d da = f.imu.samples[k].accel - n.imu.samples[k].accel;
    const Eigen::Vector3d dg = f.imu.samples[k].gyro - n.imu.samples[k].gyro;
    for (int a = 0; a < 3; ++a) {
      ASSERT_NEAR(da[a], scale * v[static_cast<std::size_t>(a)], 1e-12) << "t=" << t << " accel " << a;
      ASSERT_NEAR(dg[a], scale * v[static_cast<std::size_t>(a + 3)], 1e-12) << "t=" << t << " gyro " << a;
    }
  }
  EXPECT_EQ(in_step, 600u);  // 3 s at 200 Hz
  const YAML::Node y = YAML::Load(faultsYaml(f));
  ASSERT_EQ(y["faults"].size(), 2u);
  EXPECT_EQ(y["faults"][0]["component"].as<std::string>(), "vector");
  ASSERT_EQ(y["faults"][0]["vector"].size(), 6u);
  for (std::size_t a = 0; a < 6; ++a) EXPECT_DOUBLE_EQ(y["faults"][0]["vector"][a].as<double>(), v[a]);
  EXPECT_EQ(y["faults"][0]["affected_measurements"].as<int>(), 600);
  // Refused: five numbers, and a vector with axes; each naming the file, the entry and the field.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"  - {sensor: imu, component: vector, vector: [1, 2, 3, 4, 5], magnitude: 1, start: 1, end: 2}\n", "vector"},
      {"  - {sensor: imu, component: vector, vector: [1, 2, 3, 4, 5, 6], axes: [x], magnitude: 1, start: 1, end: 2}\n",
       "axes"},
      {"  - {sensor: imu, component: vector, magnitude: 1, start: 1, end: 2}\n", "vector"},
      {"  - {sensor: imu, vector: [1, 2, 3, 4, 5, 6], magnitude: 1, start: 1, end: 2}\n", "vector"}};
  expectFaultEntriesRefused(dir, bad);
  fs::remove_all(dir);
}

// observable: profile: one satellite's pseudoranges and Dopplers offset by the profile's latest
// entry at or before each epoch times the step's magnitude (from a profile file) or the ramp's
// value (inline), every other observation untouched (against the same seed's fault-free run,
// within the RINEX rounding of 1 mm and 1e-3 Hz); bad files and entries refused by name.
TEST(SimDataset, GnssFaultProfileOnOneSatelliteBothObservables) {
  const auto dir = testing::scratchDir("gnss_profile");
  SimulationOptions o = shortRun(12.0);
  o.simulate_camera = false;
  GnssNoiseModel gm;
  gm.rate_hz = 2.0;
  o.gnss_noise = gm;
  const SimulationResult n = runSimulation(o);
  std::string sat, other;
  for (const auto& so : n.gnss.epochs.front().epoch.satellites)
    if (so.sat.system == gnss::GnssSystem::kGps) (sat.empty() ? sat : other) = so.sat.toString();
  ASSERT_FALSE(sat.empty());
  ASSERT_FALSE(other.empty());
  const std::vector<std::array<double, 3>> profile = {{0.0, 1.5, 0.2}, {1.5, -2.0, 0.0}, {3.0, 4.0, -0.5}};
  {
    std::ofstream(dir / "profile.csv") << "t_s,pseudorange_m,doppler_mps\n0,1.5,0.2\n1.5,-2,0\n3,4,-0.5\n";
    std::ofstream(dir / "faults.yaml")
        << "faults:\n"
           "  - {sensor: gnss, observable: profile, satellites: [" << sat
        << "], profile_file: profile.csv, magnitude: 2, start: 2, end: 7}\n"
           "  - {sensor: gnss, observable: profile, satellites: [" << other
        << "], profile: [[0, 1, -1], [2, 3, 0.5]], shape: ramp, magnitude: 1, start: 8, end: 12}\n";
  }
  o.faults = (dir / "faults.yaml").string();
  const SimulationResult f = runSimulation(o);
  // The expected offsets, recomputed here.
  auto expected = [&](const std::string& s, double t, int column) {
    const bool first = s == sat;
    if (!first && s != other) return 0.0;
    const double start = first ? 2.0 : 8.0, end = first ? 7.0 : 12.0;
    if (!(t >= start && t < end)) return 0.0;
    const double scale = first ? 2.0 : (t - start) / (end - start);
    const std::vector<std::array<double, 3>> p = first ? profile : std::vector<std::array<double, 3>>{{0, 1, -1}, {2, 3, 0.5}};
    double v = 0.0;
    for (const auto& e : p)
      if (e[0] <= t - start + 1e-9) v = e[static_cast<std::size_t>(column)];
    return scale * v;
  };
  ASSERT_EQ(f.gnss.epochs.size(), n.gnss.epochs.size());
  int changed_pr = 0, changed_dop = 0;
  for (std::size_t k = 0; k < f.gnss.epochs.size(); ++k) {
    const auto& ef = f.gnss.epochs[k];
    const auto& en = n.gnss.epochs[k];
    ASSERT_EQ(ef.epoch.satellites.size(), en.epoch.satellites.size());
    for (std::size_t i = 0; i < ef.epoch.satellites.size(); ++i) {
      const auto& sf = ef.epoch.satellites[i];
      const bool bds = sf.sat.system == gnss::GnssSystem::kBeidou;
      const std::string code = bds ? "C2I" : "C1C", dcode = bds ? "D2I" : "D1C";
      const double dp = sf.find(code)->value - en.epoch.satellites[i].find(code)->value;
      const double lambda = ef.truth[i].wavelength_m;
      const double drr = -lambda * (sf.find(dcode)->value - en.epoch.satellites[i].find(dcode)->value);
      const std::string name = sf.sat.toString();
      ASSERT_NEAR(dp, expected(name, ef.t_s, 1), 6e-4) << name << " t=" << ef.t_s;
      ASSERT_NEAR(drr, expected(name, ef.t_s, 2), 6e-4 * lambda) << name << " t=" << ef.t_s;
      changed_pr += std::abs(dp) > 1e-2;
      changed_dop += std::abs(drr) > 1e-2;
    }
  }
  EXPECT_GT(changed_pr, 15);  // 10 epochs of the step and most of the ramp's 8 (the first at 0)
  EXPECT_GT(changed_dop, 10);
  const YAML::Node y = YAML::Load(faultsYaml(f));
  ASSERT_EQ(y["faults"].size(), 2u);
  EXPECT_EQ(y["faults"][0]["observable"].as<std::string>(), "profile");
  ASSERT_EQ(y["faults"][0]["profile"].size(), 3u);
  EXPECT_DOUBLE_EQ(y["faults"][0]["profile"][2][1].as<double>(), 4.0);
  EXPECT_EQ(y["faults"][0]["affected_measurements"].as<int>(), 17);  // 10 pseudoranges, 7 non-zero Dopplers
  // Refused, naming the file and the entry (YAML) or the line (CSV) and the field.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"  - {sensor: gnss, observable: profile, profile: [[0, 1, 1]], magnitude: 1, start: 1, end: 2}\n", "satellites"},
      {"  - {sensor: gnss, observable: profile, satellites: [G01], magnitude: 1, start: 1, end: 2}\n", "profile"},
      {"  - {sensor: gnss, observable: profile, satellites: [G01], profile: [[0, 1]], magnitude: 1, start: 1, end: 2}\n",
       "profile[0]"},
      {"  - {sensor: gnss, observable: profile, satellites: [G01], profile: [[1, 1, 1], [0, 1, 1]], magnitude: 1, start: 1, "
       "end: 2}\n",
       "increase"},
      {"  - {sensor: gnss, satellites: [G01], profile: [[0, 1, 1]], magnitude: 1, start: 1, end: 2}\n", "observable"}};
  expectFaultEntriesRefused(dir, bad);
  std::ofstream(dir / "bad.csv") << "t_s,pseudorange_m,doppler_mps\n0,1,1\n1,x,1\n";
  try {
    loadGnssProfile((dir / "bad.csv").string());
    ADD_FAILURE() << "accepted bad.csv";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.csv:3"), std::string::npos) << what;
    EXPECT_NE(what.find("pseudorange_m"), std::string::npos) << what;
  }
  fs::remove_all(dir);
}

// features: {count: 2}: exactly the two ids with the most observations inside the window
// (counted here from the fault-free run), shifted by the magnitude there and nowhere else.
TEST(SimDataset, VisionFaultOnTheLongestTracksInTheWindow) {
  const auto dir = testing::scratchDir("fault_count");
  SimulationOptions o = shortRun(20.0);
  const SimulationResult n = runSimulation(o);
  std::map<std::int64_t, int> seen;
  for (const auto& obs : n.features) {
    const double t = (obs.t_ns - n.t0_ns) * 1e-9;
    if (t >= 5 && t < 12) ++seen[obs.feature_id];
  }
  std::vector<std::pair<int, std::int64_t>> ranked;
  for (const auto& [id, k] : seen) ranked.push_back({-k, id});
  std::sort(ranked.begin(), ranked.end());
  ASSERT_GE(ranked.size(), 3u);
  const std::set<std::int64_t> expect{ranked[0].second, ranked[1].second};
  std::ofstream(dir / "faults.yaml") << "faults:\n  - {sensor: vision, features: {count: 2}, start: 5, end: 12, magnitude: 4}\n";
  o.faults = (dir / "faults.yaml").string();
  const SimulationResult f = runSimulation(o);
  ASSERT_EQ(f.faults.faults.size(), 1u);
  const auto& ids = f.faults.faults[0].feature_ids;
  EXPECT_EQ(std::set<std::int64_t>(ids.begin(), ids.end()), expect);
  std::set<std::int64_t> shifted;
  long long count = 0;
  for (std::size_t i = 0; i < f.features.size(); ++i) {
    const Eigen::Vector2d d = f.features[i].uv - n.features[i].uv;
    if (d.norm() == 0.0) continue;
    const double t = (f.features[i].t_ns - f.t0_ns) * 1e-9;
    EXPECT_TRUE(t >= 5 && t < 12) << t;
    EXPECT_NEAR(d.x(), 4.0, 1e-9);
    EXPECT_NEAR(d.y(), 4.0, 1e-9);
    shifted.insert(f.features[i].feature_id);
    ++count;
  }
  EXPECT_EQ(shifted, expect);
  EXPECT_EQ(count, -ranked[0].first - ranked[1].first);
  EXPECT_EQ(f.faults.faults[0].affected_measurements, count);
}

TEST(SimDataset, FilesReadBackWithoutLossAndConfigIsComplete) {
  const SimulationResult r = runSimulation(shortRun(10.0));
  const auto dir = testing::scratchDir("readback");
  writeDataset(r, dir.string());
  const auto imu = readImuCsv((dir / "imu.csv").string());
  ASSERT_EQ(imu.size(), r.imu.samples.size());
  for (std::size_t k = 0; k < imu.size(); ++k) {
    ASSERT_EQ(imu[k].t_ns, r.imu.samples[k].t_ns);
    ASSERT_LT((imu[k].gyro - r.imu.samples[k].gyro).cwiseAbs().maxCoeff(), 5.01e-10);
    ASSERT_LT((imu[k].accel - r.imu.samples[k].accel).cwiseAbs().maxCoeff(), 5.01e-10);
  }
  EXPECT_EQ(imu.front().t_ns % 5'000'000, 0);
  EXPECT_EQ(imu[1].t_ns - imu[0].t_ns, 5'000'000);
  const auto gt = readGroundTruthCsv((dir / "groundtruth.csv").string());
  ASSERT_EQ(gt.size(), r.imu.truth.size());
  for (std::size_t k = 0; k < gt.size(); ++k) {
    const auto& t = r.imu.truth[k];
    ASSERT_EQ(gt[k].t_ns, t.t_ns);
    ASSERT_LT((gt[k].p_w - t.state.p_w).cwiseAbs().maxCoeff(), 5.01e-7);
    ASSERT_LT((gt[k].v_w - t.state.v_w).cwiseAbs().maxCoeff(), 5.01e-7);
    ASSERT_LT(gt[k].q_wb.angularDistance(t.state.q_wb()), 3e-9);
    ASSERT_LT((gt[k].b_g - t.b_g).cwiseAbs().maxCoeff(), 5.01e-10);
    ASSERT_LT((gt[k].b_a - t.b_a).cwiseAbs().maxCoeff(), 5.01e-10);
  }
  const YAML::Node c = YAML::LoadFile((dir / "config.yaml").string());
  for (const char* key : {"dataset", "cam0", "imu", "gnss", "truth"}) EXPECT_TRUE(c[key]) << key;
  EXPECT_DOUBLE_EQ(c["imu"]["rate_hz"].as<double>(), 200.0);
  EXPECT_DOUBLE_EQ(c["imu"]["gyroscope_noise_density"].as<double>(), 1.6968e-04);
  EXPECT_NEAR(c["imu"]["gravity_magnitude"].as<double>(), 9.7878, 1e-3);
  EXPECT_EQ(c["truth"]["frame"].as<std::string>(), "w");
  EXPECT_DOUBLE_EQ(c["truth"]["origin_latitude_deg"].as<double>(), 22.34);
  EXPECT_DOUBLE_EQ(c["truth"]["origin_longitude_deg"].as<double>(), 114.26);
  EXPECT_EQ(c["dataset"]["start_t_ns"].as<std::int64_t>(), r.t0_ns);
  EXPECT_DOUBLE_EQ(c["gnss"]["rate_hz"].as<double>(), 10.0);
  EXPECT_EQ(c["gnss"]["systems"].size(), 4u);
  EXPECT_EQ(c["cam0"]["T_imu_cam"].size(), 16u);
  // t_ns / 1e9 is GPS seconds: the start is 2021-03-15 03:00:00 GPST = week 2149, TOW 97200 s.
  EXPECT_EQ(r.t0_ns, (2149LL * 604800 + 97200) * 1'000'000'000LL);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imgiv::sim
