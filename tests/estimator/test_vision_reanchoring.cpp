// Re-anchoring a landmark when its anchor keyframe leaves the window (VisionLandmarks::
// dropAnchoredIn): three keyframes see feature 7, two see feature 8, one sees feature 9.
// Keyframe 0 leaves. Feature 7's landmark must come back under a new key anchored in keyframe
// 1 with (x, y, λ) the present world point seen from camera 1 (computed here in closed form from
// the poses and the old value), and its remaining factors must have the residuals the old ones
// had at the same observations: the new anchor factor that of the old factor at keyframe 1, the
// factor at keyframe 2 its old one. Feature 8 keeps only the observation of its new anchor: its
// landmark leaves the window (the inverse depth would be unobserved) and waits for a later
// keyframe. Feature 9 has nothing left and is forgotten.
#include <algorithm>
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "imgiv/core/fixed_lag_smoother.h"
#include "imgiv/core/rot3.h"
#include "imgiv/estimator/vision_landmarks.h"
#include "imgiv/estimator/window_update.h"
#include "imgiv/factors/inverse_depth_factor.h"
#include "imgiv/factors/prior_factor.h"

using namespace imgiv;
using namespace imgiv::estimator;
using namespace imgiv::symbol_shorthand;

namespace {

struct Camera {
  Eigen::Matrix3d R_wc;
  Eigen::Vector3d p_wc;
};

const Eigen::Matrix3d kRbc = Rot3::Exp(Eigen::Vector3d(-1.5, 0.1, -1.4)).matrix();
const Eigen::Vector3d kTbc(0.05, -0.02, 0.1);

Camera camera(const Eigen::Matrix3d& R_wb, const Eigen::Vector3d& p_wb) {
  return {R_wb * kRbc, R_wb * kTbc + p_wb};
}

Eigen::Vector3d inCamera(const Camera& c, const Eigen::Vector3d& p_w) { return c.R_wc.transpose() * (p_w - c.p_wc); }

Eigen::Vector2d project(const Camera& c, const Eigen::Vector3d& p_w) {
  const Eigen::Vector3d p = inCamera(c, p_w);
  return p.head<2>() / p.z();
}

std::vector<Key> landmarkKeys(const Values& values) {
  std::vector<Key> keys;
  for (Key k : values.keys())
    if (symbolChr(k) == 'l') keys.push_back(k);
  return keys;
}

// The test rig's camera, re-anchoring its landmarks.
CameraOptions reanchoringCamera() {
  CameraOptions cam;
  cam.enabled = true;
  cam.T_imu_cam = Pose3(Rot3(kRbc), kTbc);
  cam.fx = cam.fy = 400.0;
  cam.landmark_exit = LandmarkExit::kReanchor;  // not the default
  return cam;
}

// The unwhitened residual of each factor on landmark l, by observing keyframe (the anchor
// factor at its anchor, given by the caller).
std::map<std::uint64_t, Eigen::Vector2d> residuals(const FixedLagSmoother& s, Key l, std::uint64_t anchor) {
  std::map<std::uint64_t, Eigen::Vector2d> r;
  for (const auto& f : s.graph().slots()) {
    if (!f || std::find(f->keys().begin(), f->keys().end(), l) == f->keys().end()) continue;
    Eigen::VectorXd e(2);
    EXPECT_TRUE(f->evaluateError(s.values(), e, nullptr));
    const bool is_anchor = dynamic_cast<const factors::InverseDepthAnchorFactor*>(f.get()) != nullptr;
    r[is_anchor ? anchor : symbolIndex(f->keys()[2])] = e;
  }
  return r;
}

// Keyframe k of a level rig at p_wb, its pose held by priors of σ sigma_p [m] and sigma_q
// [rad], its camera seeing feature 7 at `point`.
void addLevelKeyframe(FixedLagSmoother& smoother, FactorKeyframes& keyframe_of, VisionLandmarks& vision, int k,
                      const Eigen::Vector3d& p_wb, const Eigen::Vector3d& point, double sigma_p, double sigma_q) {
  const Eigen::Matrix3d R_wb = Eigen::Matrix3d::Identity();
  WindowUpdate update(smoother, keyframe_of);
  update.insert(P(k), p_wb, static_cast<double>(k));
  update.insert(Q(k), Rot3(R_wb), static_cast<double>(k));
  update.add(std::make_shared<factors::PriorFactor<Eigen::Vector3d>>(P(k), p_wb, NoiseModel::Isotropic(3, sigma_p)));
  update.add(std::make_shared<factors::PriorFactor<Rot3>>(Q(k), Rot3(R_wb), NoiseModel::Isotropic(3, sigma_q)));
  vision.addFrame(k, {{7, project(camera(R_wb, p_wb), point), Eigen::Matrix2d::Zero()}}, k - 1.0);
  vision.addKeyframe(static_cast<std::uint64_t>(k), k, update);
  update.apply(false);
}

}  // namespace

