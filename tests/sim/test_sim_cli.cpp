// imgiv simulate from the command line: two runs with one seed give the same bytes; a bad
// option is refused with a non-zero exit.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "sim_test_support.h"

#ifndef IMGIV_CLI
#define IMGIV_CLI ""
#endif

namespace {
namespace fs = std::filesystem;

int run(const std::string& args) {
  const std::string cmd = std::string(IMGIV_CLI) + " simulate " + args + " > /dev/null 2>&1";
  return std::system(cmd.c_str());
}

TEST(SimulateCommand, SameSeedSameBytesThroughTheCli) {
  if (std::string(IMGIV_CLI).empty()) GTEST_SKIP() << "the imgiv program is not built";
  const auto a = imgiv::sim::testing::scratchDir("cli_a"), b = imgiv::sim::testing::scratchDir("cli_b");
  ASSERT_EQ(run("--scenario sports-field --faults vision --seed 3 --duration 8 --out " + a.string()), 0);
  ASSERT_EQ(run("--scenario sports-field --faults vision --seed 3 --duration 8 --out " + b.string()), 0);
  for (const char* f : {"config.yaml", "faults.yaml", "imu.csv", "groundtruth.csv", "cam0/features.csv",
                        "cam0/landmarks.csv", "cam0/feature_landmarks.csv", "gnss/obs.rnx", "gnss/nav.rnx", "gnss/receiver_clock.csv"}) {
    ASSERT_TRUE(fs::exists(a / f)) << f;
    EXPECT_EQ(imgiv::sim::testing::readBytes(a / f), imgiv::sim::testing::readBytes(b / f)) << f;
  }
  EXPECT_NE(run("--faults sideways --duration 1 --out " + a.string()), 0);
  EXPECT_NE(run("--rig kinect --duration 1 --out " + a.string()), 0);
  fs::remove_all(a);
  fs::remove_all(b);
}

}  // namespace
