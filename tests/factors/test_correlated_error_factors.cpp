// The correlated-error factors: values against the closed forms of
// correlated_error_factors.h and analytic Jacobians against central differences.
#include <cmath>

#include <gtest/gtest.h>

#include "factor_testing.h"
#include "imgiv/core/key.h"
#include "imgiv/factors/correlated_error_factors.h"

namespace imgiv::factors {

using namespace imgiv::symbol_shorthand;

namespace {
using Vec1 = Eigen::Matrix<double, 1, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;

struct Window {
  factors::EcefAnchor anchor{Eigen::Vector3d(-2418000.0, 5385000.0, 2405000.0)};
  Values values;
  factors::SatelliteMeasurement meas;
  Window() {
    values.insert(P(0), Eigen::Vector3d(12.0, -7.0, 1.5));
    values.insert(C(0), Vec4(830.0, -12.0, 41.0, 2.0e4));
    values.insert(Y(0), Vec1(0.2));
    values.insert(Symbol('m', 1), Vec1(0.7));
    values.insert(Symbol('a', 1), Vec1(-1.3));
    values.insert(Symbol('m', 2), Vec1(0.4));
    values.insert(Symbol('z', 1), Vec1(0.9));
    meas.sat_id = 7;
    meas.system = 2;
    meas.sat_pos_ecef_m = anchor.position() + Eigen::Vector3d(-9.0e6, 1.6e7, 1.1e7);
    meas.sat_vel_ecef_mps = Eigen::Vector3d(2100.0, 800.0, -2900.0);
    meas.sat_clock_bias_m = 3021.0;
    meas.iono_m = 4.1;
    meas.tropo_m = 2.6;
    meas.sigma_pseudorange_m = 0.4;
    meas.pseudorange_m = 2.23e7;
  }
  std::shared_ptr<factors::PseudorangeFactor> pseudorange() const {
    return std::make_shared<factors::PseudorangeFactor>(factors::GnssStateKeys::single(P(0), C(0), Y(0)), meas, anchor);
  }
};
}  // namespace

TEST(CorrelatedPseudorangeFactor, AddsTheScaledStatesToThePseudorangeResidual) {
  const Window w;
  const auto pr = w.pseudorange();
  const double s_mp = 0.55, s_atm = 0.83, s_trop = 0.03 / std::sin(0.4);
  const CorrelatedPseudorangeFactor f(pr, {{Symbol('m', 1), s_mp}, {Symbol('a', 1), s_atm}, {Symbol('z', 1), s_trop}});
  Eigen::VectorXd e_pr(1), e(1);
  ASSERT_TRUE(pr->evaluateError(w.values, e_pr, nullptr));
  ASSERT_TRUE(f.evaluateError(w.values, e, nullptr));
  EXPECT_NEAR(e(0), e_pr(0) + s_mp * 0.7 + s_atm * (-1.3) + s_trop * 0.9, 1e-6);
  EXPECT_DOUBLE_EQ(f.noiseModel().sigmas()(0), 0.4);  // the white part only
  EXPECT_EQ(f.role(), RowRole::kMeasurement);
  EXPECT_NEAR(f.correlatedSigma(), std::sqrt(s_mp * s_mp + s_atm * s_atm + s_trop * s_trop), 1e-15);
  EXPECT_TRUE(imgiv::testing::factorJacobiansCorrect(f, w.values, 1e-6, 1e-3));
}

TEST(GaussMarkovFactor, ResidualAndJacobians) {
  const Window w;
  const double phi = std::exp(-0.5 / 15.0);
  const GaussMarkovFactor f(Symbol('m', 1), Symbol('m', 2), phi, std::sqrt(1.0 - phi * phi), 7);
  Eigen::VectorXd e(1);
  ASSERT_TRUE(f.evaluateError(w.values, e, nullptr));
  EXPECT_NEAR(e(0), 0.4 - phi * 0.7, 1e-15);
  EXPECT_NEAR(f.noiseModel().sigmas()(0), std::sqrt(1.0 - phi * phi), 1e-15);
  EXPECT_EQ(f.role(), RowRole::kProcess);  // the GNSS block's rows, but not a measurement
  EXPECT_EQ(f.row(0).block, SensorBlock::kGnss);
  EXPECT_TRUE(imgiv::testing::factorJacobiansCorrect(f, w.values));
}

TEST(GaussMarkovFactor, ChainKeepsTheStationaryVariance) {
  // Var x_k of the chain x_0 ~ N(0, 1), x_{k+1} = φ x_k + w, var w = 1 − φ²: 1 for every k,
  // computed from the factors' information (dense inverse of the chain's Hessian).
  const double phi = std::exp(-0.5 / 15.0), q = 1.0 - phi * phi;
  const int n = 8;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  H(0, 0) += 1.0;
  for (int k = 0; k + 1 < n; ++k) {
    Eigen::Vector2d a(-phi, 1.0);
    H.block<2, 2>(k, k) += a * a.transpose() / q;
  }
  const Eigen::MatrixXd P = H.inverse();
  for (int k = 0; k < n; ++k) EXPECT_NEAR(P(k, k), 1.0, 1e-12);
  EXPECT_NEAR(P(0, n - 1), std::pow(phi, n - 1), 1e-12);
}

TEST(StationaryPriorFactor, ResidualAndJacobian) {
  const Window w;
  const StationaryPriorFactor f(Symbol('a', 1), 1.0, 7);
  Eigen::VectorXd e(1);
  ASSERT_TRUE(f.evaluateError(w.values, e, nullptr));
  EXPECT_DOUBLE_EQ(e(0), -1.3);
  EXPECT_EQ(f.role(), RowRole::kProcess);
  EXPECT_TRUE(imgiv::testing::factorJacobiansCorrect(f, w.values));
}

}  // namespace imgiv::factors
