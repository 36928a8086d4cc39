// The window's heading through a GNSS outage (60 s simulated sports field with camera, seed 1,
// every GNSS measurement dropped at 30-50 s by RunOptions::outage_*, as `imgiv run
// --gnss-outage` does), with the landmarks anchored in a leaving keyframe marginalized into the
// prior (CameraOptions::landmark_exit, the default).
//
// In an outage the window's factors (IMU, vision) are blind to a rotation of the whole window
// about the vertical: its heading is held by the prior alone, through the heading at the
// outage's start and the gyro bias about the vertical since then. When the vision information
// of the leaving keyframe is dropped (re-anchoring), the prior never keeps vision's hold on that
// bias (σ ≈ 4e-4 rad/s, the window's 5 s of vision), and each solve re-estimates it from the
// window it sees and turns the whole window with it: the oldest keyframe's heading and the
// bias change together (correlation −0.96 on the 300 s sports field), by up to 5° in one
// solve. Checked here against the truth and the gyro's own numbers:
//  * the heading of the oldest keyframe a solve shares with the last one moves by less than
//    0.25° in every outage solve: a rotation of the window costs the prior alone, and what a
//    solve adds (one keyframe of IMU and vision) carries no heading of its own; 0.25° is 5
//    times the largest move of a solve with GNSS on the 300 s sports field (0.05° with the
//    landmarks marginalized, 0.26° re-anchored), and the re-anchoring path reaches 1.9° here;
//  * the horizontal error (against the truth) changes by less than 0.3 m between consecutive
//    outage keyframes (0.11 m marginalized, 0.54 m re-anchored).
// The error at the outage's end is left to the 300 s runs of docs/vision.md: over 20 s on one
// seed it is within the error at the outage's start.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "imgiv/app/dataset_runner.h"
#include "imgiv/core/rot3.h"
#include "../estimator/sim_dataset.h"

namespace imgiv::app {
namespace {

constexpr double kHeadingOutageStart = 30.0, kHeadingOutageEnd = 50.0;

// The rotation about the world vertical from a to b [rad].
double headingChange(const Rot3& a, const Rot3& b) { return Rot3::Log(b * a.inverse()).z(); }

// The largest change, over the solves of keyframes at [from, to) GPS seconds, of the heading of
// the oldest keyframe the window shares with the last keyframe's.
struct HeadingWatch {
  double from, to;
  Values last;
  double max_change = 0.0;
  int solves = 0;
  void operator()(const estimator::Estimator& est, const estimator::EpochResult& r) {
    if (!r.keyframe || !est.initialized()) return;
    const Values& now = est.values();
    if (r.t_s >= from && r.t_s < to) {
      for (Key k : now.keys()) {
        if (symbolChr(k) != 'q' || !last.exists(k)) continue;
        max_change = std::max(max_change, std::abs(headingChange(last.at<Rot3>(k), now.at<Rot3>(k))));
        ++solves;
        break;
      }
    }
    last = now;
  }
};

struct OutageRun {
  double max_heading_change_deg = 0.0, max_error_jump_m = 0.0, end_error_m = 0.0, distance_m = 0.0;
  Eigen::Vector2d start_error = Eigen::Vector2d::Constant(NAN), end_error = Eigen::Vector2d::Constant(NAN);
  int solves = 0;
};

OutageRun runOutage(estimator::LandmarkExit landmark_exit) {
  const std::string data = estimator::testing::simulatedDataset(60.0, true, "none", "_vision_outage");
  RunOptions ro;
  ro.dataset = data;
  ro.estimator.time_budget_s = 1e3;  // accuracy, not speed: a sanitizer build is ~10x slower
  ro.estimator.camera.landmark_exit = landmark_exit;
  ro.outage_start_s = kHeadingOutageStart;
  ro.outage_end_s = kHeadingOutageEnd;
  double t_first = NAN;
  {
    // The first IMU sample's time: the dataset's start, from which the outage counts.
    ro.imu_filter = [&](factors::ImuSample& s) {
      if (std::isnan(t_first)) t_first = s.t_s;
      return true;
    };
  }
  HeadingWatch watch{0.0, 0.0, {}, 0.0, 0};
  ro.on_window = [&](const estimator::Estimator& est, const estimator::EpochResult& r) {
    watch.from = t_first + kHeadingOutageStart;
    watch.to = t_first + kHeadingOutageEnd;
    watch(est, r);
  };
  OutageRun out;
  std::optional<Eigen::Vector2d> last_error, last_truth;
  ro.on_epoch = [&](const estimator::EpochResult& r, const Eigen::Vector3d* truth) {
    const double t = r.t_s - t_first;
    if (!truth || t < kHeadingOutageStart || t >= kHeadingOutageEnd) return;
    const Eigen::Vector2d error = (r.position_enu - *truth).head<2>();
    if (!last_truth) out.start_error = error;
    if (last_truth) out.distance_m += (truth->head<2>() - *last_truth).norm();
    last_truth = truth->head<2>();
    out.end_error = error;
    out.end_error_m = error.norm();
    if (!r.keyframe) return;
    if (last_error) out.max_error_jump_m = std::max(out.max_error_jump_m, (error - *last_error).norm());
    last_error = error;
  };
  const RunSummary s = runDataset(ro);
  EXPECT_EQ(s.failed, 0);
  out.max_heading_change_deg = watch.max_change * 180.0 / M_PI;
  out.solves = watch.solves;
  return out;
}

TEST(VisionOutageHeading, MarginalizedLandmarksHoldTheWindowsHeading) {
  const OutageRun o = runOutage(estimator::LandmarkExit::kMarginalize);
  std::cout << "outage: " << o.solves << " solves, heading change max " << o.max_heading_change_deg
            << " deg, error jump max " << o.max_error_jump_m << " m, end error " << o.end_error_m << " m of "
            << o.distance_m << " m walked, error growth " << (o.end_error - o.start_error).norm() << " m\n";
  ASSERT_GT(o.solves, 30);  // 20 s at two keyframes a second at least
  ASSERT_GT(o.distance_m, 15.0);
  EXPECT_LT(o.max_heading_change_deg, 0.25);
  EXPECT_LT(o.max_error_jump_m, 0.3);
}

}  // namespace
}  // namespace imgiv::app
