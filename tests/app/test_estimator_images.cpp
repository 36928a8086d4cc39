// imgiv run from images: on a 40 s simulated dataset rendered with images, the
// runner without cam0/features.csv tracks the images with the vision front end; its mean
// horizontal error is within 20 % of the run from the simulator's features of the same
// dataset (on the 90 s run: 0.483 m from images, 0.475 m from features).
#include <filesystem>
#include <iostream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "imgiv/app/dataset_runner.h"
#include "imgiv/sim/simulator.h"

namespace imgiv::app {
namespace {

TEST(EstimatorImages, RunFromImagesWithin20PercentOfTheRunFromFeatures) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("imgiv_estimator_images_" + std::to_string(::getpid()));
  sim::SimulationOptions o;
  o.duration_s = 40.0;
  o.seed = 1;
  o.images = true;
  sim::writeDataset(sim::runSimulation(o), (dir / "with_features").string());
  fs::copy(dir / "with_features", dir / "images_only", fs::copy_options::recursive);
  fs::remove(dir / "images_only/cam0/features.csv");

  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;  // accuracy, not speed: a sanitizer build is ~10x slower
  ro.dataset = (dir / "with_features").string();
  const RunSummary f = runDataset(ro);
  ro.dataset = (dir / "images_only").string();
  const RunSummary i = runDataset(ro);
  std::cout << "features: " << toJson(f) << "images: " << toJson(i);
  EXPECT_EQ(f.vision_source, "features");
  EXPECT_EQ(i.vision_source, "images");
  EXPECT_EQ(i.skipped_frames, 0);
  ASSERT_GT(f.smoother.epochs, 100);
  ASSERT_GT(i.smoother.epochs, 100);
  EXPECT_LT(std::abs(i.smoother.h_mean - f.smoother.h_mean), 0.2 * f.smoother.h_mean);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imgiv::app
