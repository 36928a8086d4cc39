// The GNSS outage fault of the fault YAML (`sensor: gnss, observable: outage`): every
// satellite observation inside the window is gone from obs.rnx, the epochs stay (with no
// satellite), everything outside the window is what the same seed gives without the fault,
// and faults.yaml counts the removed observations (checked against the fault-free run).
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "imgiv/gnss/rinex_observation_reader.h"
#include "imgiv/sim/fault_schedule.h"
#include "imgiv/sim/simulator.h"
#include "sim_test_support.h"

namespace imgiv::sim {
namespace {

gnss::ObservationData simulateTo(const std::filesystem::path& dir, const std::string& faults) {
  SimulationOptions o;
  o.duration_s = 12.0;
  o.seed = 3;
  o.simulate_camera = false;
  o.faults = faults;
  writeDataset(runSimulation(o), dir.string());
  return gnss::readRinexObservation((dir / "gnss/obs.rnx").string());
}

TEST(SimGnssOutage, RemovesEverySatelliteInTheWindowAndNothingElse) {
  const auto dir = testing::scratchDir("gnss_outage");
  const auto yaml = dir / "faults_in.yaml";
  std::ofstream(yaml) << "faults:\n  - {sensor: gnss, observable: outage, start: 5, end: 8}\n";
  const gnss::ObservationData ref = simulateTo(dir / "ref", "none");
  const gnss::ObservationData out = simulateTo(dir / "out", yaml.string());
  ASSERT_EQ(out.epochs.size(), ref.epochs.size());
  ASSERT_GT(ref.epochs.size(), 100u);  // 10 Hz over 12 s
  const double t0 = ref.epochs.front().time.gpsSeconds();
  std::int64_t removed = 0;
  int empty_epochs = 0;
  for (std::size_t i = 0; i < ref.epochs.size(); ++i) {
    const auto& a = ref.epochs[i];
    const auto& b = out.epochs[i];
    EXPECT_DOUBLE_EQ(a.time.gpsSeconds(), b.time.gpsSeconds());
    const double t = a.time.gpsSeconds() - t0;
    if (t >= 5.0 - 1e-6 && t < 8.0 - 1e-6) {
      EXPECT_TRUE(b.satellites.empty()) << "t = " << t;
      removed += static_cast<std::int64_t>(a.satellites.size());
      ++empty_epochs;
      continue;
    }
    ASSERT_EQ(a.satellites.size(), b.satellites.size()) << "t = " << t;
    EXPECT_GE(b.satellites.size(), 4u);
    for (std::size_t s = 0; s < a.satellites.size(); ++s) {
      EXPECT_EQ(a.satellites[s].sat, b.satellites[s].sat);
      for (const auto& [code, v] : a.satellites[s].values) {
        const auto* w = b.satellites[s].find(code);
        ASSERT_NE(w, nullptr);
        EXPECT_EQ(v.value, w->value) << code << " at t = " << t;
      }
    }
  }
  EXPECT_EQ(empty_epochs, 30);
  const YAML::Node f = YAML::LoadFile((dir / "out/faults.yaml").string())["faults"];
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0]["sensor"].as<std::string>(), "gnss");
  EXPECT_EQ(f[0]["observable"].as<std::string>(), "outage");
  EXPECT_EQ(f[0]["satellites"].size(), 0u);
  EXPECT_EQ(f[0]["affected_measurements"].as<std::int64_t>(), removed);
  std::filesystem::remove_all(dir);
}

TEST(SimGnssOutage, TakesNoMagnitudeAndNoSatellites) {
  const auto dir = testing::scratchDir("gnss_outage_yaml");
  const auto ok = dir / "ok.yaml", bad = dir / "bad.yaml";
  std::ofstream(ok) << "faults:\n  - {sensor: gnss, observable: outage, start: 1, end: 2}\n";
  const FaultSchedule s = loadFaultFile(ok.string());
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_EQ(s.faults[0].observable, "outage");
  EXPECT_EQ(s.faults[0].select_count, 0);
  EXPECT_EQ(s.faults[0].label(), "gnss/outage");
  std::ofstream(bad) << "faults:\n  - {sensor: gnss, observable: outage, satellites: [G05], start: 1, end: 2}\n";
  EXPECT_THROW(loadFaultFile(bad.string()), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace imgiv::sim
