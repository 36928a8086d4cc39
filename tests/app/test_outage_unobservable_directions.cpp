// The unobservable directions of the window in a GNSS outage, with the landmarks anchored in a
// leaving keyframe marginalized into the prior (CameraOptions::landmark_exit, the default): 60 s
// simulated sports field with camera, seed 1, every GNSS measurement dropped at 30-50 s.
//
// Visual-inertial odometry cannot see a translation of the whole window nor a rotation of it
// about gravity (Huang et al., "Observability-based rules for designing consistent EKF SLAM
// estimators"; the four directions FEJ keeps unobservable). At every estimate the window
// reaches in the outage, once its GNSS rows have left it, the IMU and vision factors,
// linearized there, must have these four directions in their nullspace, so that the vertical
// (and horizontal) position and the heading are held by the prior alone: no information along
// them is created by relinearizing the factors that share the prior's variables. The
// directions are written in closed form from the estimate (a change of the window by δt, δψ):
//   δp_k = δt + δψ e_z × p_k,   δθ_k = δψ R_kᵀ e_z (right perturbation),   δv_k = δψ e_z × v_k,
// biases, clocks and landmarks (inverse depth in the anchor camera) unchanged. A rotation about
// a horizontal axis, which gravity makes observable, is the control: its information is large.
// The prior's own hold on the heading (|R v|², v the yaw direction) is the same, within 5 %,
// whether v is taken at the estimate or at the prior's linearization point (0.2 % on this run):
// the first-estimate mismatch of VINS does not reach the heading here.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "imgiv/app/dataset_runner.h"
#include "imgiv/core/linear_prior_factor.h"
#include "imgiv/core/rot3.h"
#include "../estimator/sim_dataset.h"

namespace imgiv::app {
namespace {

constexpr double kBlindOutageStart = 30.0, kBlindOutageEnd = 50.0;
// The window (10 keyframes at about 2 a second) holds GNSS rows up to ~5 s into the outage.
constexpr double kFirstChecked = kBlindOutageStart + 8.0;

// A change of the whole window: a translation and a rotation by angle about axis_w (through the
// world origin), as the increments of each variable (right-perturbed rotations).
struct WindowMotion {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_w = Eigen::Vector3d::Zero();  // rotation vector of unit angle, or zero

