// Sub-solutions (solution_separation.h), by the Woodbury identity and by a factorization of the
// other rows' information, against a dense re-solve of
// the toy window without the removed rows: the position separation and the sub-solution's
// covariance, for one satellite over the window, one epoch's vision rows, every vision row
// (the landmarks are then held by nothing: a generalized inverse), every GNSS row; and a
// removal that leaves the position unobservable (the prior, every pseudorange and vision row);
// and every vision row with each satellite in turn from one reduced factorization; every
// satellite and every pair of satellites from one solve per satellite.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "imgiv/integrity/separation_protection_level.h"
#include "imgiv/integrity/solution_separation.h"
#include "integrity_toy_window.h"

using namespace imgiv;
using namespace imgiv::integrity;

namespace {

struct DenseSub {
  bool observable = false;
  Eigen::Vector3d separation;
  Eigen::Matrix3d covariance;
};

// x̂ = argmin ‖b − A x‖ with and without the rows; the position G x̂ is unique when G is
// orthogonal to the null space of the reduced information (checked through the projector).
DenseSub denseResolve(const imgiv::integrity::testing::ToyWindow& w, const std::vector<int>& removed) {
  const auto [A_O, b_O] = imgiv::integrity::testing::withoutRows(w, removed);
  const Eigen::MatrixXd H_O = A_O.transpose() * A_O;
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(H_O);
  const Eigen::MatrixXd H_O_pinv = cod.pseudoInverse();
  DenseSub d;
  const Eigen::MatrixXd projector = H_O_pinv * H_O;  // onto the range of H_O
  d.observable = (w.G * projector - w.G).norm() < 1e-8 * w.G.norm();
  const Eigen::VectorXd x_full = w.Hinv * w.A.transpose() * w.b;
  const Eigen::VectorXd x_sub = H_O_pinv * A_O.transpose() * b_O;
  d.separation = w.G * (x_sub - x_full);
  d.covariance = w.G * H_O_pinv * w.G.transpose();
  return d;
}

void expectMatchesBy(const imgiv::integrity::testing::ToyWindow& w, const FusedAnalysis& fa, const std::vector<int>& rows,
                     SubSolutionMethod method, const DenseSub& d, const char* what) {
  const SubSolution s = subSolution(fa, rows, method);
  ASSERT_TRUE(d.observable) << what;
  ASSERT_TRUE(s.position_observable) << what;
  const double cov_scale = d.covariance.norm();
  EXPECT_LT((s.covariance - d.covariance).norm(), 1e-7 * cov_scale) << what;
  const Eigen::Matrix3d P = w.G * w.Hinv * w.G.transpose();
  EXPECT_LT((s.separation_covariance - (d.covariance - P)).norm(), 1e-7 * cov_scale) << what;
  EXPECT_LT((s.separation - d.separation).norm(), 1e-7 * (1.0 + d.separation.norm())) << what;
  // A removal that changes nothing would make this comparison empty.
  EXPECT_GT((d.covariance - P).trace(), 1e-6 * P.trace()) << what;
}


void expectMatches(const imgiv::integrity::testing::ToyWindow& w, const FusedAnalysis& fa, const std::vector<int>& rows,
                   const char* what) {
  ASSERT_FALSE(rows.empty()) << what;
  const DenseSub d = denseResolve(w, rows);
  for (const SubSolutionMethod method : {SubSolutionMethod::kWoodbury, SubSolutionMethod::kRefactorize})
    expectMatchesBy(w, fa, rows, method, d, what);
}

}  // namespace