TEST(VisionReanchoring, KeepsTheWorldPointAndTheResiduals) {
  const CameraOptions cam = reanchoringCamera();
  VisionLandmarks vision(cam);

  FixedLagSmootherParams params;
  params.lag_keyframes = 10;
  FixedLagSmoother smoother(params);
  FactorKeyframes keyframe_of;

  std::vector<Eigen::Matrix3d> R_wb;
  std::vector<Eigen::Vector3d> p_wb;
  for (int k = 0; k < 3; ++k) {
    R_wb.push_back(Rot3::Exp(Eigen::Vector3d(0.02 * k, -0.01 * k, 0.1 * k)).matrix());
    p_wb.push_back(Eigen::Vector3d(1.5 * k, 0.3 * k, 0.05 * k));
  }
  const Camera c0 = camera(R_wb[0], p_wb[0]);
  const Eigen::Vector3d point7 = c0.R_wc * Eigen::Vector3d(0.2, -0.1, 1.0) * 15.0 + c0.p_wc;
  const Eigen::Vector3d point8 = c0.R_wc * Eigen::Vector3d(-0.3, 0.05, 1.0) * 10.0 + c0.p_wc;
  for (int k = 0; k < 3; ++k) {
    WindowUpdate update(smoother, keyframe_of);
    update.insert(P(k), p_wb[k], static_cast<double>(k));
    update.insert(Q(k), Rot3(R_wb[k]), static_cast<double>(k));
    update.add(std::make_shared<factors::PriorFactor<Eigen::Vector3d>>(P(k), p_wb[k], NoiseModel::Isotropic(3, 1.0)));
    update.add(std::make_shared<factors::PriorFactor<Rot3>>(Q(k), Rot3(R_wb[k]), NoiseModel::Isotropic(3, 0.1)));
    const Camera c = camera(R_wb[k], p_wb[k]);
    // Observations off the projections (a few pixels), so that the residuals are not zero.
    std::vector<FeatureObservation> frame;
    frame.push_back({7, project(c, point7) + Eigen::Vector2d(0.004 * k, -0.003 * k * k), Eigen::Matrix2d::Zero()});
    if (k < 2) frame.push_back({8, project(c, point8) + Eigen::Vector2d(-0.002 * k, 0.001), Eigen::Matrix2d::Zero()});
    if (k == 0) frame.push_back({9, Eigen::Vector2d(0.1, 0.1), Eigen::Matrix2d::Zero()});
    vision.addFrame(k, frame, k - 1.0);
    vision.addKeyframe(static_cast<std::uint64_t>(k), k, update);
    update.apply(false);
  }
  ASSERT_EQ(vision.inWindow(), 2);
  // Feature 7's landmark: the one with three factors.
  Key l_old = 0;
  for (Key l : landmarkKeys(smoother.values()))
    if (residuals(smoother, l, 0).size() == 3) l_old = l;
  ASSERT_NE(l_old, 0u);
  const Eigen::Vector3d old = smoother.values().at<Eigen::Vector3d>(l_old);
  const std::map<std::uint64_t, Eigen::Vector2d> r_old = residuals(smoother, l_old, 0);

  WindowUpdate update(smoother, keyframe_of);
  vision.dropAnchoredIn(0, update);
  update.apply(false);

  EXPECT_EQ(vision.inWindow(), 1);
  EXPECT_EQ(vision.reanchored(), 1);
  const std::vector<Key> keys = landmarkKeys(smoother.values());
  ASSERT_EQ(keys.size(), 1u);
  const Key l_new = keys[0];
  EXPECT_NE(l_new, l_old);
  const Eigen::Vector3d now = smoother.values().at<Eigen::Vector3d>(l_new);

  // Closed form: the old value's point in the world, then in camera 1.
  const Camera c1 = camera(R_wb[1], p_wb[1]);
  const Eigen::Vector3d p_w = c0.R_wc * (Eigen::Vector3d(old.x(), old.y(), 1.0) / old.z()) + c0.p_wc;
  const Eigen::Vector3d p_c1 = inCamera(c1, p_w);
  const Eigen::Vector3d expected(p_c1.x() / p_c1.z(), p_c1.y() / p_c1.z(), 1.0 / p_c1.z());
  EXPECT_LT((now - expected).norm(), 1e-9 * expected.norm()) << now.transpose() << " vs " << expected.transpose();
  const Eigen::Vector3d p_w_now = c1.R_wc * (Eigen::Vector3d(now.x(), now.y(), 1.0) / now.z()) + c1.p_wc;
  EXPECT_LT((p_w_now - p_w).norm(), 1e-9 * p_w.norm());

  const std::map<std::uint64_t, Eigen::Vector2d> r_new = residuals(smoother, l_new, 1);
  ASSERT_EQ(r_new.size(), 2u);
  for (std::uint64_t k : {1u, 2u}) {
    ASSERT_TRUE(r_new.count(k));
    EXPECT_GT(r_old.at(k).norm(), 1e-4);  // the check is not on zero residuals
    EXPECT_LT((r_new.at(k) - r_old.at(k)).norm(), 1e-9 * r_old.at(k).norm()) << "keyframe " << k;
  }
  // The factor at keyframe 2 is anchored in keyframe 1 now.
  for (const auto& f : smoother.graph().slots()) {
    if (f && dynamic_cast<const factors::InverseDepthFactor*>(f.get())) {
      EXPECT_EQ(f->keys()[0], P(1));
    }
  }
}

