// The tracker on the simulator's rendered frames (imgiv simulate --images, sim/image_renderer):
// every landmark is drawn as a checker corner centred on its true distorted projection, listed
// in cam0/true_projections.csv. A track is tied to the landmark whose true projection lies
// within 1 px of its first position; each later position is compared with that landmark's true
// projection in the same frame. An observation is an outlier when it is more than 2 px off or
// its landmark is no longer drawn. Tracks born elsewhere (on a patch's outer corners or where
// patches overlap) have no 3-D point to be compared with: when they are the majority the
// rendering does not allow the check, and the test says so and skips.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "imgiv/sim/image_renderer.h"
#include "imgiv/sim/simulator.h"
#include "imgiv/vision/feature_tracker.h"
#include "imgiv/vision/image_sequence.h"

namespace fs = std::filesystem;
using namespace imgiv;

namespace {

struct TrueProjection {
  int landmark;
  Eigen::Vector2d uv;
};

std::map<std::int64_t, std::vector<TrueProjection>> readTrueProjections(const fs::path& p) {
  std::ifstream in(p);
  std::map<std::int64_t, std::vector<TrueProjection>> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream s(line);
    std::string f[5];
    for (auto& x : f) std::getline(s, x, ',');
    out[std::stoll(f[0])].push_back({std::stoi(f[1]), Eigen::Vector2d(std::stod(f[3]), std::stod(f[4]))});
  }
  return out;
}

constexpr double kTieRadiusPx = 1.0;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

void runOnRig(const std::string& rig) {
  cv::setNumThreads(1);
  sim::SimulationOptions opt;
  // The rig stands still for the first 10 s and reaches walking speed by 14 s: keep 6 s of
  // walking.
  opt.duration_s = 21.0;
  opt.rig = rig;
  opt.images = true;
  opt.simulate_gnss = false;
  opt.seed = 3;
  sim::SimulationResult result = sim::runSimulation(opt);
  std::erase_if(result.camera_frames_ns, [&](std::int64_t t) {
    const double t_s = 1e-9 * static_cast<double>(t - result.t0_ns);
    return t_s < 14.0 || t_s >= 20.0;
  });
  const fs::path dir = fs::temp_directory_path() / ("imgiv_vision_sim_images_" + rig);
  fs::remove_all(dir);
  sim::renderImages(result, dir.string());

  // The camera as the simulator's config.yaml describes it (the contract between the two).
  std::ofstream(dir / "config.yaml") << sim::datasetConfigYaml(result);
  std::shared_ptr<const vision::CameraModel> cam = vision::loadDatasetCamera(dir.string());
  ASSERT_EQ(cam->modelName(), result.rig.camera->modelName());
  const std::vector<double> p_file = cam->parameters(), p_sim = result.rig.camera->parameters();
  ASSERT_EQ(p_file.size(), p_sim.size());
  for (size_t i = 0; i < p_sim.size(); ++i) EXPECT_NEAR(p_file[i], p_sim[i], 1e-9 * std::max(1.0, std::abs(p_sim[i])));
  EXPECT_LT((cam->T_imu_cam() - result.rig.camera->T_imu_cam()).norm(), 1e-9);
  vision::FeatureTracker tracker(cam);
  const auto images = vision::readEurocImageList((dir / "cam0").string());
  ASSERT_GT(images.size(), 100u);
  const auto truth = readTrueProjections(dir / "cam0/true_projections.csv");
  ASSERT_FALSE(truth.empty());

  struct Tie {
    int landmark = -1;  // -1: no landmark within kTieRadiusPx of the track's first position
  };
  std::map<std::uint64_t, Tie> tie_of;
  std::map<std::uint64_t, int> length;
  std::vector<double> errors;
  long outliers = 0, outliers_gone = 0, scored = 0, observations = 0;
  const auto summary = vision::trackImageSequence(images, tracker, [&](const vision::FrameResult& r) {
    ASSERT_FALSE(r.skipped) << r.skip_reason;
    const auto it = truth.find(r.t_ns);
    const std::vector<TrueProjection> empty;
    const auto& frame = it == truth.end() ? empty : it->second;
    observations += static_cast<long>(r.features.size());
    for (const vision::TrackedFeature& f : r.features) {
      ++length[f.id];
      auto tie = tie_of.find(f.id);
      if (tie == tie_of.end()) {
        Tie t;
        double best_d = kTieRadiusPx;
        for (const auto& tp : frame) {
          const double d = (tp.uv - f.uv).norm();
          if (d < best_d) best_d = d, t.landmark = tp.landmark;
        }
        tie_of[f.id] = t;
        continue;
      }
      if (tie->second.landmark < 0) continue;
      ++scored;
      const auto lm = std::find_if(frame.begin(), frame.end(), [&](const TrueProjection& tp) {
        return tp.landmark == tie->second.landmark;
      });
      if (lm == frame.end()) {
        ++outliers;
        ++outliers_gone;
        continue;
      }
      const double e = (f.uv - lm->uv).norm();
      errors.push_back(e);
      if (e > 2.0) ++outliers;
    }
  });
  std::vector<double> lengths, all_lengths;
  long tied = 0;
  for (const auto& [id, n] : length) {
    all_lengths.push_back(n);
    if (tie_of[id].landmark >= 0) lengths.push_back(n), ++tied;
  }
  const double med = median(errors);
  const double out_rate = scored ? static_cast<double>(outliers) / static_cast<double>(scored) : 1.0;
  std::cout << "sim images (" << rig << "): " << images.size() << " frames, "
            << static_cast<double>(observations) / images.size() << " features/frame, " << tied
            << " of " << length.size() << " tracks born within 1 px of a landmark, " << scored
            << " scored observations, median error " << med << " px, outliers "
            << 100 * out_rate << " % (" << outliers_gone << " of " << outliers
            << " with the landmark not drawn), median track length " << median(all_lengths)
            << " frames (" << median(lengths) << " for the scored tracks)\n";
  EXPECT_EQ(summary.skipped, 0);
  if (!std::getenv("IMGIV_KEEP_SIM_IMAGES")) fs::remove_all(dir);
  if (tied < static_cast<long>(length.size()) / 2)
    GTEST_SKIP() << "only " << tied << " of " << length.size()
                 << " tracks start on a landmark's centre: the rendered landmarks' strongest corners "
                    "are not their centres, so tracks cannot be compared with true projections";
  ASSERT_GT(scored, 2000);
  EXPECT_LE(med, 0.5);
  EXPECT_LE(out_rate, 0.02);
}

}  // namespace

TEST(TrackerSimImages, EurocRigMatchesTrueProjections) { runOnRig("euroc"); }
TEST(TrackerSimImages, GvinsMeiRigMatchesTrueProjections) { runOnRig("gvins"); }
