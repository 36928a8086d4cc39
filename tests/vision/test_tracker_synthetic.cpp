// The tracker on a synthetic textured scene with known geometry (synthetic_scene.h): each
// track's scene point is fixed by back-projecting its first pixel; every later position is
// compared with that point's true projection (cv::projectPoints). Also the gyro-aided
// prediction under fast rotation, with a non-trivial camera-IMU extrinsic.
#include <algorithm>
#include <iostream>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "imgiv/vision/feature_tracker.h"
#include "imgiv/vision/pinhole_radtan_camera.h"
#include "synthetic_scene.h"
#include "median.h"

using namespace imgiv::vision;
using imgiv::vision::testing::CameraPose;
using imgiv::vision::testing::SyntheticScene;

namespace {

std::shared_ptr<PinholeRadTanCamera> eurocCamera() {
  return std::make_shared<PinholeRadTanCamera>(752, 480, 458.654, 457.296, 367.215, 248.375,
                                               -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05);
}

using imgiv::testing::median;

struct Accuracy {
  std::vector<double> errors;  // px, observations after a track's first
  std::vector<double> lengths;  // frames per track
  double features_per_frame = 0;
  double survival = 0;  // mean fraction of the previous frame's features tracked into the next
};

// Tracks the rendered poses and scores each observation against the truth.
Accuracy trackAndScore(const SyntheticScene& scene, const std::vector<CameraPose>& poses,
                       FeatureTracker& tracker, bool gyro) {
  cv::RNG rng(5);
  struct First {
    Eigen::Vector3d p_w;
    bool valid;
  };
  std::map<std::uint64_t, First> first;
  std::map<std::uint64_t, int> length;
  Accuracy acc;
  double survival_sum = 0;
  int survival_n = 0;
  size_t prev_count = 0;
  const Eigen::Matrix3d& R_ic = tracker.camera().R_imu_cam();
  for (size_t k = 0; k < poses.size(); ++k) {
    const CameraPose& pose = poses[k];
    const cv::Mat img = scene.render(pose.R_wc, pose.p_wc, 2.0, rng);
    std::optional<Eigen::Matrix3d> R_i;
    if (gyro && k > 0) {
      const Eigen::Matrix3d R_cprev_ccur = poses[k - 1].R_wc.transpose() * pose.R_wc;
      R_i = R_ic * R_cprev_ccur * R_ic.transpose();  // the IMU's rotation, as a gyro gives it
    }
    const FrameResult r = tracker.track(static_cast<std::int64_t>(k) * 50'000'000, img, R_i);
    EXPECT_FALSE(r.skipped) << r.skip_reason;
    if (k > 0 && prev_count > 0) {
      survival_sum += static_cast<double>(r.stats.tracked) / static_cast<double>(prev_count);
      ++survival_n;
    }
    prev_count = r.features.size();
    acc.features_per_frame += static_cast<double>(r.features.size());
    for (const TrackedFeature& f : r.features) {
      ++length[f.id];
      auto it = first.find(f.id);
      if (it == first.end()) {
        First fi;
        fi.valid = scene.backProject(f.uv, pose.R_wc, pose.p_wc, &fi.p_w);
        first.emplace(f.id, fi);
        continue;
      }
      Eigen::Vector2d uv_true;
      if (!it->second.valid || !scene.project(it->second.p_w, pose.R_wc, pose.p_wc, &uv_true)) continue;
      acc.errors.push_back((f.uv - uv_true).norm());
    }
  }
  for (const auto& [id, n] : length) acc.lengths.push_back(n);
  acc.features_per_frame /= static_cast<double>(poses.size());
  acc.survival = survival_n ? survival_sum / survival_n : 0.0;
  return acc;
}

double outlierRate(const std::vector<double>& errors, double threshold_px) {
  const auto n = std::count_if(errors.begin(), errors.end(), [&](double e) { return e > threshold_px; });
  return errors.empty() ? 1.0 : static_cast<double>(n) / static_cast<double>(errors.size());
}

}  // namespace

TEST(TrackerSynthetic, TrackedPositionsFollowTheTrueProjections) {
  cv::setNumThreads(1);
  const SyntheticScene scene;
  std::vector<CameraPose> poses;
  for (int k = 0; k < 60; ++k) poses.push_back(imgiv::vision::testing::smoothPath(k, 60));
  FeatureTracker tracker(eurocCamera());
  const Accuracy acc = trackAndScore(scene, poses, tracker, false);
  const double med = median(acc.errors), out = outlierRate(acc.errors, 2.0);
  std::cout << "synthetic scene: " << acc.features_per_frame << " features/frame, "
            << acc.errors.size() << " scored observations, median error " << med
            << " px, outliers (> 2 px) " << 100 * out << " %, median track length "
            << median(acc.lengths) << " frames, survival " << acc.survival << "\n";
  ASSERT_GT(acc.errors.size(), 3000u);
  EXPECT_GE(acc.features_per_frame, 100.0);
  EXPECT_LE(med, 0.5);
  EXPECT_LE(out, 0.02);
  EXPECT_GE(median(acc.lengths), 5.0);  // reported; tracks leave the view on this path
}

TEST(TrackerSynthetic, GyroAidedPredictionKeepsTracksUnderFastRotation) {
  cv::setNumThreads(1);
  const SyntheticScene scene;
  // Pure rotation about the camera's y axis, 0.1 rad (~45 px) per frame, and a little roll.
  std::vector<CameraPose> poses;
  for (int k = 0; k < 12; ++k) {
    const double yaw = -0.5 + 0.1 * k;
    poses.push_back({(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitZ())).toRotationMatrix(),
                     Eigen::Vector3d(0, 0, 0.5)});
  }
  auto cam = eurocCamera();
  // EuRoC's camera-IMU rotation: the tracker must undo it.
  Eigen::Matrix3d R_ic;
  R_ic << 0.0148655429818, -0.999880929698, 0.00414029679422, 0.999557249008, 0.0149672133247,
      0.025715529948, -0.0257744366974, 0.00375618835797, 0.999660727178;
  cam->setExtrinsic(R_ic, Eigen::Vector3d(-0.02, -0.06, 0.01));
  FeatureTracker aided(cam), plain(cam);
  const Accuracy a = trackAndScore(scene, poses, aided, true);
  const Accuracy p = trackAndScore(scene, poses, plain, false);
  std::cout << "fast rotation: gyro-aided survival " << a.survival << ", median error "
            << median(a.errors) << " px; plain LK survival " << p.survival << ", median error "
            << median(p.errors) << " px\n";
  EXPECT_GE(a.survival, 0.85);
  EXPECT_GE(a.survival, p.survival);
  EXPECT_LE(median(a.errors), 0.5);
  EXPECT_LE(outlierRate(a.errors, 2.0), 0.02);
}
