// Detection → exclusion → re-solve → re-test on the toy window, with the system rebuilt from
// the remaining factors: a 30σ pseudorange bias on one satellite over the window.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "imgiv/integrity/exclusion.h"
#include "imgiv/integrity/fault_detection.h"
#include "imgiv/integrity/fused_analysis.h"
#include "integrity_toy_window.h"

using namespace imgiv;
using namespace imgiv::integrity;

TEST(Exclusion, FaultySatelliteIsExcludedAndTheTestPasses) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 37);
  // The same factors with consistent measurements (truth 0, z = σ n, n ~ N(0, 1)), and
  // satellite 103's pseudoranges biased by 30σ over the window.
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  FactorGraph graph;
  std::vector<FactorHandle> faulty_truth;
  for (FactorHandle h : w->graph.handles()) {
    const auto* f = dynamic_cast<const imgiv::testing::LinearFactor*>(w->graph.at(h).get());
    ASSERT_NE(f, nullptr);
    const Eigen::VectorXd sigmas = f->noiseModel().sigmas();
    Eigen::VectorXd z(sigmas.size());
    for (Eigen::Index i = 0; i < z.size(); ++i) z[i] = sigmas[i] * normal(rng);
    const bool bad = f->block() == SensorBlock::kGnss && f->blockId() == 103 && f->A()[0].leftCols(3).norm() > 0;
    if (bad) z[0] += 30.0 * sigmas[0];
    const FactorHandle nh = graph.emplace<imgiv::testing::LinearFactor>(f->keys(), f->A(), z, NoiseModel::Diagonal(sigmas),
                                                                         f->block(), f->blockId());
    if (bad) faulty_truth.push_back(nh);
  }
  ASSERT_EQ(faulty_truth.size(), 5u);
  std::vector<FactorHandle> kept = graph.handles();
  std::vector<std::int64_t> excluded_ids;
  for (int iteration = 0; iteration < 4; ++iteration) {
    SparseLinearSystem sys(graph, w->values, kept);
    sys.linearize(w->values);
    CholmodFactorization chol;
    chol.analyze(sys);
    chol.factorize(sys);
    Marginals marginals(sys, chol);
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(3, sys.dimension());
    G.block(0, sys.blockOffset(sys.blockIndex(w->states.back())), 3, 3).setIdentity();
    FusedAnalysis fa(marginals, G);
    const auto rows = fa.rowsOf(SensorBlock::kGnss);
    const BlockTest t = testBlock(SensorBlock::kGnss, rows, fa.residuals(), fa.redundancies(), 1e-3);
    if (!t.failed) break;
    const ExclusionCandidate c = largestNormalizedResidual(rows, fa.residuals(), fa.redundancies(), sys.rowInfo());
    ASSERT_GE(c.row, 0);
    excluded_ids.push_back(c.id);
    const auto remove = factorsOfRows(sys, c.group);
    // The group's rows are exactly the rows of the removed factors.
    int removed_rows = 0;
    for (FactorHandle h : remove) removed_rows += graph.at(h)->dim();
    EXPECT_EQ(removed_rows, static_cast<int>(c.group.size()));
    kept.erase(std::remove_if(kept.begin(), kept.end(),
                              [&](FactorHandle h) { return std::binary_search(remove.begin(), remove.end(), h); }),
               kept.end());
  }
  ASSERT_EQ(excluded_ids.size(), 1u);
  EXPECT_EQ(excluded_ids[0], 103);
  for (FactorHandle h : faulty_truth) EXPECT_EQ(std::count(kept.begin(), kept.end(), h), 0);
}
