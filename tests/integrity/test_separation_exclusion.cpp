// Exclusion by solution separation (separation_exclusion.h) on the toy window with calibrated
// noise (each row's measurement drawn with its own σ) and a step of 10 σ on the pseudoranges of
// one satellite: the separation tests alarm, and the candidate chosen — each satellite, the IMU
// rows, the vision rows — is the faulty satellite; each candidate's χ² and dof against a dense
// re-solve without its rows (RSS of the kept rows, rows − rank(H_O)), also for the candidates
// formed from one reduced factorization (every vision row with each satellite); of several
// consistent candidates (a 2 σ step) the dense argmin of RSS / threshold; without the fault no
// separation alarms.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "imgiv/core/chi_square.h"
#include "imgiv/integrity/separation_exclusion.h"
#include "imgiv/integrity/separation_protection_level.h"
#include "integrity_toy_window.h"

using namespace imgiv;
using namespace imgiv::integrity;
using imgiv::integrity::testing::ToyWindow;

namespace {

// The toy window's factors with measurements z = σ n (+ step_sigmas σ on the pseudoranges of
// satellite faulty_id: the rows of id faulty_id that read the clock), relinearized and factorized.
void redraw(ToyWindow& w, unsigned seed, std::int64_t faulty_id, double step_sigmas) {
  using imgiv::testing::LinearFactor;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  FactorGraph graph;
  for (FactorHandle h : w.system->factorHandles()) {
    const auto* f = dynamic_cast<const LinearFactor*>(w.graph.at(h).get());
    ASSERT_NE(f, nullptr);
    const Eigen::VectorXd& sigma = f->noiseModel().sigmas();
    Eigen::VectorXd z(f->dim());
    for (int i = 0; i < f->dim(); ++i) z(i) = sigma(i) * n01(rng);
    if (f->block() == SensorBlock::kGnss && f->blockId() == faulty_id && f->keys().size() == 2) z += step_sigmas * sigma;
    graph.emplace<LinearFactor>(f->keys(), f->A(), z, NoiseModel::Diagonal(sigma), f->block(), f->blockId());
  }
  w.graph = std::move(graph);
  w.system = std::make_unique<SparseLinearSystem>(w.graph, w.values);
  w.system->linearize(w.values);
  w.chol = std::make_unique<CholmodFactorization>();
  w.chol->analyze(*w.system);
  w.chol->factorize(*w.system);
  w.marginals = std::make_unique<Marginals>(*w.system, *w.chol);
  w.A = w.system->denseJacobian();
  w.b = w.system->whitenedErrors();
}

struct DenseFit {
  double rss = 0.0;
  int dof = 0;
};

// min ‖b_O − A_O x‖² and rows_O − rank(A_OᵀA_O), densely.
DenseFit denseFit(const ToyWindow& w, const std::vector<int>& removed) {
  const auto [A_O, b_O] = imgiv::integrity::testing::withoutRows(w, removed);
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A_O);
  return {(b_O - A_O * cod.solve(b_O)).squaredNorm(), static_cast<int>(A_O.rows()) - static_cast<int>(cod.rank())};
}

void expectFit(const ToyWindow& w, const SubSolution& s, const std::vector<int>& removed, double tol, const char* what) {
  const DenseFit d = denseFit(w, removed);
  ASSERT_TRUE(s.position_observable) << what;
  EXPECT_EQ(s.dof, d.dof) << what;
  EXPECT_NEAR(s.chi_square, d.rss, tol * (1.0 + d.rss)) << what;
}

std::vector<int> rowsOfId(const FusedAnalysis& fa, int id) {
  return fa.rowsOf(SensorBlock::kGnss, [id](int, const RowInfo& i) { return i.id == id; });
}

}  // namespace