TEST(SolutionSeparation, SubSolutionsEqualADenseResolveWithoutTheRows) {
  for (const unsigned seed : {3u, 17u, 29u}) {
    auto w = imgiv::integrity::testing::makeToyWindow(5, 4, seed);
    FusedAnalysis fa(*w->marginals, w->G);
    const auto& info = w->system->rowInfo();
    expectMatches(*w, fa, fa.rowsOf(SensorBlock::kGnss, [](int, const RowInfo& i) { return i.id == 102; }),
                  "one satellite over the window");
    std::vector<int> epoch_vision;  // the vision rows of the newest state's factors
    const std::vector<int> vision = fa.rowsOf(SensorBlock::kVision);
    epoch_vision.assign(vision.end() - 2 * 4, vision.end());
    expectMatches(*w, fa, epoch_vision, "one epoch's vision rows");
    expectMatches(*w, fa, vision, "every vision row (landmarks then free)");
    expectMatches(*w, fa, fa.rowsOf(SensorBlock::kGnss), "every GNSS row");
    EXPECT_EQ(info.size(), static_cast<std::size_t>(w->A.rows()));
    // The vision block with each satellite in turn: one reduced factorization, a downdate each.
    std::vector<std::vector<int>> satellites;
    for (int id = 100; id < 106; ++id)
      satellites.push_back(fa.rowsOf(SensorBlock::kGnss, [id](int, const RowInfo& i) { return i.id == id; }));
    const std::vector<SubSolution> subs = subSolutions(fa, vision, satellites);
    ASSERT_EQ(subs.size(), satellites.size());
    const Eigen::Matrix3d P = w->G * w->Hinv * w->G.transpose();
    for (std::size_t j = 0; j < satellites.size(); ++j) {
      std::vector<int> both = vision;
      both.insert(both.end(), satellites[j].begin(), satellites[j].end());
      const DenseSub d = denseResolve(*w, both);
      ASSERT_TRUE(d.observable && subs[j].position_observable) << j;
      // The extra rows' S̃ comes from an unrefined solve of the ε-regularized H_O: 1e-12 of its
      // diagonal times its conditioning, 1.6e-6 relative here.
      EXPECT_LT((subs[j].covariance - d.covariance).norm(), 1e-5 * d.covariance.norm()) << j;
      EXPECT_LT((subs[j].separation_covariance - (d.covariance - P)).norm(), 1e-5 * d.covariance.norm()) << j;
      EXPECT_LT((subs[j].separation - d.separation).norm(), 1e-5 * (1.0 + d.separation.norm())) << j;
    }
    EXPECT_THROW(subSolutions(fa, vision, {{vision.front()}}), std::invalid_argument);
  }
}

TEST(SolutionSeparation, SatellitePairsEqualADenseResolveWithoutBothSatellites) {
  for (const unsigned seed : {5u, 23u}) {
    auto w = imgiv::integrity::testing::makeToyWindow(5, 4, seed);
    FusedAnalysis fa(*w->marginals, w->G);
    std::vector<std::vector<int>> satellites;
    for (int id = 100; id < 106; ++id)
      satellites.push_back(fa.rowsOf(SensorBlock::kGnss, [id](int, const RowInfo& i) { return i.id == id; }));
    const GroupSubSolutions subs = groupSubSolutions(fa, satellites, true);
    ASSERT_EQ(subs.single.size(), satellites.size());
    ASSERT_EQ(subs.pairs.size(), satellites.size() * (satellites.size() - 1) / 2);
    EXPECT_TRUE(groupSubSolutions(fa, satellites, false).pairs.empty());
    const Eigen::Matrix3d P = w->G * w->Hinv * w->G.transpose();
    const auto expectDense = [&](const SubSolution& s, const std::vector<int>& rows, const std::string& what) {
      const DenseSub d = denseResolve(*w, rows);
      ASSERT_TRUE(d.observable && s.position_observable) << what;
      EXPECT_GT((d.covariance - P).trace(), 1e-6 * P.trace()) << what;
      EXPECT_LT((s.covariance - d.covariance).norm(), 1e-7 * d.covariance.norm()) << what;
      EXPECT_LT((s.separation_covariance - (d.covariance - P)).norm(), 1e-7 * d.covariance.norm()) << what;
      EXPECT_LT((s.separation - d.separation).norm(), 1e-7 * (1.0 + d.separation.norm())) << what;
    };
    std::size_t k = 0;
    for (std::size_t a = 0; a < satellites.size(); ++a) {
      expectDense(subs.single[a], satellites[a], "satellite " + std::to_string(a));
      for (std::size_t b = a + 1; b < satellites.size(); ++b, ++k) {
        std::vector<int> both = satellites[a];
        both.insert(both.end(), satellites[b].begin(), satellites[b].end());
        expectDense(subs.pairs[k], both, "pair " + std::to_string(a) + "," + std::to_string(b));
        // The pair's fit against min ‖b_O − A_O x‖² and rows_O − rank, densely.
        const auto [A_O, b_O] = imgiv::integrity::testing::withoutRows(*w, both);
        const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A_O);
        const double rss = (b_O - A_O * cod.solve(b_O)).squaredNorm();
        EXPECT_NEAR(subs.pairs[k].chi_square, rss, 1e-7 * (1.0 + rss));
        EXPECT_EQ(subs.pairs[k].dof, static_cast<int>(A_O.rows() - cod.rank()));
      }
    }
    EXPECT_THROW(groupSubSolutions(fa, {satellites[0], {}}, true), std::invalid_argument);
  }
}

