// A landmark that ends up behind a camera of the window (a tracker mismatch: the track goes on
// after its point has been passed). Its factor at that keyframe cannot be evaluated. Two things
// keep the window solving: LM prices a trial without the factors that could not be evaluated at
// the linearization point, and the estimator drops a landmark with such a factor before each
// solve (Estimator::dropInvalidLandmarks). Without them every LM trial costs ∞, λ grows to 1e10
// and the window stays at its IMU predictions for the ~5 s the factor lives (on the 1500 s
// vision+imu run, a 2.4 m/s velocity error and a 9.75 m horizontal error while every test
// passes).
//
// Here one extra track is fed through the runner's feature tap on a fault-free simulated
// sports field: the true unit-plane projection of a point 0.5 m right of and ahead of the
// camera while it is in front, then, once the camera has passed it, a fixed in-image bearing.
// Checked against the truth, not against an earlier run: the estimator removes that landmark
// (Estimator::landmarksDropped), no epoch fails, every keyframe solve converges (the pending
// Gauss-Newton step of the integrity report under 1 cm) and the horizontal error after the
// mismatch stays below 1.5 m (0.47 m on this run).
// Without both, this test fails: no landmark dropped and 6 keyframes stopped unconverged (here
// the stall is short and the error stays at 0.47 m; on the 1500 s run it lasts ~30 s and the
// window drifts by metres).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "imgiv/app/dataset_runner.h"
#include "imgiv/sim/simulator.h"

namespace imgiv::app {
namespace {

struct CameraPose {
  Eigen::Matrix3d R_wc;
  Eigen::Vector3d p_wc;
};

CameraPose cameraPose(const sim::SimulationResult& sim, double t_from_start) {
  const sim::TrajectoryState s = sim.trajectory->evaluate(t_from_start);
  // The body frame of the dataset is the IMU frame (docs/dataset-format.md): p_imu = R p_c + t.
  const vision::CameraModel& cam = *sim.rig.camera;
  return {s.R_wb * cam.R_imu_cam(), s.p_w + s.R_wb * cam.t_imu_cam()};
}

TEST(EstimatorLandmarkBehindCamera, IsDroppedAndTheWindowKeepsConverging) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("imgiv_estimator_behind_" + std::to_string(::getpid()));
  sim::SimulationOptions o;
  o.duration_s = 45.0;
  o.seed = 1;
  const sim::SimulationResult sim = sim::runSimulation(o);
  sim::writeDataset(sim, dir.string());
  const double t0 = static_cast<double>(sim.t0_ns) * 1e-9;

  // The point: at t_anchor (the window has been running for ~15 s), 0.5 m right, 0.2 m down
  // and half of the next 3 s of forward camera motion ahead.
  const double t_anchor = 28.0;
  const CameraPose a = cameraPose(sim, t_anchor);
  const Eigen::Vector3d ahead = a.R_wc.transpose() * (cameraPose(sim, t_anchor + 3.0).p_wc - a.p_wc);
  ASSERT_GT(ahead.z(), 1.5) << "the camera must move forward for the point to be passed";
  const Eigen::Vector3d X_w = a.p_wc + a.R_wc * Eigen::Vector3d(0.5, 0.2, 0.5 * ahead.z());
  const std::int64_t id = std::numeric_limits<std::int32_t>::max();  // not one of the simulator's ids

  int in_front = 0, behind = 0;
  double t_first_behind = std::numeric_limits<double>::infinity();
  RunOptions ro;
  ro.dataset = dir.string();
  ro.estimator.time_budget_s = 1e3;  // accuracy, not speed: a sanitizer build is ~10x slower
  ro.estimator.integrity.enabled = true;
  ro.features_filter = [&](double& t, std::vector<estimator::FeatureObservation>& features) {
    const double ts = t - t0;
    if (ts < t_anchor || ts > t_anchor + 5.0) return true;
    const CameraPose c = cameraPose(sim, ts);
    const Eigen::Vector3d X_c = c.R_wc.transpose() * (X_w - c.p_wc);
    estimator::FeatureObservation f;
    f.id = id;
    if (X_c.z() > 0.3 && (X_c.head<2>() / X_c.z()).cwiseAbs().maxCoeff() < 0.6) {
      f.point = X_c.head<2>() / X_c.z();
      ++in_front;
    } else if (X_c.z() < -0.3) {
      f.point = Eigen::Vector2d(0.1, 0.05);  // the mismatch: a bearing in the image
      ++behind;
      t_first_behind = std::min(t_first_behind, ts);
    } else {
      return true;  // passing the camera, out of the image: not tracked
    }
    features.push_back(f);
    std::sort(features.begin(), features.end(), [](const auto& x, const auto& y) { return x.id < y.id; });
    return true;
  };
  double h_max_after = 0.0;
  int keyframes_after = 0, unconverged = 0;
  ro.on_epoch = [&](const estimator::EpochResult& r, const Eigen::Vector3d* truth_enu) {
    if (!r.keyframe || !truth_enu || r.t_s - t0 < t_first_behind) return;
    ++keyframes_after;
    h_max_after = std::max(h_max_after, (r.position_enu - *truth_enu).head<2>().norm());
    if (r.integrity.pending_step_h_m > 0.01) ++unconverged;
  };
  const RunSummary s = runDataset(ro);
  std::cout << toJson(s) << "extra track: " << in_front << " frames in front, " << behind
            << " behind from " << t_first_behind << " s; max HPE after it " << h_max_after << " m over "
            << keyframes_after << " keyframes\n";
  ASSERT_GT(in_front, 10) << "the point must be tracked (and triangulated) before it is passed";
  ASSERT_GT(behind, 10);
  ASSERT_TRUE(s.has_truth);
  EXPECT_GE(s.landmarks_dropped, 1);
  EXPECT_EQ(s.failed, 0);
  EXPECT_GT(keyframes_after, 20);
  EXPECT_EQ(unconverged, 0);
  EXPECT_EQ(s.integrity.unconverged_epochs, 0);
  EXPECT_LT(h_max_after, 1.5);
  EXPECT_EQ(s.integrity.misleading, 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imgiv::app
