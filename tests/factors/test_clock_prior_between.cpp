// Clock, prior and between factors: values against hand computations, Jacobians against
// central differences at random states.
#include <random>

#include <gtest/gtest.h>

#include "factor_testing.h"
#include "imgiv/core/key.h"
#include "imgiv/factors/between_factor.h"
#include "imgiv/factors/clock_factors.h"
#include "imgiv/factors/prior_factor.h"

using namespace imgiv;
using namespace imgiv::factors;
using namespace imgiv::symbol_shorthand;

namespace {
using Vec1 = Eigen::Matrix<double, 1, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using imgiv::testing::randVec;
}  // namespace

TEST(ClockFactors, ValuesAndJacobians) {
  Values x;
  x.insert(C(0), Vec4(10.0, -20.0, 30.0, 5.0));
  x.insert(C(1), Vec4(10.5, -19.4, 30.7, 5.5));
  x.insert(D(0), Vec1(0.25));
  x.insert(D(1), Vec1(0.3));
  const double dt = 2.0;
  const ClockBiasFactor fb(C(0), C(1), D(0), dt, ClockBiasFactor::noiseFromDensities(0.1, 0.01, dt), 0);
  Eigen::VectorXd e(4);
  ASSERT_TRUE(fb.evaluateError(x, e, nullptr));
  // δt_j − δt_i − ḋt_i Δt = (0.5, 0.6, 0.7, 0.5) − 0.5.
  EXPECT_LT((e - Eigen::Vector4d(0.0, 0.1, 0.2, 0.0)).norm(), 1e-12);
  EXPECT_NEAR(fb.noiseModel().sigmas()[0], std::sqrt(0.1 * 2.0 + 0.01 * 8.0 / 3.0), 1e-15);
  EXPECT_EQ(fb.block(), SensorBlock::kOther);
  EXPECT_EQ(fb.role(), RowRole::kProcess);  // a clock model, not a measurement
  EXPECT_EQ(fb.row(3).role, RowRole::kProcess);
  EXPECT_CORRECT_FACTOR_JACOBIANS(fb, x, 1e-6);
  const ClockDriftFactor fd(D(0), D(1), ClockDriftFactor::noiseFromDensity(0.01, dt), 0);
  Eigen::VectorXd e1(1);
  ASSERT_TRUE(fd.evaluateError(x, e1, nullptr));
  EXPECT_NEAR(e1[0], 0.05, 1e-15);
  EXPECT_NEAR(fd.noiseModel().sigmas()[0], std::sqrt(0.02), 1e-15);
  EXPECT_EQ(fd.role(), RowRole::kProcess);
  EXPECT_CORRECT_FACTOR_JACOBIANS(fd, x, 1e-6);
}

TEST(ClockFactors, InterSystemBiasPriorOnTheOffsetsFromTheReference) {
  Values x;
  x.insert(C(3), Vec4(10.0, -20.0, 30.0, 5.0));
  const Vec4 prior(11.0, -18.0, 33.0, 1.0);
  const InterSystemBiasPriorFactor f(C(3), {1, 3}, 0, prior, 1000.0);
  ASSERT_EQ(f.dim(), 2);
  Eigen::VectorXd e(2);
  ASSERT_TRUE(f.evaluateError(x, e, nullptr));
  // R − G and C − G against the prior's: (−30 − (−29), −5 − (−10)); E is not touched.
  EXPECT_NEAR(e[0], -1.0, 1e-15);
  EXPECT_NEAR(e[1], 5.0, 1e-15);
  // A common shift of every clock (a drift) changes nothing.
  x.update(C(3), Vec4(x.at<Vec4>(C(3)) + Vec4::Constant(1.25e4)));
  Eigen::VectorXd e_shifted(2);
  ASSERT_TRUE(f.evaluateError(x, e_shifted, nullptr));
  EXPECT_LT((e_shifted - e).norm(), 1e-9);
  EXPECT_NEAR(f.noiseModel().sigmas()[1], 1000.0, 1e-12);
  EXPECT_EQ(f.block(), SensorBlock::kPrior);
  EXPECT_EQ(f.role(), RowRole::kPrior);
  EXPECT_CORRECT_FACTOR_JACOBIANS(f, x, 1e-6);
  EXPECT_THROW(InterSystemBiasPriorFactor(C(3), {}, 0, prior, 1.0), std::invalid_argument);
  EXPECT_THROW(InterSystemBiasPriorFactor(C(3), {4}, 0, prior, 1.0), std::invalid_argument);
  EXPECT_THROW(InterSystemBiasPriorFactor(C(3), {0}, 0, prior, 1.0), std::invalid_argument);
}