TEST(SolutionSeparation, PositionWithoutAnyAbsoluteRowIsNotObservable) {
  auto w = imgiv::integrity::testing::makeToyWindow(4, 3, 11u);
  FusedAnalysis fa(*w->marginals, w->G);
  // The toy's vision rows tie the states to landmarks by Jacobians that are not a pure
  // translation gauge, so they go too: what is left (IMU, Doppler) is relative.
  std::vector<int> rows = fa.rowsOf(SensorBlock::kPrior);
  for (int r : fa.rowsOf(SensorBlock::kVision)) rows.push_back(r);
  // The pseudoranges: the GNSS rows that read a position (the Doppler rows read the velocity only).
  for (int r : fa.rowsOf(SensorBlock::kGnss))
    for (const Key x : w->states) {
      const int off = w->system->blockOffset(w->system->blockIndex(x));
      if (w->A.row(r).segment(off, 3).norm() > 0) rows.push_back(r);
    }
  ASSERT_FALSE(denseResolve(*w, rows).observable);
  EXPECT_FALSE(subSolution(fa, rows, SubSolutionMethod::kWoodbury).position_observable);
  EXPECT_FALSE(subSolution(fa, rows, SubSolutionMethod::kRefactorize).position_observable);
  EXPECT_THROW(subSolution(fa, {-1}), std::out_of_range);
}

// ---- The protection level (separation_protection_level.h) ----

namespace {

double upperTail(double x) { return 0.5 * std::erfc(x / std::sqrt(2.0)); }

SeparationMode modeWith(double prior, double sigma_sub, double sigma_ss) {
  SeparationMode m;
  m.prior = prior;
  m.sub.position_observable = true;
  m.sub.covariance = Eigen::Matrix3d::Identity() * sigma_sub * sigma_sub;
  m.sub.separation_covariance = Eigen::Matrix3d::Identity() * sigma_ss * sigma_ss;
  return m;
}

}  // namespace

TEST(SeparationProtectionLevel, MatchesClosedFormsAndSolvesItsEquation) {
  const Eigen::Vector3d sigma0(0.8, 1.1, 2.0);
  const SeparationRisk risk{2e-6, 1e-6, 4e-6, 2e-6};
  // No mode with a prior: PL_q = σ_0,q Q⁻¹(P_HMI,q / 2), Q⁻¹ found here by bisection on erfc.
  auto inverseTail = [](double p) {
    double lo = 0.0, hi = 40.0;
    for (int i = 0; i < 200; ++i) ((upperTail(0.5 * (lo + hi)) > p) ? lo : hi) = 0.5 * (lo + hi);
    return 0.5 * (lo + hi);
  };
  const SeparationLevels ff = separationProtectionLevels(sigma0, {modeWith(0.0, 3.0, 2.0)}, risk, 10.0);
  EXPECT_NEAR(ff.pl_axes.x(), sigma0.x() * inverseTail(risk.p_hmi_h / 4.0), 1e-4);
  EXPECT_NEAR(ff.pl_axes.z(), sigma0.z() * inverseTail(risk.p_hmi_v / 2.0), 1e-4);
  EXPECT_NEAR(ff.hpl, std::hypot(ff.pl_axes.x(), ff.pl_axes.y()), 1e-12);
  // Thresholds: K_fa σ_ss with K_fa,H = Q⁻¹(P_FA,H / 4 / N), K_fa,V = Q⁻¹(P_FA,V / 2 / N).
  std::vector<SeparationMode> modes{modeWith(1e-3, 3.0, 2.0), modeWith(5e-4, 1.5, 0.9)};
  const SeparationLevels l = separationProtectionLevels(sigma0, modes, risk, 10.0, 20.0);
  EXPECT_NEAR(l.thresholds[1].x(), 0.9 * inverseTail(risk.p_fa_h / 4.0 / 2.0), 1e-6);
  EXPECT_NEAR(l.thresholds[0].z(), 2.0 * inverseTail(risk.p_fa_v / 2.0 / 2.0), 1e-6);
  // The level solves the equation: its risk is at the target and a level 1 mm lower exceeds it.
  for (int q = 0; q < 3; ++q) {
    const double target = q < 2 ? risk.p_hmi_h / 2.0 : risk.p_hmi_v;
    auto at = [&](double pl) {  // the equation's left side, written out here
      double r = 2.0 * upperTail(pl / sigma0(q));
      for (std::size_t k = 0; k < modes.size(); ++k)
        r += 2.0 * modes[k].prior * upperTail((pl - l.thresholds[k](q)) / std::sqrt(modes[k].sub.covariance(q, q)));
      return r;
    };
    EXPECT_LE(at(l.pl_axes(q)), target * (1.0 + 1e-9)) << q;
    EXPECT_GT(at(l.pl_axes(q) - 1e-3), target) << q;
    EXPECT_NEAR(separationIntegrityRisk(l.pl_axes(q), q, sigma0, modes, l.thresholds), at(l.pl_axes(q)), 1e-15);
  }
  // A mode the window cannot solve without makes the level infinite.
  modes[1].sub.position_observable = false;
  EXPECT_TRUE(std::isinf(separationProtectionLevels(sigma0, modes, risk, 10.0).hpl));
  EXPECT_THROW(separationProtectionLevels(sigma0, modes, {0.0, 1e-6, 1e-6, 1e-6}, 10.0), std::invalid_argument);
}