TEST(SeparationExclusion, TheFaultySatelliteIsTheConsistentCandidate) {
  const double p_fa = 1e-5;
  for (const unsigned seed : {2u, 9u, 31u})
    for (const int faulty : {100, 103, 105}) {
      auto w = imgiv::integrity::testing::makeToyWindow(5, 4, seed);
      redraw(*w, seed * 7 + static_cast<unsigned>(faulty), faulty, 10.0);
      FusedAnalysis fa(*w->marginals, w->G);
      std::vector<std::vector<int>> removed;
      for (int id = 100; id < 106; ++id) removed.push_back(rowsOfId(fa, id));
      removed.push_back(fa.rowsOf(SensorBlock::kImu));
      removed.push_back(fa.rowsOf(SensorBlock::kVision));
      std::vector<SubSolution> subs;
      std::vector<SeparationMode> modes;
      for (const auto& rows : removed) {
        subs.push_back(subSolution(fa, rows));
        expectFit(*w, subs.back(), rows, 1e-8, "a candidate");
        modes.push_back({1e-4, subs.back()});
      }
      // The all-in-view fit is inconsistent, and a separation test sees it.
      const DenseFit all = denseFit(*w, {});
      ASSERT_GT(all.rss, chiSquareThreshold(p_fa, all.dof)) << seed << " " << faulty;
      const SeparationLevels l = separationProtectionLevels(fa.positionSigma(), modes, {1e-7, 1e-7, p_fa, p_fa}, 1e9);
      EXPECT_TRUE(l.fault_detected) << seed << " " << faulty;
      // The dense choice: the consistent candidate of smallest RSS / threshold.
      int dense_choice = -1;
      double best = INFINITY;
      for (std::size_t k = 0; k < removed.size(); ++k) {
        const DenseFit d = denseFit(*w, removed[k]);
        const double ratio = d.rss / chiSquareThreshold(p_fa, d.dof);
        if (ratio <= 1.0 && ratio < best) best = ratio, dense_choice = static_cast<int>(k);
      }
      EXPECT_EQ(dense_choice, faulty - 100) << seed;
      EXPECT_EQ(consistentCandidate(subs, p_fa), faulty - 100) << seed;
      EXPECT_FALSE(candidateTest(subs[static_cast<std::size_t>((faulty - 100 + 1) % 6)], p_fa).consistent) << seed;
    }
}

// A step small enough that several candidates are consistent: the one taken is the dense
// argmin of RSS / threshold among them.
TEST(SeparationExclusion, OfSeveralConsistentCandidatesTheMostLikelyIsTaken) {
  const double p_fa = 1e-5;
  int several = 0;
  for (const unsigned seed : {2u, 5u, 9u, 31u}) {
    auto w = imgiv::integrity::testing::makeToyWindow(5, 4, seed);
    redraw(*w, seed + 100u, 101, 2.0);
    FusedAnalysis fa(*w->marginals, w->G);
    std::vector<SubSolution> subs;
    int dense_choice = -1, consistent = 0;
    double best = INFINITY;
    for (int id = 100; id < 106; ++id) {
      const std::vector<int> rows = rowsOfId(fa, id);
      subs.push_back(subSolution(fa, rows));
      const DenseFit d = denseFit(*w, rows);
      const double ratio = d.rss / chiSquareThreshold(p_fa, d.dof);
      consistent += ratio <= 1.0;
      if (ratio <= 1.0 && ratio < best) best = ratio, dense_choice = id - 100;
    }
    several += consistent >= 2;
    EXPECT_EQ(consistentCandidate(subs, p_fa), dense_choice) << seed;
  }
  EXPECT_GT(several, 0);  // else the choice among several was not exercised
}

TEST(SeparationExclusion, ReducedCandidatesCarryTheirFitAndNoFaultRaisesNoAlarm) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 13u);
  redraw(*w, 4u, 100, 0.0);
  FusedAnalysis fa(*w->marginals, w->G);
  const std::vector<int> vision = fa.rowsOf(SensorBlock::kVision);
  std::vector<std::vector<int>> satellites;
  for (int id = 100; id < 106; ++id) satellites.push_back(rowsOfId(fa, id));
  const std::vector<SubSolution> subs = subSolutions(fa, vision, satellites);
  std::vector<SeparationMode> modes;
  for (std::size_t j = 0; j < satellites.size(); ++j) {
    std::vector<int> both = vision;
    both.insert(both.end(), satellites[j].begin(), satellites[j].end());
    expectFit(*w, subs[j], both, 1e-6, "vision and a satellite");
    modes.push_back({1e-4, subs[j]});
  }
  for (const auto& rows : satellites) modes.push_back({1e-4, subSolution(fa, rows)});
  EXPECT_FALSE(separationProtectionLevels(fa.positionSigma(), modes, {1e-7, 1e-7, 1e-5, 1e-5}, 1e9).fault_detected);
  // The full window's fit through an empty removal.
  const SubSolution none = subSolution(fa, {});
  const DenseFit d = denseFit(*w, {});
  EXPECT_EQ(none.dof, d.dof);
  EXPECT_NEAR(none.chi_square, d.rss, 1e-8 * (1.0 + d.rss));
}