TEST(PriorFactor, EveryVariableType) {
  std::mt19937 rng(3);
  for (int draw = 0; draw < 5; ++draw) {
    Values x;
    x.insert(P(0), randVec(rng, 3.0));
    x.insert(Q(0), Rot3::Exp(randVec(rng, 2.0)));
    x.insert(Symbol('t', 0), Pose3(Rot3::Exp(randVec(rng, 2.0)), randVec(rng, 1.0)));
    x.insert(Y(0), Vec1(0.3 * draw));
    x.insert(Symbol('s', 0), 1.5 * draw);
    const Eigen::Vector3d p0 = randVec(rng, 3.0);
    const Rot3 R0 = Rot3::Exp(randVec(rng, 2.0));
    const Pose3 T0(Rot3::Exp(randVec(rng, 2.0)), randVec(rng, 1.0));
    const PriorFactor<Eigen::Vector3d> fp(P(0), p0, NoiseModel::Isotropic(3, 0.1));
    const PriorFactor<Rot3> fq(Q(0), R0, NoiseModel::Isotropic(3, 0.01));
    const PriorFactor<Pose3> ft(Symbol('t', 0), T0, NoiseModel::Isotropic(6, 0.01));
    const PriorFactor<Vec1> fy(Y(0), Vec1(0.1), NoiseModel::Isotropic(1, 0.01));
    const PriorFactor<double> fs(Symbol('s', 0), 0.7, NoiseModel::Isotropic(1, 0.01));
    EXPECT_CORRECT_FACTOR_JACOBIANS(fp, x, 1e-6);
    EXPECT_CORRECT_FACTOR_JACOBIANS(fq, x, 1e-6);
    EXPECT_CORRECT_FACTOR_JACOBIANS(ft, x, 1e-6);
    EXPECT_CORRECT_FACTOR_JACOBIANS(fy, x, 1e-6);
    EXPECT_CORRECT_FACTOR_JACOBIANS(fs, x, 1e-6);
    EXPECT_EQ(fq.block(), SensorBlock::kPrior);
    // e = local(prior, x): prior ⊕ e = x.
    Eigen::VectorXd e(3);
    ASSERT_TRUE(fq.evaluateError(x, e, nullptr));
    EXPECT_LT(Rot3::Log(R0.retract(e).between(x.at<Rot3>(Q(0)))).norm(), 1e-12);
    ASSERT_TRUE(fp.evaluateError(x, e, nullptr));
    EXPECT_LT((p0 + e - x.at<Eigen::Vector3d>(P(0))).norm(), 1e-15);
  }
}

TEST(BetweenFactor, VectorsRotationsPoses) {
  std::mt19937 rng(8);
  for (int draw = 0; draw < 5; ++draw) {
    Values x;
    x.insert(P(0), randVec(rng, 3.0));
    x.insert(P(1), randVec(rng, 3.0));
    x.insert(Q(0), Rot3::Exp(randVec(rng, 2.0)));
    x.insert(Q(1), Rot3::Exp(randVec(rng, 2.0)));
    x.insert(Symbol('t', 0), Pose3(Rot3::Exp(randVec(rng, 2.0)), randVec(rng, 1.0)));
    x.insert(Symbol('t', 1), Pose3(Rot3::Exp(randVec(rng, 2.0)), randVec(rng, 1.0)));
    const BetweenFactor<Eigen::Vector3d> fp(P(0), P(1), randVec(rng, 1.0), NoiseModel::Isotropic(3, 0.1));
    const BetweenFactor<Rot3> fq(Q(0), Q(1), Rot3::Exp(randVec(rng, 1.0)), NoiseModel::Isotropic(3, 0.1));
    const BetweenFactor<Pose3> ft(Symbol('t', 0), Symbol('t', 1),
                                  Pose3(Rot3::Exp(randVec(rng, 1.0)), randVec(rng, 1.0)),
                                  NoiseModel::Isotropic(6, 0.1));
    EXPECT_CORRECT_FACTOR_JACOBIANS(fp, x, 1e-6);
    EXPECT_CORRECT_FACTOR_JACOBIANS(fq, x, 1e-6);
    EXPECT_CORRECT_FACTOR_JACOBIANS(ft, x, 1e-6);
    x.insert(Y(0), Vec1(0.2 * draw));
    x.insert(Y(1), Vec1(-0.1 * draw));
    const BetweenFactor<Vec1> fy(Y(0), Y(1), Vec1(0.05), NoiseModel::Isotropic(1, 0.1));
    EXPECT_CORRECT_FACTOR_JACOBIANS(fy, x, 1e-6);
  }
  // Zero error when the measurement is the relative pose: T1⁻¹ T2 written out.
  const Pose3 T1(Rot3::Exp(Eigen::Vector3d(0.1, 0.2, 0.3)), Eigen::Vector3d(1, 2, 3));
  const Pose3 T2(Rot3::Exp(Eigen::Vector3d(-0.3, 0.1, 0.9)), Eigen::Vector3d(-1, 0.5, 2));
  const Eigen::Matrix3d R1 = T1.rotation().matrix(), R2 = T2.rotation().matrix();
  const Pose3 z(Rot3(Eigen::Matrix3d(R1.transpose() * R2)),
                R1.transpose() * (T2.translation() - T1.translation()));
  Values x;
  x.insert(Symbol('t', 0), T1);
  x.insert(Symbol('t', 1), T2);
  const BetweenFactor<Pose3> f(Symbol('t', 0), Symbol('t', 1), z, NoiseModel::Isotropic(6, 0.1));
  Eigen::VectorXd e(6);
  ASSERT_TRUE(f.evaluateError(x, e, nullptr));
  EXPECT_LT(e.norm(), 1e-12);
}
