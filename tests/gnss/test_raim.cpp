// RAIM: the missed-detection non-centrality it uses (core's) against the closed form for one
// degree of freedom, slopes against an injected bias solved densely, and exclusion of a fault
// injected into real data. The χ² thresholds are tested with core (tests/core/test_chi_square.cpp).
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Dense>
#include <boost/math/distributions/normal.hpp>

#include <imgiv/core/chi_square.h>
#include <imgiv/gnss/raim.h>
#include <imgiv/gnss/rinex_navigation_reader.h>
#include <imgiv/gnss/rinex_observation_reader.h>
#include <imgiv/gnss/spp.h>

#include "gnss_test_support.h"

namespace imgiv::gnss {
namespace {

TEST(Raim, NoncentralityClosedFormForOneDof) {
  // chi2_nc(1, lambda) = (Z + sqrt(lambda))^2: P(< T) = Phi(sqrt T - sqrt l) - Phi(-sqrt T - sqrt l).
  const boost::math::normal n01;
  for (double p_md : {1e-2, 1e-3, 1e-5}) {
    const double T = chiSquareThreshold(1e-3, 1);
    const double l = missedDetectionNonCentrality(T, 1, p_md);
    const double miss = boost::math::cdf(n01, std::sqrt(T) - std::sqrt(l)) - boost::math::cdf(n01, -std::sqrt(T) - std::sqrt(l));
    EXPECT_NEAR(miss / p_md, 1.0, 1e-5);
  }
}

TEST(Raim, SlopesEqualBiasResponseOverTestStatistic) {
  // Random geometry: 8 satellites, 2 clocks; a bias b on row i moves the position by A_i b and
  // raises the noise-free test statistic to b^2 S_ii: slope = |dx_H| / sqrt(T).
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  const int n = 8;
  Eigen::MatrixXd G(n, 5);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d u(nd(rng), nd(rng), std::fabs(nd(rng)) + 0.2);
    u.normalize();
    const double w = 1.0 / (0.5 + 0.5 * std::fabs(nd(rng)));
    G.row(i) << -u.transpose() * w, (i < 5 ? w : 0.0), (i < 5 ? 0.0 : w);
  }
  const SlopeResult s = computeSlopes(G);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
    y(i) = 3.0;  // whitened bias
    const Eigen::VectorXd dx = G.colPivHouseholderQr().solve(y);
    const double T = (y - G * dx).squaredNorm();
    EXPECT_NEAR(s.slope_h(i), dx.head<2>().norm() / std::sqrt(T), 1e-9);
    EXPECT_NEAR(s.slope_v(i), std::fabs(dx(2)) / std::sqrt(T), 1e-9);
  }
}

TEST(Raim, ExcludesAnInjectedFaultOnRealData) {
  const auto dir = testing::dataDir() / "mosaic-x5-static";
  if (!std::filesystem::exists(dir / "rover.obs")) GTEST_SKIP() << "data set absent: " << dir;
  const NavigationData nav = readRinexNavigation((dir / "base.nav").string());
  ObservationData obs = readRinexObservation((dir / "rover.obs").string());
  SppOptions options;
  options.systems = {GnssSystem::kGps, GnssSystem::kGalileo};
  int detected = 0, excluded_right = 0, tested = 0;
  double max_shift = 0;
  for (std::size_t k = 0; k < obs.epochs.size(); k += 30) {
    SppSolver clean(nav, obs.header, options);
    const SppSolution ref = clean.solve(obs.epochs[k]);
    ASSERT_TRUE(ref.valid);
    ASSERT_TRUE(ref.excluded.empty());
    // Two faults at once (60 m and -45 m) on used satellites: iterative exclusion needs both.
    std::vector<SatelliteId> used;
    for (const auto& s : ref.satellites)
      if (s.used) used.push_back(s.sat);
    ASSERT_GE(used.size(), 8u);
    ObservationEpoch faulty = obs.epochs[k];
    const SatelliteId f1 = used[k % used.size()], f2 = used[(k + 3) % used.size()];
    for (auto& so : faulty.satellites) {
      if (so.sat == f1) so.values.at("C1C").value += 60.0;
      if (so.sat == f2) so.values.at("C1C").value -= 45.0;
    }
    SppSolver solver(nav, obs.header, options);
    const SppSolution sol = solver.solve(faulty);
    ++tested;
    if (sol.excluded.size() >= 2) ++detected;
    const bool right = std::find(sol.excluded.begin(), sol.excluded.end(), f1) != sol.excluded.end() &&
                       std::find(sol.excluded.begin(), sol.excluded.end(), f2) != sol.excluded.end();
    if (right) {
      ++excluded_right;
      max_shift = std::max(max_shift, (sol.position_ecef - ref.position_ecef).norm());
      EXPECT_TRUE(sol.valid);
      EXPECT_LE(sol.test_statistic, sol.threshold);
    }
  }
  std::cout << "two injected faults: excluded both in " << excluded_right << " of " << tested
            << " epochs; largest shift from the fault-free solution " << max_shift << " m\n";
  EXPECT_EQ(excluded_right, tested);
  EXPECT_LT(max_shift, 3.0);
}

}  // namespace
}  // namespace imgiv::gnss
