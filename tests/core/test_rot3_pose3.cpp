// Rot3 and Pose3: exp, log, compose, inverse and every Jacobian against central differences.
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "imgiv/core/pose3.h"
#include "imgiv/core/rot3.h"

using namespace imgiv;

namespace {

std::mt19937 rng(7);
Eigen::Vector3d randomVector(double scale) {
  std::normal_distribution<double> n(0.0, scale);
  return Eigen::Vector3d(n(rng), n(rng), n(rng));
}
Rot3 randomRot() { return Rot3::Exp(randomVector(1.0)); }
Pose3 randomPose() { return Pose3(randomRot(), randomVector(5.0)); }

// Central difference of f: tangent(in) → tangent(out), both given by retract/local.
template <class In, class Out, int NIn, int NOut>
Eigen::Matrix<double, NOut, NIn> numerical(const std::function<Out(const In&)>& f, const In& x,
                                           const std::function<Eigen::Matrix<double, NOut, 1>(const Out&, const Out&)>& local,
                                           const std::function<In(const In&, const Eigen::Matrix<double, NIn, 1>&)>& retract) {
  const double h = 1e-6;
  Eigen::Matrix<double, NOut, NIn> J;
  const Out y = f(x);
  for (int j = 0; j < NIn; ++j) {
    Eigen::Matrix<double, NIn, 1> d = Eigen::Matrix<double, NIn, 1>::Zero();
    d[j] = h;
    const Eigen::Matrix<double, NOut, 1> plus = local(y, f(retract(x, d)));
    const Eigen::Matrix<double, NOut, 1> minus = local(y, f(retract(x, -d)));
    J.col(j) = (plus - minus) / (2 * h);
  }
  return J;
}

const auto rotLocal = [](const Rot3& a, const Rot3& b) -> Eigen::Vector3d { return a.localCoordinates(b); };
const auto rotRetract = [](const Rot3& a, const Eigen::Vector3d& d) { return a.retract(d); };
const auto vecLocal = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) -> Eigen::Vector3d { return b - a; };
const auto vecRetract = [](const Eigen::Vector3d& a, const Eigen::Vector3d& d) -> Eigen::Vector3d { return a + d; };
const auto poseLocal = [](const Pose3& a, const Pose3& b) -> Pose3::Tangent { return a.localCoordinates(b); };
const auto poseRetract = [](const Pose3& a, const Pose3::Tangent& d) { return a.retract(d); };

}  // namespace

TEST(Rot3, ExpLogRoundTripAndClosedForm) {
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d w = randomVector(1.0);
    const Rot3 R = Rot3::Exp(w);
    // Rodrigues' formula, independently.
    const double t = w.norm();
    const Eigen::Matrix3d K = skew(w / t);
    const Eigen::Matrix3d R_rodrigues = Eigen::Matrix3d::Identity() + std::sin(t) * K + (1 - std::cos(t)) * K * K;
    EXPECT_LT((R.matrix() - R_rodrigues).norm(), 1e-12);
    if (t < M_PI) {
      EXPECT_LT((Rot3::Log(R) - w).norm(), 1e-10);
    }
  }
  EXPECT_LT(Rot3::Log(Rot3::Exp(Eigen::Vector3d(1e-9, -2e-9, 3e-10))).norm() - Eigen::Vector3d(1e-9, -2e-9, 3e-10).norm(), 1e-20);
  // Near π the log keeps |w| ≤ π.
  const Eigen::Vector3d w_pi = Eigen::Vector3d(0, 0, M_PI - 1e-6);
  EXPECT_NEAR(Rot3::Log(Rot3::Exp(w_pi)).norm(), M_PI - 1e-6, 1e-9);
}

