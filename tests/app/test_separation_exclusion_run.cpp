// Exclusion by solution separation (IntegrityOptions::ExclusionRule::kSeparation) through the
// dataset runner: a 15 m step on one GPS satellite's pseudorange from 40 to 50 s of a 60 s
// sports field with camera (seed 1). The separation alarms, the satellite the simulator chose is
// the one excluded (and nothing else is), and at every keyframe after an exclusion the level of
// the re-solved window — HPL_ss with the satellite's rows out of the modes — is above the error.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "imgiv/app/dataset_runner.h"
#include "../estimator/sim_dataset.h"
#include "one_satellite_fault.h"

namespace imgiv::app {
namespace {

TEST(SeparationExclusionRun, GnssStepIsExcludedBySeparationAndTheLevelBoundsTheError) {
  namespace fs = std::filesystem;
  const fs::path yaml = fs::temp_directory_path() / ("imgiv_separation_fde_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(yaml) << "faults:\n  - {sensor: gnss, observable: pseudorange, magnitude: 15, start: 40, end: 50}\n";
  const std::string data = estimator::testing::simulatedDataset(60.0, true, yaml.string(), "_gnss_step");
  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;
  ro.dataset = data;
  ro.out_dir = (fs::path(data) / "run_separation_fde").string();
  ro.estimator.integrity.enabled = true;
  ro.estimator.integrity.solution_separation = true;
  ro.estimator.integrity.exclusion_rule = estimator::ExclusionRule::kSeparation;
  std::set<std::string> excluded;
  int after_exclusion = 0, bounded_after_exclusion = 0, alarms = 0;
  ro.on_epoch = [&](const estimator::EpochResult& r, const Eigen::Vector3d* truth) {
    if (!r.keyframe || !r.integrity.evaluated) return;
    const estimator::IntegrityReport& ir = r.integrity;
    alarms += ir.fault_detected;
    excluded.insert(ir.excluded.begin(), ir.excluded.end());
    if (ir.excluded.empty() || !ir.separation_evaluated || !truth) return;
    ++after_exclusion;
    bounded_after_exclusion += (r.position_enu - *truth).head<2>().norm() <= ir.hpl_ss;
  };
  const RunSummary s = runDataset(ro);
  std::cout << "alarms " << alarms << ", keyframes after an exclusion " << after_exclusion << ", HPL_ss mean "
            << s.integrity.separation_bound.hpl_mean << " m\n";
  ASSERT_NO_FATAL_FAILURE(testing::expectTheSatelliteFaultDetected(s));
  const FaultDetectionReport& f = s.integrity.faults[0];
  EXPECT_EQ(excluded, std::set<std::string>{"gnss:" + f.fault.satellites[0]});
  EXPECT_GT(alarms, 0);
  EXPECT_GT(after_exclusion, 0);
  EXPECT_EQ(bounded_after_exclusion, after_exclusion);
  EXPECT_EQ(s.integrity.separation_bound.misleading, 0);
  fs::remove(yaml);
}

}  // namespace
}  // namespace imgiv::app
