// Inverse-depth visual factor: zero residual for a consistent geometry built here with plain
// matrices, Jacobians against central differences (fixed and estimated extrinsic, unit plane
// and pixels), σ conversion, and the points it must refuse.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "factor_testing.h"
#include "imgiv/core/key.h"
#include "imgiv/factors/inverse_depth_factor.h"

using namespace imgiv;
using namespace imgiv::factors;
using namespace imgiv::symbol_shorthand;

namespace {

using Vec1 = Eigen::Matrix<double, 1, 1>;

Eigen::Matrix3d rotation(const Eigen::Vector3d& axis_angle) {
  return Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()).toRotationMatrix();
}

struct Scene {
  Eigen::Matrix3d R_i, R_j, R_bc;
  Eigen::Vector3d p_i, p_j, t_bc, X_w;
  Eigen::Vector2d uv_i, uv_j;
  double lambda;
};

/// A world point in front of both cameras; bearings by explicit projection.
Scene makeScene(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rv = [&](double s) { return Eigen::Vector3d(s * U(rng), s * U(rng), s * U(rng)); };
  Scene s;
  s.R_bc = rotation(Eigen::Vector3d(-M_PI / 2, 0, -M_PI / 2) * 0.6 + rv(0.1));
  s.t_bc = rv(0.1);
  s.R_i = rotation(rv(1.0));
  s.p_i = rv(5.0);
  // Camera i centre and axis in w; the point 3..10 m ahead, slightly off axis.
  const Eigen::Matrix3d R_wc_i = s.R_i * s.R_bc;
  const Eigen::Vector3d c_i = s.R_i * s.t_bc + s.p_i;
  const double depth = 3.0 + 7.0 * (0.5 + 0.5 * U(rng));
  s.X_w = c_i + R_wc_i * Eigen::Vector3d(0.3 * U(rng) * depth, 0.3 * U(rng) * depth, depth);
  // Camera j: moved by up to 1 m and turned by up to ~0.2 rad.
  const Eigen::Matrix3d R_wc_j = R_wc_i * rotation(rv(0.2));
  const Eigen::Vector3d c_j = c_i + rv(1.0);
  s.R_j = R_wc_j * s.R_bc.transpose();
  s.p_j = c_j - s.R_j * s.t_bc;
  const Eigen::Vector3d Xi = R_wc_i.transpose() * (s.X_w - c_i);
  const Eigen::Vector3d Xj = R_wc_j.transpose() * (s.X_w - c_j);
  s.uv_i = Xi.head<2>() / Xi.z();
  s.uv_j = Xj.head<2>() / Xj.z();
  s.lambda = 1.0 / Xi.z();
  return s;
}

Values sceneValues(const Scene& s) {
  Values x;
  x.insert(P(0), s.p_i);
  x.insert(Q(0), Rot3(s.R_i));
  x.insert(P(1), s.p_j);
  x.insert(Q(1), Rot3(s.R_j));
  x.insert(L(7), Vec1(s.lambda));
  return x;
}

// The scene's values with camera j turned by a few hundredths of a radian: a nonzero residual.
Values turnedCameraJ(const Scene& s) {
  Values x = sceneValues(s);
  Eigen::Vector3d d(0.01, -0.02, 0.015);
  x.retractInPlace(Q(1), d.data());
  return x;
}

InverseDepthFactor::Options focalLengths(double sigma_px) {
  InverseDepthFactor::Options o;
  o.fx = 450.0;
  o.fy = 440.0;
  o.sigma_px = sigma_px;
  return o;
}

}  // namespace

TEST(InverseDepthFactor, ZeroResidualForAConsistentScene) {
  std::mt19937 rng(11);
  for (int draw = 0; draw < 10; ++draw) {
    const Scene s = makeScene(rng);
    InverseDepthFactor::Options o;
    const InverseDepthFactor f(P(0), Q(0), P(1), Q(1), L(7), s.uv_i, s.uv_j,
                               Pose3(Rot3(s.R_bc), s.t_bc), o, 7);
    Eigen::VectorXd e(2);
    ASSERT_TRUE(f.evaluateError(sceneValues(s), e, nullptr));
    EXPECT_LT(e.norm(), 1e-12);
    EXPECT_EQ(f.block(), SensorBlock::kVision);
    EXPECT_EQ(f.blockId(), 7);
  }
}

