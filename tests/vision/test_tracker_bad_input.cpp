// Bad input: an empty image, a wrong resolution, an unsupported pixel type, a featureless
// frame, a timestamp that goes back, a missing and an unreadable file. Each is a reported skip
// and the tracker goes on from the last good frame with the same ids.
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "imgiv/vision/feature_tracker.h"
#include "imgiv/vision/image_sequence.h"
#include "imgiv/vision/track_dataset.h"
#include "imgiv/vision/pinhole_radtan_camera.h"
#include "synthetic_scene.h"

namespace fs = std::filesystem;
using namespace imgiv::vision;
using imgiv::vision::testing::SyntheticScene;

namespace {

std::shared_ptr<PinholeRadTanCamera> eurocCamera() {
  return std::make_shared<PinholeRadTanCamera>(752, 480, 458.654, 457.296, 367.215, 248.375,
                                               -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05);
}

std::set<std::uint64_t> ids(const FrameResult& r) {
  std::set<std::uint64_t> s;
  for (const auto& f : r.features) s.insert(f.id);
  return s;
}

size_t common(const std::set<std::uint64_t>& a, const std::set<std::uint64_t>& b) {
  size_t n = 0;
  for (auto id : a) n += b.count(id);
  return n;
}

}  // namespace

TEST(TrackerBadInput, EachBadFrameIsAReportedSkipAndTrackingGoesOn) {
  const SyntheticScene scene;
  cv::RNG rng(3);
  FeatureTracker tracker(eurocCamera());
  std::vector<cv::Mat> good;
  for (int k = 0; k < 4; ++k) {
    const auto pose = imgiv::vision::testing::smoothPath(k, 60);
    good.push_back(scene.render(pose.R_wc, pose.p_wc, 2.0, rng));
  }
  const FrameResult f0 = tracker.track(0, good[0]);
  const FrameResult f1 = tracker.track(50, good[1]);
  ASSERT_FALSE(f1.skipped);
  ASSERT_GT(f1.features.size(), 100u);

  struct Bad {
    cv::Mat image;
    std::int64_t t_ns;
    const char* reason;
  };
  cv::Mat bgr;
  cv::cvtColor(good[2], bgr, cv::COLOR_GRAY2BGR);
  const std::vector<Bad> bad = {
      {cv::Mat(), 100, "empty"},
      {cv::Mat(240, 376, CV_8UC1, cv::Scalar(9)), 110, "resolution"},
      {cv::Mat(480, 752, CV_16UC1, cv::Scalar(9)), 120, "pixel type"},
      {cv::Mat(480, 752, CV_8UC1, cv::Scalar(0)), 130, "featureless"},
      {good[2], 40, "timestamp"},
  };
  for (const Bad& b : bad) {
    const FrameResult r = tracker.track(b.t_ns, b.image);
    EXPECT_TRUE(r.skipped) << b.reason;
    EXPECT_NE(r.skip_reason.find(b.reason), std::string::npos) << r.skip_reason;
    EXPECT_TRUE(r.features.empty());
  }
  // The state is the one of frame 1: frame 2 (as BGR) tracks from it with the same ids.
  EXPECT_EQ(tracker.features().size(), f1.features.size());
  const FrameResult f2 = tracker.track(200, bgr);
  ASSERT_FALSE(f2.skipped) << f2.skip_reason;
  EXPECT_GE(common(ids(f1), ids(f2)), 0.9 * f1.features.size());
  EXPECT_GT(f2.stats.tracked, 0.9 * f1.features.size());
  (void)f0;
}

TEST(TrackerBadInput, MissingAndUnreadableFilesInASequence) {
  const SyntheticScene scene;
  cv::RNG rng(4);
  const fs::path dir = fs::temp_directory_path() / "imgiv_vision_bad_sequence";
  fs::remove_all(dir);
  fs::create_directories(dir / "cam0/data");
  std::ofstream list(dir / "cam0/data.csv");
  list << "#timestamp [ns],filename\n";
  for (int k = 0; k < 6; ++k) {
    const std::string name = std::to_string(1000 + k) + ".png";
    list << 1000 + k << "," << name << "\n";
    if (k == 2) continue;  // missing
    if (k == 3) {          // not a PNG
      std::ofstream(dir / "cam0/data" / name) << "this is not an image";
      continue;
    }
    const auto pose = imgiv::vision::testing::smoothPath(k, 60);
    cv::imwrite((dir / "cam0/data" / name).string(), scene.render(pose.R_wc, pose.p_wc, 2.0, rng));
  }
  list.close();
  const std::vector<ImageEntry> images = readEurocImageList((dir / "cam0").string());
  ASSERT_EQ(images.size(), 6u);
  FeatureTracker tracker(eurocCamera());
  std::vector<FrameResult> results;
  const SequenceSummary s =
      trackImageSequence(images, tracker, [&](const FrameResult& r) { results.push_back(r); });
  EXPECT_EQ(s.frames, 6);
  EXPECT_EQ(s.skipped, 2);
  ASSERT_EQ(s.skip_messages.size(), 2u);
  EXPECT_NE(s.skip_messages[0].find("missing"), std::string::npos) << s.skip_messages[0];
  EXPECT_NE(s.skip_messages[1].find("unreadable"), std::string::npos) << s.skip_messages[1];
  ASSERT_EQ(results.size(), 6u);
  EXPECT_TRUE(results[2].skipped && results[3].skipped);
  // Frame 4 tracks from frame 1 across the gap, keeping most ids.
  EXPECT_GE(common(ids(results[1]), ids(results[4])), 0.8 * results[1].features.size());

  // The in-memory front end of `imgiv run` on the same folder (camera from config.yaml):
  // the same rows as the frames above, the two skips listed with their times.
  std::ofstream(dir / "config.yaml") << "cam0:\n  model: pinhole-radtan\n  width: 752\n  height: 480\n"
                                        "  intrinsics: [458.654, 457.296, 367.215, 248.375]\n"
                                        "  distortion: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n";
  const TrackDatasetResult td = trackDatasetImages(dir.string());
  ASSERT_EQ(td.skipped.size(), 2u);
  EXPECT_EQ(td.skipped[0].t_ns, 1002);
  EXPECT_EQ(td.skipped[1].t_ns, 1003);
  EXPECT_NE(td.skipped[0].reason.find("missing"), std::string::npos) << td.skipped[0].reason;
  EXPECT_EQ(td.stats.frames, 6);
  EXPECT_EQ(td.stats.tracked_frames, 4);
  size_t n = 0;
  for (const FrameResult& r : results) {
    for (const TrackedFeature& f : r.features) {
      ASSERT_LT(n, td.features.size());
      EXPECT_EQ(td.features[n].t_ns, r.t_ns);
      EXPECT_EQ(td.features[n].feature_id, f.id);
      EXPECT_DOUBLE_EQ(td.features[n].u, f.uv.x());
      EXPECT_DOUBLE_EQ(td.features[n].v, f.uv.y());
      ++n;
    }
  }
  EXPECT_EQ(n, td.features.size());
  fs::remove_all(dir);
}