// A landmark whose remaining observations are all within min_parallax_rad of its new anchor's
// ray has an (almost) unobserved inverse depth there: it leaves the window instead of being
// re-anchored, and its track, anchored in keyframe 1 now, is triangulated again when a later
// keyframe sees it with enough parallax. Keyframes 1 and 2 are 5 cm apart (0.003 rad at 15 m),
// keyframe 3 is 2 m on; the point comes back at its true depth in camera 1 (exact observations).
TEST(VisionReanchoring, WaitsForParallaxBeforeTheLandmarkReturns) {
  const CameraOptions cam = reanchoringCamera();
  VisionLandmarks vision(cam);

  FixedLagSmootherParams params;
  params.lag_keyframes = 10;
  FixedLagSmoother smoother(params);
  FactorKeyframes keyframe_of;

  const std::vector<Eigen::Vector3d> p_wb{{0.0, 0.0, 0.0}, {1.5, 0.3, 0.0}, {1.55, 0.3, 0.0}, {3.5, 0.6, 0.0}};
  const Eigen::Matrix3d R_wb = Eigen::Matrix3d::Identity();
  const Camera c0 = camera(R_wb, p_wb[0]);
  const Eigen::Vector3d point = c0.R_wc * Eigen::Vector3d(0.2, -0.1, 1.0) * 15.0 + c0.p_wc;
  auto addKeyframe = [&](int k) { addLevelKeyframe(smoother, keyframe_of, vision, k, p_wb[k], point, 1.0, 0.1); };
  // The ray angle between cameras 1 and 2 at the point (closed form: the baseline subtends it).
  const Eigen::Vector3d r1 = point - camera(R_wb, p_wb[1]).p_wc, r2 = point - camera(R_wb, p_wb[2]).p_wc;
  ASSERT_LT(std::acos(r1.normalized().dot(r2.normalized())), cam.min_parallax_rad);

  for (int k = 0; k < 3; ++k) addKeyframe(k);
  ASSERT_EQ(vision.inWindow(), 1);
  {
    WindowUpdate update(smoother, keyframe_of);
    vision.dropAnchoredIn(0, update);
    update.apply(false);
  }
  EXPECT_EQ(vision.inWindow(), 0);
  EXPECT_EQ(vision.reanchored(), 0);
  EXPECT_TRUE(landmarkKeys(smoother.values()).empty());
  EXPECT_EQ(smoother.graph().size(), 6u);  // the poses' priors only

  addKeyframe(3);
  ASSERT_EQ(vision.inWindow(), 1);
  const std::vector<Key> keys = landmarkKeys(smoother.values());
  ASSERT_EQ(keys.size(), 1u);
  const Eigen::Vector3d p_c1 = inCamera(camera(R_wb, p_wb[1]), point);
  const Eigen::Vector3d expected(p_c1.x() / p_c1.z(), p_c1.y() / p_c1.z(), 1.0 / p_c1.z());
  EXPECT_LT((smoother.values().at<Eigen::Vector3d>(keys[0]) - expected).norm(), 1e-9);
  // Its factors: the anchor's in keyframe 1 and one each at keyframes 2 and 3, anchored in 1.
  const std::map<std::uint64_t, Eigen::Vector2d> r = residuals(smoother, keys[0], 1);
  EXPECT_EQ(r.size(), 3u);
  for (std::uint64_t k : {1u, 2u, 3u}) EXPECT_TRUE(r.count(k)) << "keyframe " << k;
}

