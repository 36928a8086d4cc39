// The tracker on the real EuRoC V1_01 excerpt (95 frames, MAV on the ground, motors running):
// mean features per frame, median track length and the median drift of a track's position
// between its first and last frame, computed here from the rows of the features CSV the
// tracker wrote. Skipped with a message when the excerpt is absent.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "imgiv/vision/feature_tracker.h"
#include "imgiv/vision/features_csv.h"
#include "imgiv/vision/image_sequence.h"
#include "imgiv/vision/track_dataset.h"
#include "median.h"

namespace fs = std::filesystem;
using namespace imgiv::vision;

namespace {

// The real recordings: $IMGIV_DATA, else their default location beside the source tree.
fs::path eurocDir() {
  const char* env = std::getenv("IMGIV_DATA");
  return fs::path(env ? std::string(env) : std::string(IMGIV_SOURCE_DIR) + "/../shared/data") /
         "vision/euroc-v1_01-micro";
}

using imgiv::testing::median;

}  // namespace

TEST(TrackerEuroc, TracksStablyOnTheStandingMav) {
  const fs::path dir = eurocDir();
  if (!fs::exists(dir / "cam0/data.csv")) GTEST_SKIP() << "EuRoC excerpt not found at " << dir;
  cv::setNumThreads(1);
  std::shared_ptr<const CameraModel> cam = loadDatasetCamera(dir.string());
  const std::vector<ImageEntry> images = readEurocImageList((dir / "cam0").string());
  ASSERT_EQ(images.size(), 95u);

  FeatureTracker tracker(cam);
  const fs::path csv = fs::temp_directory_path() / "imgiv_test_euroc_features.csv";
  FeaturesCsvWriter writer(csv.string());
  const SequenceSummary s = trackImageSequence(images, tracker, [&](const FrameResult& r) {
    for (const TrackedFeature& f : r.features) writer.write({r.t_ns, f.id, f.uv.x(), f.uv.y()});
  });
  writer.close();
  EXPECT_EQ(s.skipped, 0);

  // Statistics from the file, not from the tracker's own counters.
  const std::vector<FeatureObservation> rows = readFeaturesCsv(csv.string());
  std::map<std::int64_t, int> per_frame;
  std::map<std::uint64_t, std::vector<const FeatureObservation*>> tracks;
  for (const FeatureObservation& o : rows) {
    ++per_frame[o.t_ns];
    tracks[o.feature_id].push_back(&o);
  }
  ASSERT_EQ(per_frame.size(), 95u);
  const double mean_per_frame = static_cast<double>(rows.size()) / 95.0;
  std::vector<double> lengths, drift;
  for (const auto& [id, obs] : tracks) {
    lengths.push_back(static_cast<double>(obs.size()));
    if (obs.size() >= 2)
      drift.push_back(std::hypot(obs.back()->u - obs.front()->u, obs.back()->v - obs.front()->v));
  }
  const double median_length = median(lengths);
  const double median_drift = median(drift);
  std::vector<double> t = s.frame_time_ms;
  std::sort(t.begin(), t.end());
  std::cout << "EuRoC excerpt: " << mean_per_frame << " features/frame, " << tracks.size()
            << " tracks, median track length " << median_length << " frames, median first-last "
            << "displacement " << median_drift << " px (tracks of 2+ frames), frame time median "
            << median(t) << " ms, max " << t.back() << " ms\n";
  EXPECT_GE(mean_per_frame, 100.0);
  EXPECT_LE(mean_per_frame, 150.0);
  EXPECT_GE(median_length, 10.0);
  EXPECT_LE(median_drift, 3.0);

  // Ids are stable: within a frame unique, and a track's frames are consecutive.
  std::map<std::int64_t, size_t> frame_index;
  for (const auto& [t_ns, n] : per_frame) frame_index.emplace(t_ns, frame_index.size());
  for (const auto& [id, obs] : tracks) {
    for (size_t k = 1; k < obs.size(); ++k)
      ASSERT_EQ(frame_index[obs[k]->t_ns], frame_index[obs[k - 1]->t_ns] + 1) << "track " << id;
  }
  fs::remove(csv);

  // The in-memory front end of `imgiv run`: the same rows, and its statistics agree with the
  // ones computed here from the file.
  const TrackDatasetResult td = trackDatasetImages(dir.string());
  ASSERT_EQ(td.features.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(td.features[i].t_ns, rows[i].t_ns);
    ASSERT_EQ(td.features[i].feature_id, rows[i].feature_id);
    ASSERT_NEAR(td.features[i].u, rows[i].u, 1e-6);
    ASSERT_NEAR(td.features[i].v, rows[i].v, 1e-6);
  }
  EXPECT_TRUE(td.skipped.empty());
  EXPECT_EQ(td.stats.frames, 95);
  EXPECT_EQ(td.stats.tracks, static_cast<long>(tracks.size()));
  EXPECT_NEAR(td.stats.mean_features_per_frame, mean_per_frame, 1e-9);
  EXPECT_DOUBLE_EQ(td.stats.median_track_length, median_length);
  EXPECT_GT(td.stats.time_ms_p99, 0.0);
  EXPECT_GE(td.stats.time_ms_p99, td.stats.time_ms_median);

  // The one-call front end gives the same rows (the tracker is deterministic).
  SequenceSummary s2;
  const std::vector<FeatureObservation> again = trackDataset(dir.string(), TrackerOptions{}, &s2);
  ASSERT_EQ(again.size(), rows.size());
  for (size_t i = 0; i < rows.size(); i += 97) {
    EXPECT_EQ(again[i].feature_id, rows[i].feature_id);
    EXPECT_NEAR(again[i].u, rows[i].u, 1e-6);
  }
}
