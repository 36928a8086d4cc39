// imgiv run's camera-frame flags as a user gives them, on a simulated sports field whose 20 Hz
// camera is 17 ms off the GNSS epochs: the default reach (30 ms) takes one moved frame per
// keyframe, a 2 ms reach takes none; the summary's vision counts say so. Values the estimator
// cannot use are refused by the command line.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "command_test_support.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json runSummary(const fs::path& dataset, const fs::path& out, const std::string& flags) {
  const fs::path log = out.string() + ".json";
  const int rc = imgiv::testing::imgiv("run " + dataset.string() + " --out " + out.string() +
                                           " --time-budget 1000 " + flags,
                                       log);
  EXPECT_EQ(rc, 0) << "imgiv run " << flags << ": see " << log;
  std::ifstream in(log);
  return json::parse(in);
}

TEST(RunCameraFlags, TheFrameReachDecidesWhichOffsetFramesAreTaken) {
  const fs::path dir = imgiv::testing::scratch("camera_flags");
  fs::create_directories(dir);
  ASSERT_EQ(imgiv::testing::imgiv("simulate --seed 2 --duration 20 --camera-offset 0.017 --quiet --out " +
                                      (dir / "data").string(),
                                  dir / "simulate.log"),
            0);
  const json wide = runSummary(dir / "data", dir / "default", "");
  const json narrow = runSummary(dir / "data", dir / "narrow", "--camera-max-offset 0.002");

  const json& v = wide.at("vision");
  ASSERT_GT(v.at("frames_taken").get<int>(), 5);
  // Every frame taken is 17 ms off its keyframe, so every one is moved.
  EXPECT_EQ(v.at("frames_taken_compensated"), v.at("frames_taken"));
  EXPECT_GT(v.at("vision_factors_per_keyframe").get<double>(), 50.0);

  const json& n = narrow.at("vision");
  EXPECT_EQ(n.at("frames").get<int>(), v.at("frames").get<int>());
  EXPECT_EQ(n.at("frames_taken").get<int>(), 0);
  EXPECT_EQ(n.at("vision_factors_per_keyframe").get<double>(), 0.0);
  EXPECT_GT(n.at("keyframes_without_frame").get<int>(), v.at("keyframes_without_frame").get<int>());

  EXPECT_NE(imgiv::testing::imgiv("run " + (dir / "data").string() + " --out " + (dir / "bad").string() +
                                      " --camera-max-offset -0.01",
                                  dir / "bad.log"),
            0);
  EXPECT_NE(imgiv::testing::imgiv("run " + (dir / "data").string() + " --out " + (dir / "bad").string() +
                                      " --camera-image-acceleration -1",
                                  dir / "bad.log"),
            0);
  fs::remove_all(dir);
}

}  // namespace
