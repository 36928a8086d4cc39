// The tracker on the simulator's rendered frames (imgiv simulate --images, sim/image_renderer):
// every drawn landmark is a checker-corner sprite centred on its true distorted projection,
// with a free ring around it, listed in cam0/true_projections.csv. A track is tied to the drawn
// landmark whose true projection lies within kTieRadiusPx of its first position; each later
// position is compared with that landmark's true projection in the same frame. An observation
// is an outlier when it is more than 2 px off or its landmark is no longer drawn. Tracks born
// elsewhere (noise, a sprite's rim) have no 3-D point to be compared with: they are counted
// and must stay a small part of the output.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "imgiv/sim/image_renderer.h"
#include "imgiv/sim/simulator.h"
#include "imgiv/vision/feature_tracker.h"
#include "imgiv/vision/image_sequence.h"
#include "imgiv/vision/track_dataset.h"
#include "median.h"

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

// Shi-Tomasi corners are integer pixels unless refined, and noise moves the corner's peak:
// 2 px, far below the 26 px between two sprites' centres (radius 7 + 7 + a free ring of 8 +
// 4), so the tie is never ambiguous.
constexpr double kTieRadiusPx = 2.0;

using imgiv::testing::median;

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
  sim::RenderOptions ro;
  const sim::RenderStats rs = sim::renderImages(result, dir.string(), ro);
  std::cout << "rendered " << rs.frames << " frames: " << double(rs.drawn) / rs.frames << " of "
            << double(rs.visible) / rs.frames << " visible landmarks drawn per frame, " << rs.dropped_for_space
            << " dropped for space\n";

  // The camera as the simulator's config.yaml describes it (the contract between the two).
  std::ofstream(dir / "config.yaml") << sim::datasetConfigYaml(result);
  std::shared_ptr<const vision::CameraModel> cam = vision::loadDatasetCamera(dir.string());
  ASSERT_EQ(cam->modelName(), result.rig.camera->modelName());
  const std::vector<double> p_file = cam->parameters(), p_sim = result.rig.camera->parameters();
  ASSERT_EQ(p_file.size(), p_sim.size());
  for (size_t i = 0; i < p_sim.size(); ++i) EXPECT_NEAR(p_file[i], p_sim[i], 1e-9 * std::max(1.0, std::abs(p_sim[i])));
  EXPECT_LT((cam->T_imu_cam() - result.rig.camera->T_imu_cam()).norm(), 1e-9);
  // The tracker as `imgiv run` sets it for a simulated dataset (datasetTrackOptions): an
  // absolute floor on corner strength (the flat sky and ground give only noise "corners" once
  // the sprites are taken) and sub-pixel corners, exact on checker corners.
  const vision::TrackerOptions topt = vision::datasetTrackOptions(dir.string()).tracker;
  EXPECT_GT(topt.min_corner_eigenvalue, 0.0);
  EXPECT_GT(topt.subpixel_half_window, 0);
  vision::FeatureTracker tracker(cam, topt);
  const auto images = vision::readEurocImageList((dir / "cam0").string());
  ASSERT_GT(images.size(), 100u);
  const auto truth = readTrueProjections(dir / "cam0/true_projections.csv");
  ASSERT_FALSE(truth.empty());

  struct Tie {
    int landmark = -1;  // -1: no landmark within kTieRadiusPx of the track's first position
  };
  std::map<std::uint64_t, Tie> tie_of;
  std::map<std::uint64_t, int> length;
  std::map<std::uint64_t, std::int64_t> last_t;
  std::vector<std::int64_t> frame_times;
  std::vector<double> errors;
  long outliers = 0, outliers_gone = 0, scored = 0, observations = 0;
  long untied_later = 0, lost_lk = 0, rejected_fb = 0, rejected_ransac = 0, detected = 0;
  // Gyro-aided, as `imgiv run` tracks a dataset with an IMU file (no bias subtracted), unless
  // IMGIV_SIM_IMAGES_NO_GYRO is set.
  std::vector<vision::GyroSample> gyro;
  for (const auto& smp : result.imu.samples) gyro.push_back({smp.t_ns, smp.gyro});
  const std::vector<vision::GyroSample>* gyro_arg = std::getenv("IMGIV_SIM_IMAGES_NO_GYRO") ? nullptr : &gyro;
  const auto summary = vision::trackImageSequence(images, tracker, [&](const vision::FrameResult& r) {
    ASSERT_FALSE(r.skipped) << r.skip_reason;
    const auto it = truth.find(r.t_ns);
    const std::vector<TrueProjection> empty;
    const auto& frame = it == truth.end() ? empty : it->second;
    observations += static_cast<long>(r.features.size());
    lost_lk += r.stats.lost_lk, rejected_fb += r.stats.rejected_fb, rejected_ransac += r.stats.rejected_ransac,
        detected += r.stats.detected;
    frame_times.push_back(r.t_ns);
    for (const vision::TrackedFeature& f : r.features) {
      ++length[f.id];
      last_t[f.id] = r.t_ns;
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
      if (tie->second.landmark < 0) {
        ++untied_later;
        continue;
      }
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
  }, gyro_arg, Eigen::Vector3d::Zero());
  // How the tracks tied to a landmark end: the landmark still drawn in the next frame (the
  // tracker lost it) or not (hidden, out of the image, faded out).
  long end_drawn = 0, end_gone = 0;
  for (const auto& [id, tt] : last_t) {
    if (tie_of[id].landmark < 0) continue;
    const auto fi = std::find(frame_times.begin(), frame_times.end(), tt);
    if (fi + 1 == frame_times.end()) continue;
    const auto tf = truth.find(*(fi + 1));
    const bool drawn = tf != truth.end() && std::any_of(tf->second.begin(), tf->second.end(), [&](const TrueProjection& tp) {
      return tp.landmark == tie_of[id].landmark;
    });
    ++(drawn ? end_drawn : end_gone);
  }
  std::vector<double> lengths, all_lengths;
  long tied = 0;
  for (const auto& [id, n] : length) {
    all_lengths.push_back(n);
    if (tie_of[id].landmark >= 0) lengths.push_back(n), ++tied;
  }
  const double mean_tied_length =
      lengths.empty() ? 0.0 : std::accumulate(lengths.begin(), lengths.end(), 0.0) / static_cast<double>(lengths.size());
  const double med = median(errors);
  const double out_rate = scored ? static_cast<double>(outliers) / static_cast<double>(scored) : 1.0;
  std::cout << "sim images (" << rig << (gyro_arg ? ", gyro-aided" : "") << "): " << images.size() << " frames, "
            << static_cast<double>(observations) / images.size() << " features/frame; " << tied << " of "
            << length.size() << " tracks born within " << kTieRadiusPx << " px of a drawn landmark, " << scored
            << " later observations of them scored: median error " << med << " px, outliers " << 100 * out_rate
            << " % (" << outliers_gone << " of " << outliers << " with the landmark no longer drawn); median track length "
            << median(all_lengths) << " frames (tied tracks: median " << median(lengths) << ", mean "
            << mean_tied_length << "); tied tracks ended with the landmark still drawn " << end_drawn << ", gone "
            << end_gone << "; " << untied_later << " later observations of untied tracks (not scored); lost: " << lost_lk
            << " LK, " << rejected_fb << " forward-backward, " << rejected_ransac << " RANSAC; " << detected
            << " detected\n";
  EXPECT_EQ(summary.skipped, 0);
  if (!std::getenv("IMGIV_KEEP_SIM_IMAGES")) fs::remove_all(dir);
  // The rendering gives each landmark one corner: most tracks start on one, and most of what
  // the tracker reports can be scored.
  EXPECT_GT(tied, static_cast<long>(length.size()) / 2);
  EXPECT_GT(scored, 4 * untied_later);
  ASSERT_GT(scored, 2000);
  EXPECT_LE(med, 0.5);
  EXPECT_LE(out_rate, 0.02);
}

}  // namespace

TEST(TrackerSimImages, EurocRigMatchesTrueProjections) { runOnRig("euroc"); }
TEST(TrackerSimImages, GvinsMeiRigMatchesTrueProjections) { runOnRig("gvins"); }