// A landmark whose estimate has run nearer than min_depth_m (here a tight prior pulls its
// inverse depth to that of 0.2 m, as a solve walking along an inverse depth without parallax
// did on the still GEONET replay) leaves the window with its factors at the next dropInvalid;
// one at a depth within [min_depth_m, drop_depth_m] stays.
TEST(VisionLandmarkDepth, ALandmarkNearerThanTheMinimumDepthIsDropped) {
  const CameraOptions cam = reanchoringCamera();
  for (const double pulled_depth_m : {0.2, 5.0}) {
    VisionLandmarks vision(cam);
    FixedLagSmootherParams params;
    params.lag_keyframes = 10;
    FixedLagSmoother smoother(params);
    FactorKeyframes keyframe_of;
    const std::vector<Eigen::Vector3d> p_wb{{0.0, 0.0, 0.0}, {1.5, 0.3, 0.0}};
    const Eigen::Matrix3d R_wb = Eigen::Matrix3d::Identity();
    const Camera c0 = camera(R_wb, p_wb[0]);
    const Eigen::Vector3d point = c0.R_wc * Eigen::Vector3d(0.2, -0.1, 1.0) * 15.0 + c0.p_wc;
    for (int k = 0; k < 2; ++k) addLevelKeyframe(smoother, keyframe_of, vision, k, p_wb[k], point, 0.01, 0.01);
    ASSERT_EQ(vision.inWindow(), 1);
    const Key l = landmarkKeys(smoother.values()).at(0);
    {
      WindowUpdate update(smoother, keyframe_of);
      const Eigen::Vector3d v = smoother.values().at<Eigen::Vector3d>(l);
      update.add(std::make_shared<factors::PriorFactor<Eigen::Vector3d>>(
          l, Eigen::Vector3d(v.x(), v.y(), 1.0 / pulled_depth_m), NoiseModel::Isotropic(3, 1e-6)));
      update.apply(true);
    }
    const double depth = 1.0 / smoother.values().at<Eigen::Vector3d>(l).z();
    ASSERT_NEAR(depth, pulled_depth_m, 0.01 * pulled_depth_m);
    WindowUpdate update(smoother, keyframe_of);
    const int dropped = vision.dropInvalid(update);
    update.apply(false);
    const bool too_near = depth < cam.min_depth_m;
    EXPECT_EQ(dropped, too_near ? 1 : 0) << "depth " << depth << " m";
    EXPECT_EQ(vision.inWindow(), too_near ? 0 : 1);
    EXPECT_EQ(landmarkKeys(smoother.values()).empty(), too_near);
  }
}