TEST(InverseDepthFactor, JacobiansAtRandomStates) {
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int draw = 0; draw < 8; ++draw) {
    const Scene s = makeScene(rng);
    Values x = sceneValues(s);
    // Away from the solution so that the residual is not zero.
    Eigen::Matrix<double, 3, 1> d;
    d << 0.05 * N(rng), 0.05 * N(rng), 0.05 * N(rng);
    x.retractInPlace(Q(1), d.data());
    d << 0.1 * N(rng), 0.1 * N(rng), 0.1 * N(rng);
    x.retractInPlace(P(1), d.data());
    InverseDepthFactor::Options o;
    o.fx = 460.0;
    o.fy = 455.0;
    o.units = draw % 2 ? InverseDepthFactor::Units::kPixels : InverseDepthFactor::Units::kUnitPlane;
    const Pose3 T_bc(Rot3(s.R_bc), s.t_bc);
    const InverseDepthFactor fixed(P(0), Q(0), P(1), Q(1), L(7), s.uv_i, s.uv_j, T_bc, o, 7);
    EXPECT_CORRECT_FACTOR_JACOBIANS(fixed, x, 1e-6);
    const InverseDepthFactor estimated(P(0), Q(0), P(1), Q(1), L(7), Symbol('t', 0), s.uv_i,
                                       s.uv_j, o, 7);
    x.insert(Symbol('t', 0), T_bc);
    EXPECT_CORRECT_FACTOR_JACOBIANS(estimated, x, 1e-6);
    EXPECT_TRUE(estimated.estimatesExtrinsic());
    // Same error either way.
    Eigen::VectorXd e1(2), e2(2);
    ASSERT_TRUE(fixed.evaluateError(x, e1, nullptr));
    ASSERT_TRUE(estimated.evaluateError(x, e2, nullptr));
    EXPECT_LT((e1 - e2).norm(), 1e-15);
  }
}

// σ in pixels becomes σ/f on the unit plane; the whitened residual is then the same as in
// pixels.
TEST(InverseDepthFactor, PixelSigmaConversion) {
  std::mt19937 rng(3);
  const Scene s = makeScene(rng);
  const Values x = turnedCameraJ(s);
  InverseDepthFactor::Options o = focalLengths(1.5);
  const Pose3 T_bc(Rot3(s.R_bc), s.t_bc);
  const InverseDepthFactor plane(P(0), Q(0), P(1), Q(1), L(7), s.uv_i, s.uv_j, T_bc, o, 1);
  o.units = InverseDepthFactor::Units::kPixels;
  const InverseDepthFactor pixels(P(0), Q(0), P(1), Q(1), L(7), s.uv_i, s.uv_j, T_bc, o, 1);
  EXPECT_NEAR(plane.noiseModel().sigmas()[0], 1.5 / 450.0, 1e-15);
  EXPECT_NEAR(plane.noiseModel().sigmas()[1], 1.5 / 440.0, 1e-15);
  EXPECT_NEAR(pixels.noiseModel().sigmas()[0], 1.5, 1e-15);
  Eigen::VectorXd e1(2), e2(2);
  ASSERT_TRUE(plane.evaluateError(x, e1, nullptr));
  ASSERT_TRUE(pixels.evaluateError(x, e2, nullptr));
  EXPECT_LT((Eigen::Vector2d(450.0 * e1[0], 440.0 * e1[1]) - e2).norm(), 1e-9);
  EXPECT_LT((plane.whitenedError(x) - pixels.whitenedError(x)).norm(), 1e-9);
}

