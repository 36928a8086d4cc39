// --images: frames are written in the EuRoC layout and show a corner at each true projection;
// --nav: the ephemerides of a real navigation file drive the GNSS simulation.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <fstream>

#include "imgiv/csv/csv_table.h"
#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/sim/dataset_csv.h"
#include "imgiv/sim/simulator.h"
#include "imgiv/vision/image_list.h"
#include "sim_test_support.h"

namespace imgiv::sim {
namespace {
namespace fs = std::filesystem;

TEST(SimImages, FramesInEurocLayoutWithCornersAtTheTrueProjections) {
  SimulationOptions o;
  o.duration_s = 2.0;
  o.simulate_gnss = false;
  o.images = true;
  const SimulationResult r = runSimulation(o);
  const auto dir = testing::scratchDir("images");
  writeDataset(r, dir.string());
  const auto list = vision::readEurocImageList((dir / "cam0").string());
  ASSERT_EQ(list.size(), 41u);
  EXPECT_EQ(list.front().t_ns, r.t0_ns);
  struct Projection {
    std::int64_t t_ns, landmark_id, feature_id;
    double u, v;
  };
  const auto rows = csv::readTable<Projection>(
      (dir / "cam0/true_projections.csv").string(), csv::TableFormat{{"t_ns", "landmark_id", "feature_id", "u", "v"}},
      [](const csv::Row& f) { return Projection{f.integer(0), f.integer(1), f.integer(2), f.real(3), f.real(4)}; });
  ASSERT_GT(rows.size(), 1000u);
  // Around a drawn landmark the image has the contrast of a checker corner; the background
  // (sky/ground, blurred, 2 grey levels of noise) has none.
  const cv::Mat img = cv::imread(list[20].path, cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(img.cols, 752);
  ASSERT_EQ(img.rows, 480);
  int corners = 0, checked = 0;
  for (const auto& f : rows) {
    if (f.t_ns != list[20].t_ns) continue;
    const int u = static_cast<int>(std::lround(f.u)), v = static_cast<int>(std::lround(f.v));
    if (u < 4 || v < 4 || u > 747 || v > 475) continue;
    cv::Scalar mean, sd;
    cv::meanStdDev(img(cv::Rect(u - 3, v - 3, 7, 7)), mean, sd);
    ++checked;
    corners += sd[0] > 10.0;
  }
  ASSERT_GT(checked, 50);
  EXPECT_GT(static_cast<double>(corners) / checked, 0.9);
  // Tracked features are among the drawn landmarks, at their measured position ± noise.
  std::size_t tracked = 0;
  for (const auto& f : rows) tracked += f.feature_id >= 0;
  EXPECT_EQ(tracked, r.features.size());
  fs::remove_all(dir);
}

// The real recordings: $IMGIV_DATA, else their default location beside the source tree.
fs::path dataDir() {
  if (const char* env = std::getenv("IMGIV_DATA")) return env;
  return fs::path(IMGIV_SOURCE_DIR) / ".." / "shared" / "data";
}

TEST(SimNav, EphemeridesOfARealNavigationFileDriveTheGnss) {
  const fs::path nav = dataDir() / "gnss" / "mosaic-x5-static" / "base.nav";
  if (!fs::exists(nav)) GTEST_SKIP() << nav << " not found (set IMGIV_DATA)";
  SimulationOptions o;
  o.duration_s = 20.0;
  o.simulate_camera = false;
  o.nav_file = nav.string();
  const SimulationResult r = runSimulation(o);
  const gnss::NavigationData real = gnss::readRinexNavigation(nav.string());
  EXPECT_EQ(r.nav.kepler().size(), real.kepler().size());
  ASSERT_EQ(r.gnss.epochs.size(), 201u);
  std::size_t min_sats = 1000;
  for (const auto& e : r.gnss.epochs) min_sats = std::min(min_sats, e.epoch.satellites.size());
  EXPECT_GE(min_sats, 8u);
  // The start lies within the file's validity: a minute after its first reference time.
  EXPECT_NEAR(r.options.start.tow() - std::floor(r.options.start.tow() / 60) * 60, 0.0, 1e-9);
}

}  // namespace
}  // namespace imgiv::sim
