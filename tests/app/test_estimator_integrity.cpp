// The estimator's integrity step end to end on 60 s sports fields with camera (seed 1), fault
// free and with a GNSS step, run through the dataset runner.
//  * false alarms: the expected count is Σ over evaluated epochs of 1 − (1 − P_FA)^(tested
//    blocks) ≈ 3·1e-5 per epoch, ~0.003 over the run, so any false alarm is a failure
//    (probability < 1 % if the tests are calibrated);
//  * no misleading epoch (HPE > HPEB) and a finite average HPEB above the average HPE;
//  * every GNSS epoch appears in epochs.csv (the estimator answers each one).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "imgiv/app/dataset_runner.h"
#include "imgiv/sim/simulator.h"
#include "../estimator/sim_dataset.h"
#include "one_satellite_fault.h"

namespace imgiv::app {
namespace {

TEST(EstimatorIntegrity, FaultFreeRunHasNoFalseAlarmAndBoundsTheError) {
  const std::string data = estimator::testing::simulatedDataset(60.0, true);
  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;  // accuracy, not speed: a sanitizer build is ~10x slower
  ro.dataset = data;
  ro.out_dir = (std::filesystem::path(data) / "run_integrity").string();
  ro.estimator.integrity.enabled = true;
  const RunSummary s = runDataset(ro);
  std::cout << toJson(s);
  ASSERT_TRUE(s.has_truth);
  EXPECT_EQ(s.output_epochs, s.gnss_epochs);
  EXPECT_GT(s.integrity.evaluated_epochs, 80);
  EXPECT_EQ(s.integrity.evaluated_epochs, s.integrity.fault_free_epochs);
  EXPECT_LT(s.integrity.expected_false_alarms, 0.01);
  EXPECT_EQ(s.integrity.false_alarms, 0);
  EXPECT_EQ(s.integrity.misleading, 0);
  EXPECT_EQ(s.integrity.hazardous, 0);
  // Every solve converged: the reported state is the optimum the bounds describe, within
  // IntegrityOptions::pending_step_note_m (1 cm; 0.7 mm at most here).
  EXPECT_EQ(s.integrity.unconverged_epochs, 0);
  EXPECT_LT(s.integrity.pending_step_h_max, 0.01);
  EXPECT_GT(s.integrity.hpeb_mean, s.integrity.hpe_mean);
  EXPECT_TRUE(std::isfinite(s.integrity.hpeb_mean));
  // epochs.csv: one row per GNSS epoch.
  std::ifstream in(std::filesystem::path(ro.out_dir) / "epochs.csv");
  std::string line;
  int rows = -1;
  while (std::getline(in, line))
    if (!line.starts_with('#')) ++rows;  // the origin comment is not a row
  EXPECT_EQ(rows, s.gnss_epochs);
}

// A 15 m step on one GPS satellite's pseudorange from 40 to 50 s (the paper's GNSS fault,
// shortened): detected within 1 s of its start (imgiv table's latency check), that satellite
// excluded, and no misleading epoch. The simulator picks the satellite and writes it into
// faults.yaml; the runner reads it for the evaluation only.
TEST(EstimatorIntegrity, GnssStepIsDetectedAndTheSatelliteExcluded) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("imgiv_integrity_gnss_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path yaml = dir / "faults_in.yaml";
  std::ofstream(yaml) << "faults:\n  - {sensor: gnss, observable: pseudorange, magnitude: 15, start: 40, end: 50}\n";
  sim::SimulationOptions o;
  o.duration_s = 60.0;
  o.seed = 1;
  o.faults = yaml.string();
  sim::writeDataset(sim::runSimulation(o), (dir / "data").string());
  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;  // accuracy, not speed: a sanitizer build is ~10x slower
  ro.dataset = (dir / "data").string();
  ro.estimator.integrity.enabled = true;
  const RunSummary s = runDataset(ro);
  std::cout << toJson(s);
  ASSERT_NO_FATAL_FAILURE(testing::expectTheSatelliteFaultDetected(s));
  EXPECT_EQ(s.integrity.misleading, 0);
  EXPECT_EQ(s.integrity.false_alarms, 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imgiv::app