TEST(Rot3, ExpLogJacobians) {
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d w = randomVector(1.0);
    Eigen::Matrix3d H;
    Rot3::Exp(w, &H);
    const auto J = numerical<Eigen::Vector3d, Rot3, 3, 3>([](const Eigen::Vector3d& v) { return Rot3::Exp(v); }, w,
                                                          rotLocal, vecRetract);
    EXPECT_LT((H - J).cwiseAbs().maxCoeff(), 1e-7);
    const Rot3 R = Rot3::Exp(w);
    Rot3::Log(R, &H);
    const auto JL = numerical<Rot3, Eigen::Vector3d, 3, 3>([](const Rot3& r) { return Rot3::Log(r); }, R, vecLocal,
                                                           rotRetract);
    EXPECT_LT((H - JL).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(Rot3, ComposeInverseBetweenRotateJacobians) {
  for (int i = 0; i < 20; ++i) {
    const Rot3 A = randomRot(), B = randomRot();
    const Eigen::Vector3d p = randomVector(3.0);
    Eigen::Matrix3d H1, H2;
    A.compose(B, &H1, &H2);
    EXPECT_LT((H1 - numerical<Rot3, Rot3, 3, 3>([&](const Rot3& a) { return a * B; }, A, rotLocal, rotRetract)).norm(), 1e-7);
    EXPECT_LT((H2 - numerical<Rot3, Rot3, 3, 3>([&](const Rot3& b) { return A * b; }, B, rotLocal, rotRetract)).norm(), 1e-7);
    A.between(B, &H1, &H2);
    EXPECT_LT((H1 - numerical<Rot3, Rot3, 3, 3>([&](const Rot3& a) { return a.between(B); }, A, rotLocal, rotRetract)).norm(), 1e-7);
    EXPECT_LT((H2 - numerical<Rot3, Rot3, 3, 3>([&](const Rot3& b) { return A.between(b); }, B, rotLocal, rotRetract)).norm(), 1e-7);
    A.inverse(&H1);
    EXPECT_LT((H1 - numerical<Rot3, Rot3, 3, 3>([](const Rot3& a) { return a.inverse(); }, A, rotLocal, rotRetract)).norm(), 1e-7);
    A.rotate(p, &H1, &H2);
    EXPECT_LT((H1 - numerical<Rot3, Eigen::Vector3d, 3, 3>([&](const Rot3& a) { return a.rotate(p); }, A, vecLocal, rotRetract)).norm(), 1e-7);
    EXPECT_LT((H2 - A.matrix()).norm(), 1e-12);
    A.unrotate(p, &H1, &H2);
    EXPECT_LT((H1 - numerical<Rot3, Eigen::Vector3d, 3, 3>([&](const Rot3& a) { return a.unrotate(p); }, A, vecLocal, rotRetract)).norm(), 1e-7);
    EXPECT_LT((H2 - A.matrix().transpose()).norm(), 1e-12);
    EXPECT_LT((A.between(B).matrix() - A.matrix().transpose() * B.matrix()).norm(), 1e-12);
  }
}

TEST(Pose3, ComposeInverseTransformJacobians) {
  for (int i = 0; i < 20; ++i) {
    const Pose3 A = randomPose(), B = randomPose();
    const Eigen::Vector3d p = randomVector(3.0);
    Pose3::Jacobian H1, H2;
    const Pose3 AB = A.compose(B, &H1, &H2);
    EXPECT_LT((AB.rotation().matrix() - A.rotation().matrix() * B.rotation().matrix()).norm(), 1e-12);
    EXPECT_LT((AB.translation() - (A.rotation().matrix() * B.translation() + A.translation())).norm(), 1e-12);
    EXPECT_LT((H1 - numerical<Pose3, Pose3, 6, 6>([&](const Pose3& a) { return a * B; }, A, poseLocal, poseRetract)).norm(), 1e-6);
    EXPECT_LT((H2 - numerical<Pose3, Pose3, 6, 6>([&](const Pose3& b) { return A * b; }, B, poseLocal, poseRetract)).norm(), 1e-6);
    const Pose3 Ainv = A.inverse(&H1);
    EXPECT_LT((A * Ainv).localCoordinates(Pose3()).norm(), 1e-12);
    EXPECT_LT((H1 - numerical<Pose3, Pose3, 6, 6>([](const Pose3& a) { return a.inverse(); }, A, poseLocal, poseRetract)).norm(), 1e-6);
    Pose3::Jacobian36 HT;
    Eigen::Matrix3d Hp;
    const Eigen::Vector3d q = A.transformFrom(p, &HT, &Hp);
    EXPECT_LT((A.transformTo(q) - p).norm(), 1e-12);
    EXPECT_LT((HT - numerical<Pose3, Eigen::Vector3d, 6, 3>([&](const Pose3& a) { return a.transformFrom(p); }, A, vecLocal, poseRetract)).norm(), 1e-6);
    EXPECT_LT((Hp - A.rotation().matrix()).norm(), 1e-12);
    A.transformTo(p, &HT, &Hp);
    EXPECT_LT((HT - numerical<Pose3, Eigen::Vector3d, 6, 3>([&](const Pose3& a) { return a.transformTo(p); }, A, vecLocal, poseRetract)).norm(), 1e-6);
    EXPECT_LT((Hp - numerical<Eigen::Vector3d, Eigen::Vector3d, 3, 3>([&](const Eigen::Vector3d& x) { return A.transformTo(x); }, p, vecLocal, vecRetract)).norm(), 1e-6);
  }
}

TEST(Rot3, RightJacobianInverseIsInverse) {
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d w = randomVector(1.0);
    EXPECT_LT((rightJacobianSO3(w) * rightJacobianInverseSO3(w) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}