TEST(InverseDepthFactor, RefusesPointsAtInfinityOrBehindACamera) {
  std::mt19937 rng(9);
  const Scene s = makeScene(rng);
  const InverseDepthFactor f(P(0), Q(0), P(1), Q(1), L(7), s.uv_i, s.uv_j,
                             Pose3(Rot3(s.R_bc), s.t_bc), InverseDepthFactor::Options{}, 7);
  Values x = sceneValues(s);
  Eigen::VectorXd e(2);
  std::vector<Eigen::MatrixXd> H{Eigen::MatrixXd(2, 3), Eigen::MatrixXd(2, 3),
                                 Eigen::MatrixXd(2, 3), Eigen::MatrixXd(2, 3),
                                 Eigen::MatrixXd(2, 1)};
  for (double lambda : {0.0, -0.2, std::nan("")}) {
    x.update(L(7), Vec1(lambda));
    EXPECT_FALSE(f.evaluateError(x, e, &H)) << "λ = " << lambda;
    EXPECT_TRUE(std::isinf(f.error(x)));
  }
  // Camera j moved 2 m past the point along its own axis: the point is behind it.
  x.update(L(7), Vec1(s.lambda));
  const Eigen::Matrix3d R_wc_j = s.R_j * s.R_bc;
  const Eigen::Vector3d c_j = s.X_w + R_wc_j * Eigen::Vector3d(0, 0, 2.0);
  x.update(Q(1), Rot3(s.R_j));
  x.update(P(1), Eigen::Vector3d(c_j - s.R_j * s.t_bc));
  EXPECT_FALSE(f.evaluateError(x, e, &H));
  EXPECT_TRUE(f.whitenedError(x).size() == 0);
}

// The anchor bearing as a state (x_i, y_i, λ): the same residual as the held bearing when the
// state holds the observed one, zero for a consistent scene, Jacobians against central
// differences (the bearing's columns included), in both units.
TEST(InverseDepthFactor, EstimatedAnchorBearing) {
  std::mt19937 rng(21);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int draw = 0; draw < 8; ++draw) {
    const Scene s = makeScene(rng);
    InverseDepthFactor::Options o;
    o.fx = 458.0;
    o.fy = 457.0;
    o.units = draw % 2 ? InverseDepthFactor::Units::kPixels : InverseDepthFactor::Units::kUnitPlane;
    const Pose3 T_bc(Rot3(s.R_bc), s.t_bc);
    InverseDepthFactor::Options ob = o;
    ob.anchor_bearing_state = true;
    const InverseDepthFactor held(P(0), Q(0), P(1), Q(1), L(7), s.uv_i, s.uv_j, T_bc, o, 7);
    const InverseDepthFactor estimated(P(0), Q(0), P(1), Q(1), L(8), s.uv_i, s.uv_j, T_bc, ob, 7);
    Values x = sceneValues(s);
    x.insert(L(8), Eigen::Vector3d(s.uv_i.x(), s.uv_i.y(), s.lambda));
    Eigen::VectorXd e(2), e_held(2);
    ASSERT_TRUE(estimated.evaluateError(x, e, nullptr));
    EXPECT_LT(e.norm(), 1e-9);
    Eigen::Vector3d d(0.1 * N(rng), 0.1 * N(rng), 0.1 * N(rng));
    x.retractInPlace(P(1), d.data());
    ASSERT_TRUE(estimated.evaluateError(x, e, nullptr));
    ASSERT_TRUE(held.evaluateError(x, e_held, nullptr));
    EXPECT_LT((e - e_held).norm(), 1e-12);
    // Move the bearing off the observation: the residual follows a re-projection of the moved ray.
    x.update(L(8), Eigen::Vector3d(s.uv_i.x() + 0.01, s.uv_i.y() - 0.02, s.lambda * 1.1));
    EXPECT_CORRECT_FACTOR_JACOBIANS(estimated, x, 1e-6);
    const InverseDepthFactor moved(P(0), Q(0), P(1), Q(1), L(7), Eigen::Vector2d(s.uv_i.x() + 0.01, s.uv_i.y() - 0.02),
                                   s.uv_j, T_bc, o, 7);
    x.update(L(7), Vec1(s.lambda * 1.1));
    ASSERT_TRUE(estimated.evaluateError(x, e, nullptr));
    ASSERT_TRUE(moved.evaluateError(x, e_held, nullptr));
    EXPECT_LT((e - e_held).norm(), 1e-12);
  }
}