// Monte Carlo on the toy window (linear: every estimate is a linear map of the whitened noise
// plus the fault), at risks large enough to count: the HMI events per axis (|error| > PL_q
// and no separation beyond its threshold) against the closed forms the level rests on,
// P(|x̂_q − x_q| > PL_q) = 2 Q(PL_q / σ_0,q) without a fault, and, with one satellite biased
// along its rows, at most P(|x̂_k,q − x_q| > PL_q − T_k,q) = 2 Q((PL_q − T_k,q) / σ_k,q), the
// sub-solution without it being fault-free; plus a binomial allowance of 4 standard deviations.
TEST(SeparationProtectionLevel, BoundsTheErrorOfABiasedSatelliteInMonteCarlo) {
  auto w = imgiv::integrity::testing::makeToyWindow(4, 2, 5u);
  FusedAnalysis fa(*w->marginals, w->G);
  const std::vector<int> sats{100, 101, 102, 103, 104, 105};
  std::vector<std::vector<int>> rows_of;
  std::vector<SeparationMode> modes;
  std::vector<Eigen::MatrixXd> maps;  // G x̂_k as a map of the whitened measurements
  for (int id : sats) {
    rows_of.push_back(fa.rowsOf(SensorBlock::kGnss, [id](int, const RowInfo& i) { return i.id == id; }));
    SeparationMode m;
    m.prior = 0.05;
    m.sub = subSolution(fa, rows_of.back());
    modes.push_back(m);
    Eigen::MatrixXd A_O = w->A;
    for (int r : rows_of.back()) A_O.row(r).setZero();
    maps.push_back(w->G * (A_O.transpose() * A_O).inverse() * A_O.transpose());
  }
  const Eigen::MatrixXd full = w->G * w->Hinv * w->A.transpose();
  const SeparationRisk risk{0.1, 0.05, 0.05, 0.05};
  const Eigen::Vector3d sigma0 = fa.positionSigma();
  const SeparationLevels l = separationProtectionLevels(sigma0, modes, risk, 1e9, 1e9);
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  const int samples = 20000;
  for (const double bias_sigmas : {0.0, 1.0, 2.0, 3.0, 5.0}) {
    for (std::size_t j = 0; j < sats.size(); j += 2) {
      Eigen::Vector3i hmi = Eigen::Vector3i::Zero();
      for (int s = 0; s < samples; ++s) {
        Eigen::VectorXd y(w->A.rows());
        for (Eigen::Index i = 0; i < y.size(); ++i) y(i) = n01(rng);
        for (int r : rows_of[j]) y(r) += bias_sigmas;  // a bias of that many σ on each row
        const Eigen::Vector3d err = full * y;
        bool detected = false;
        for (std::size_t k = 0; k < modes.size() && !detected; ++k)
          detected = ((maps[k] - full) * y).cwiseAbs().cwiseQuotient(l.thresholds[k]).maxCoeff() > 1.0;
        for (int q = 0; q < 3; ++q) hmi(q) += !detected && std::abs(err(q)) > l.pl_axes(q);
      }
      for (int q = 0; q < 3; ++q) {
        const double s_j = std::sqrt(modes[j].sub.covariance(q, q));
        const double p = bias_sigmas == 0.0 ? 2.0 * upperTail(l.pl_axes(q) / sigma0(q))
                                            : 2.0 * upperTail((l.pl_axes(q) - l.thresholds[j](q)) / s_j);
        EXPECT_LE(hmi(q), p * samples + 4.0 * std::sqrt(p * samples) + 1.0)
            << "satellite " << sats[j] << ", bias " << bias_sigmas << " σ, axis " << q;
      }
    }
  }
  // Without a fault the counts sit at their closed form (290, 19, 102 against 278, 18, 100 on
  // satellite 100's run), so a wrong σ_0 would show; the level's equation is checked above.
}