  Eigen::VectorXd increment(Key key, const Values& values) const {
    const char c = symbolChr(key);
    if (c == 'p') return translation + axis_w.cross(values.at<Eigen::Vector3d>(key));
    if (c == 'v') return axis_w.cross(values.at<Eigen::Vector3d>(key));
    if (c == 'q') return values.at<Rot3>(key).matrix().transpose() * axis_w;
    return Eigen::VectorXd::Zero(values.dim(key));
  }
};

// Over the IMU and vision factors of a window: Σ |A v|² (the information along the motion v) and
// Σ |A|²_F |v|² (its scale for a direction of the same length taken at random in the factors'
// row spaces).
struct Information {
  double along = 0.0, scale = 0.0;
  double relative() const { return std::sqrt(along / scale); }
};

Information informationAlong(const FactorGraph& graph, const Values& values, const WindowMotion& motion) {
  Information info;
  for (const auto& f : graph.slots()) {
    if (!f || (f->block() != SensorBlock::kImu && f->block() != SensorBlock::kVision)) continue;
    LinearizedFactor lin;
    if (!f->linearize(values, lin)) continue;
    Eigen::VectorXd Av = Eigen::VectorXd::Zero(f->dim());
    double v2 = 0.0, a2 = 0.0;
    for (std::size_t i = 0; i < f->keys().size(); ++i) {
      const Eigen::VectorXd v = motion.increment(f->keys()[i], values);
      Av += lin.A[i] * v;
      v2 += v.squaredNorm();
      a2 += lin.A[i].squaredNorm();
    }
    info.along += Av.squaredNorm();
    info.scale += a2 * v2;
  }
  return info;
}

// |R v|² of the window's marginalization prior along motion, v taken at `at` (the estimate, or
// the prior's own linearization point): how much of the motion the prior alone holds.
double priorInformationAlong(const FactorGraph& graph, const Values& at, const WindowMotion& motion) {
  for (const auto& f : graph.slots()) {
    const auto* prior = dynamic_cast<const LinearPriorFactor*>(f.get());
    if (!prior) continue;
    Eigen::VectorXd v(prior->R().cols());
    int offset = 0;
    for (Key k : prior->keys()) {
      const Values& point = at.exists(k) ? at : prior->linearizationPoints();
      v.segment(offset, point.dim(k)) = motion.increment(k, point);
      offset += point.dim(k);
    }
    return (prior->R() * v).squaredNorm();
  }
  return NAN;
}

// The keys of the window's factors that are neither IMU, vision nor the prior and touch a pose
// or a velocity (GNSS rows): the nullspace is checked only once there are none.
bool gnssTouchesTheStates(const FactorGraph& graph) {
  for (const auto& f : graph.slots()) {
    if (!f || f->block() == SensorBlock::kImu || f->block() == SensorBlock::kVision) continue;
    if (dynamic_cast<const LinearPriorFactor*>(f.get())) continue;
    for (Key k : f->keys())
      if (symbolChr(k) == 'p' || symbolChr(k) == 'q' || symbolChr(k) == 'v') return true;
  }
  return false;
}

TEST(OutageUnobservableDirections, ImuAndVisionAreBlindToTranslationAndYawAtEveryEstimate) {
  RunOptions ro;
  ro.dataset = estimator::testing::simulatedDataset(60.0, true, "none", "_vision_outage");
  ro.estimator.time_budget_s = 1e3;
  ro.estimator.camera.landmark_exit = imgiv::estimator::LandmarkExit::kMarginalize;
  ro.outage_start_s = kBlindOutageStart;
  ro.outage_end_s = kBlindOutageEnd;
  double t_first = NAN;
  ro.imu_filter = [&](factors::ImuSample& s) {
    if (std::isnan(t_first)) t_first = s.t_s;  // the dataset's start, from which the outage counts
    return true;
  };
  const std::map<std::string, WindowMotion> motions{
      {"east", {Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero()}},
      {"north", {Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero()}},
      {"up", {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()}},
      {"yaw", {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}},
      {"roll (control)", {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()}}};
  std::map<std::string, double> worst, least;
  int windows = 0;
  double prior_yaw_change = 0.0;  // the largest relative change of the prior's yaw information
  ro.on_window = [&](const estimator::Estimator& est, const estimator::EpochResult& r) {
    const double t = r.t_s - t_first;
    if (!r.keyframe || !est.initialized() || t < kFirstChecked || t >= kBlindOutageEnd) return;
    if (gnssTouchesTheStates(est.graph())) return;
    ++windows;
    for (const auto& [name, motion] : motions) {
      const double relative = informationAlong(est.graph(), est.values(), motion).relative();
      worst[name] = std::max(worst.count(name) ? worst[name] : 0.0, relative);
      least[name] = std::min(least.count(name) ? least[name] : INFINITY, relative);
    }
    const WindowMotion& yaw = motions.at("yaw");
    const double at_estimate = priorInformationAlong(est.graph(), est.values(), yaw);
    const double at_linearization = priorInformationAlong(est.graph(), Values(), yaw);
    prior_yaw_change = std::max(prior_yaw_change, std::abs(at_estimate / at_linearization - 1.0));
  };
  const RunSummary s = runDataset(ro);
  EXPECT_EQ(s.failed, 0);
  for (const auto& [name, w] : worst)
    std::cout << name << ": relative information " << least[name] << " to " << w << " over " << windows << " windows\n";
  std::cout << "prior's information along yaw, at the estimate against at its linearization point: changed by "
            << prior_yaw_change * 100.0 << " % at most\n";
  ASSERT_GT(windows, 15);  // 12 s at two keyframes a second at least
  for (const char* name : {"east", "north", "up", "yaw"}) EXPECT_LT(worst[name], 1e-7) << name;
  EXPECT_GT(least["roll (control)"], 1e-3);
  EXPECT_LT(prior_yaw_change, 0.05);
}

}  // namespace
}  // namespace imgiv::app