// The anchor observation: e = (x_i, y_i) − ū_i with an observation's noise; its Jacobian.
TEST(InverseDepthAnchorFactor, ResidualNoiseAndJacobian) {
  InverseDepthFactor::Options o;
  o.fx = 450.0;
  o.fy = 440.0;
  o.sigma_px = 1.2;
  o.anchor_bearing_state = true;
  const Eigen::Vector2d uv(0.11, -0.07);
  const InverseDepthAnchorFactor f(L(3), uv, o, 3);
  Values x;
  x.insert(L(3), Eigen::Vector3d(0.115, -0.072, 0.2));
  Eigen::VectorXd e(2);
  ASSERT_TRUE(f.evaluateError(x, e, nullptr));
  EXPECT_NEAR(e(0), 0.005, 1e-15);
  EXPECT_NEAR(e(1), -0.002, 1e-15);
  EXPECT_NEAR(f.noiseModel().sigmas()[0], 1.2 / 450.0, 1e-15);
  EXPECT_EQ(f.block(), SensorBlock::kVision);
  EXPECT_EQ(f.blockId(), 3);
  EXPECT_CORRECT_FACTOR_JACOBIANS(f, x, 1e-6);
  x.update(L(3), Eigen::Vector3d(0.1, 0.0, -0.1));
  EXPECT_FALSE(f.evaluateError(x, e, nullptr));  // λ ≤ 0, as the landmark's other factors
}

// With the projection Jacobian J of the observation, the unit-plane residual whitened by
// σ² (JᵀJ)⁻¹ equals the pixel residual J e whitened by σ, for a J with skew and distortion.
TEST(InverseDepthFactor, PixelJacobianNoise) {
  std::mt19937 rng(4);
  const Scene s = makeScene(rng);
  const Values x = turnedCameraJ(s);
  InverseDepthFactor::Options o = focalLengths(0.8);
  Eigen::Matrix2d J;
  J << 300.0, 40.0, -25.0, 350.0;
  o.pixel_jacobian = J;
  const Pose3 T_bc(Rot3(s.R_bc), s.t_bc);
  const InverseDepthFactor plane(P(0), Q(0), P(1), Q(1), L(7), s.uv_i, s.uv_j, T_bc, o, 1);
  o.units = InverseDepthFactor::Units::kPixels;
  const InverseDepthFactor pixels(P(0), Q(0), P(1), Q(1), L(7), s.uv_i, s.uv_j, T_bc, o, 1);
  Eigen::VectorXd e1(2), e2(2);
  ASSERT_TRUE(plane.evaluateError(x, e1, nullptr));
  ASSERT_TRUE(pixels.evaluateError(x, e2, nullptr));
  EXPECT_LT((J * e1 - e2).norm(), 1e-9);
  // Whitened norms agree: |L⁻¹ e1|² = e1ᵀ (σ² J⁻¹J⁻ᵀ)⁻¹ e1 = |J e1|² / σ².
  EXPECT_NEAR(plane.whitenedError(x).squaredNorm(), (J * e1).squaredNorm() / (0.8 * 0.8), 1e-9);
  EXPECT_NEAR(pixels.whitenedError(x).squaredNorm(), (J * e1).squaredNorm() / (0.8 * 0.8), 1e-9);
  EXPECT_CORRECT_FACTOR_JACOBIANS(pixels, x, 1e-6);
  o.pixel_jacobian = Eigen::Matrix2d::Zero();
  EXPECT_THROW(InverseDepthFactor::noiseFor(o), std::invalid_argument);
}
