// The selected inverse by runs of columns (nested supernodes and runs of independent scalar
// columns), the leverages read in place from it (selectedInverseRowForms), and the products of
// A with several columns at once, and products with sub-blocks of Σ read in place
// (selectedInverseMultiply), all against dense linear algebra on a problem built so that
// every path is taken: scalar landmarks seen by the same few keyframe sets (independent runs
// once the landmarks are ordered first), 3-dim position and attitude blocks and 1-dim clocks
// (nested runs), and factors of 1, 2 and 5 rows.
#include <algorithm>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core_test_problems.h"
#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/selected_inverse.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/core/vector_isa.h"

using namespace imgiv;
using namespace imgiv::testing;

namespace {

struct RunsProblem {
  FactorGraph graph;
  Values values;
  std::vector<Key> landmarks, states;
};

// An r × c matrix of normal entries drawn row by row.
Eigen::MatrixXd randomMatrix(std::mt19937& rng, std::normal_distribution<double>& normal, int r, int c) {
  Eigen::MatrixXd M(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) M(i, j) = normal(rng);
  return M;
}

// reversed_landmark_keys: the landmark factors take their keys in the reverse order (with their
// Jacobian blocks): the same H and rows, from factors whose blocks come in another order.
RunsProblem makeRunsProblem(unsigned seed, bool reversed_landmark_keys = false) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&](int r, int c) { return randomMatrix(rng, normal, r, c); };
  RunsProblem p;
  const int frames = 8;
  auto P = [](int s) { return Symbol('p', s); };
  auto Q = [](int s) { return Symbol('q', s); };
  auto C = [](int s) { return Symbol('c', s); };
  for (int s = 0; s < frames; ++s) {
    insertZeroVector(p.values, P(s), 3);
    insertZeroVector(p.values, Q(s), 3);
    insertZeroVector(p.values, C(s), 1);
    p.states.insert(p.states.end(), {P(s), Q(s), C(s)});
  }
  p.graph.emplace<LinearFactor>(std::vector<Key>{P(0), Q(0)},
                                std::vector<Eigen::MatrixXd>{random(6, 3) + Eigen::MatrixXd::Identity(6, 3) * 4.0,
                                                             random(6, 3)},
                                random(6, 1).col(0), NoiseModel::Isotropic(6, 1.0), SensorBlock::kPrior, 0);
  // 5-row odometry between consecutive frames (a factor of more than two rows).
  for (int s = 0; s + 1 < frames; ++s)
    p.graph.emplace<LinearFactor>(std::vector<Key>{P(s), Q(s), P(s + 1), Q(s + 1)},
                                  std::vector<Eigen::MatrixXd>{random(5, 3), random(5, 3), random(5, 3), random(5, 3)},
                                  random(5, 1).col(0), NoiseModel::Isotropic(5, 0.5), SensorBlock::kImu, s);
  // 1-row ranges on position and clock, 4 per frame.
  for (int s = 0; s < frames; ++s)
    for (int k = 0; k < 4; ++k)
      p.graph.emplace<LinearFactor>(std::vector<Key>{C(s), P(s)}, std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Ones(1, 1), random(1, 3)},
                                    random(1, 1).col(0), NoiseModel::Isotropic(1, 2.0), SensorBlock::kGnss, s);
  // Scalar landmarks, each seen by one of four frame sets: landmarks of one set share their
  // rows in L when ordered first.
  const std::vector<std::vector<int>> sets{{0, 1, 2}, {1, 2, 3, 4}, {3, 5, 7}, {2, 4, 6, 7}};
  for (int l = 0; l < 60; ++l) {
    const Key lk = Symbol('l', l);
    insertZeroVector(p.values, lk, 1);
    p.landmarks.push_back(lk);
    for (int s : sets[l % sets.size()]) {
      std::vector<Key> keys{Q(s), lk, P(s)};
      std::vector<Eigen::MatrixXd> blocks{random(2, 3), random(2, 1), random(2, 3)};
      if (reversed_landmark_keys) {
        std::reverse(keys.begin(), keys.end());
        std::reverse(blocks.begin(), blocks.end());
      }
      p.graph.emplace<LinearFactor>(keys, blocks, random(2, 1).col(0), NoiseModel::Isotropic(2, 1.0), SensorBlock::kVision, l);
    }
  }
  return p;
}

class SelectedInverseRuns : public ::testing::Test {
 protected:
  void SetUp() override {
    p_ = makeRunsProblem(7);
    system_ = std::make_unique<SparseLinearSystem>(p_.graph, p_.values);
    system_->linearize(p_.values);
    A_ = system_->denseJacobian();
    Sigma_ = (A_.transpose() * A_).inverse();
    for (Key l : p_.landmarks) landmarks_first_.groups[l] = 0;
    for (Key s : p_.states) landmarks_first_.groups[s] = 1;
  }
  // Every entry of the selected inverse from elimination position `from` on against dense.
  int expectPatternEqualsDense(const SelectedInverse& sel, int from) const {
    return expectPatternEquals(sel, from, Sigma_);
  }
  int expectPatternEquals(const SelectedInverse& sel, int from, const Eigen::MatrixXd& Sigma) const {
    const CholmodFactorization& chol = sel.factorization();
    int checked = 0;
    const int n = system_->dimension();
    for (int j = 0; j < n; ++j)
      for (int i = j; i < n; ++i)
        if (sel.inPattern(i, j) && std::min(chol.eliminationPosition(i), chol.eliminationPosition(j)) >= from) {
          EXPECT_NEAR(sel.entry(i, j), Sigma(i, j), 1e-10 * std::sqrt(Sigma(i, i) * Sigma(j, j)))
              << "(" << i << ", " << j << ")";
          ++checked;
        }
    return checked;
  }
  RunsProblem p_;
  std::unique_ptr<SparseLinearSystem> system_;
  Eigen::MatrixXd A_, Sigma_;
  OrderingConstraints landmarks_first_;
};

}  // namespace

TEST_F(SelectedInverseRuns, LandmarksFirstTakeTheIndependentAndNestedRunsAndEqualDense) {
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_, landmarks_first_);
  chol.factorize(*system_);
  sel.compute();
  const auto& stats = sel.stats();
  // 60 landmarks in 4 runs of identical rows, the 8 × 7 state columns in nested runs.
  EXPECT_EQ(stats.independent_columns, 60);
  EXPECT_GT(stats.nested_columns, 0);
  EXPECT_EQ(stats.dense_columns + stats.nested_columns + stats.independent_columns + stats.scalar_columns,
            system_->dimension());
  EXPECT_EQ(expectPatternEqualsDense(sel, 0), chol.factorNonZeros());
}

// The runs' dense products (W = Σ_RR L_RJ) have AVX and AVX-512 versions, chosen at run time;
// they and the baseline round every product and sum alike, so the whole selected inverse has the
// same bits under all (and equals dense). The runs here have 18-24 rows and 15 columns: full
// tiles and the tails of every version (AVX-512: a panel of 16 rows, one of 8, then AVX's).
TEST_F(SelectedInverseRuns, SelectedInverseHasTheSameBitsUnderEveryVectorIsa) {
  const VectorIsa supported = supportedVectorIsa();
  if (supported == VectorIsa::kBaseline) GTEST_SKIP() << "this CPU (or build) has only the baseline kernels";
  for (bool first : {true, false}) {
    CholmodFactorization chol;
    SelectedInverse sel(chol);
    if (first) chol.analyze(*system_, landmarks_first_);
    else chol.analyze(*system_);
    chol.factorize(*system_);
    auto entries = [&](VectorIsa isa) {
      EXPECT_EQ(setVectorIsa(isa), isa);
      sel.compute();
      std::vector<double> out;
      const int n = system_->dimension();
      for (int j = 0; j < n; ++j)
        for (int i = j; i < n; ++i)
          if (sel.inPattern(i, j)) out.push_back(sel.entry(i, j));
      return out;
    };
    const std::vector<double> base = entries(VectorIsa::kBaseline);
    EXPECT_EQ(expectPatternEqualsDense(sel, 0), chol.factorNonZeros());
    for (VectorIsa isa : {VectorIsa::kAvx, VectorIsa::kAvx512}) {
      if (isa > supported) continue;
      const std::vector<double> vec = entries(isa);
      EXPECT_GT(sel.stats().nested_columns + sel.stats().independent_columns, 0);
      ASSERT_EQ(vec.size(), base.size());
      std::size_t differing = 0;
      for (std::size_t e = 0; e < base.size(); ++e) differing += vec[e] != base[e];
      EXPECT_EQ(differing, 0u) << (first ? "landmarks first, " : "default ordering, ") << toString(isa);
    }
  }
  setVectorIsa(supported);
}

TEST_F(SelectedInverseRuns, DefaultOrderingEqualsDense) {
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_);
  chol.factorize(*system_);
  sel.compute();
  EXPECT_EQ(expectPatternEqualsDense(sel, 0), chol.factorNonZeros());
}

TEST_F(SelectedInverseRuns, RecursionStartingInsideARunEqualsDense) {
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_, landmarks_first_);
  chol.factorize(*system_);
  // Position 70: past the 60 landmarks, inside the state columns; 30: inside a landmark run.
  for (int from : {70, 30}) {
    sel.compute(from);
    EXPECT_EQ(sel.from(), from);
    EXPECT_GT(expectPatternEqualsDense(sel, from), 0);
  }
}

TEST_F(SelectedInverseRuns, RowFormsOfEveryFactorEqualDenseInAnyBlockOrder) {
  for (bool first : {true, false}) {
    CholmodFactorization chol;
    SelectedInverse sel(chol);
    if (first) chol.analyze(*system_, landmarks_first_);
    else chol.analyze(*system_);
    chol.factorize(*system_);
    EXPECT_THROW(sel.rowForms(nullptr, 0, nullptr, 0, nullptr), std::logic_error);
    sel.compute();
    const Eigen::VectorXd h_dense = (A_ * Sigma_ * A_.transpose()).diagonal();
    for (int i = 0; i < static_cast<int>(system_->factorHandles().size()); ++i) {
      const LinearizedFactor& lin = system_->linearizedFactor(i);
      const std::span<const int> blocks = system_->factorBlocks(i);
      const int m = static_cast<int>(lin.b.size());
      // The factor's block order, then reversed: the forms do not depend on it.
      for (bool reversed : {false, true}) {
        std::vector<int> order(blocks.begin(), blocks.end());
        std::vector<const double*> A;
        for (const Eigen::MatrixXd& Aa : lin.A) A.push_back(Aa.data());
        if (reversed) {
          std::reverse(order.begin(), order.end());
          std::reverse(A.begin(), A.end());
        }
        std::vector<double> h(m, -1.0);
        sel.rowForms(order.data(), static_cast<int>(order.size()), A.data(), m, h.data());
        for (int r = 0; r < m; ++r)
          ASSERT_NEAR(h[r], h_dense[system_->factorRowOffset(i) + r], 1e-10 * std::max(h_dense[system_->factorRowOffset(i) + r], 1e-3))
              << "factor " << i << " row " << r << (reversed ? " reversed" : "");
      }
    }
    Marginals marginals(*system_, sel);
    EXPECT_LT((marginals.leverages() - h_dense).norm(), 1e-10 * h_dense.norm());
  }
}

// factorRowForms (Marginals::leverages) works out each factor's block order and pair starts once
// per analysis and system. Refactorized with other values (H plus a diagonal shift), the
// selected inverse (its dense trailing block included) and the forms follow the new values; a
// new system built in the same place, with the same structure (so no new analysis) but factors
// whose keys come in another order, does not reuse the old block orders.
TEST_F(SelectedInverseRuns, FactorRowFormsFollowTheValuesAndTheSystem) {
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_, landmarks_first_);
  chol.factorize(*system_);
  sel.compute();
  EXPECT_GE(sel.stats().dense_columns, 16);  // the dense trailing block is taken
  const Eigen::VectorXd h_dense = (A_ * Sigma_ * A_.transpose()).diagonal();
  Eigen::VectorXd h = Eigen::VectorXd::Zero(system_->rows());
  sel.factorRowForms(*system_, h.data());
  EXPECT_LT((h - h_dense).norm(), 1e-10 * h_dense.norm());

  const int n = system_->dimension();
  std::vector<double> shifted = system_->hessianValues();
  Eigen::MatrixXd H2 = A_.transpose() * A_;
  for (int c = 0; c < n; ++c) {
    shifted[static_cast<std::size_t>(system_->diagonalPositions()[c])] += 0.5 + 0.1 * c;
    H2(c, c) += 0.5 + 0.1 * c;
  }
  chol.factorize(*system_, shifted);
  sel.compute();
  const Eigen::MatrixXd Sigma2 = H2.inverse();
  EXPECT_EQ(expectPatternEquals(sel, 0, Sigma2), chol.factorNonZeros());
  const Eigen::VectorXd h2_dense = (A_ * Sigma2 * A_.transpose()).diagonal();
  sel.factorRowForms(*system_, h.data());
  EXPECT_LT((h - h2_dense).norm(), 1e-10 * h2_dense.norm());
  EXPECT_GT((h2_dense - h_dense).norm(), 1e-3 * h_dense.norm());  // the shift changed them

  std::optional<SparseLinearSystem> other;
  for (bool reversed : {false, true}) {
    const RunsProblem q = makeRunsProblem(7, reversed);
    other.emplace(q.graph, q.values);  // in the same place as the last one
    other->linearize(q.values);
    ASSERT_EQ(other->rows(), system_->rows());
    EXPECT_FALSE(chol.prepare(*other, landmarks_first_)) << "the same structure: no new analysis";
    chol.factorize(*other);
    sel.compute();
    h.setZero();
    sel.factorRowForms(*other, h.data());
    EXPECT_LT((h - h_dense).norm(), 1e-10 * h_dense.norm()) << (reversed ? "reversed keys" : "same keys");
  }
}

// selectedInverseFactorGram: A_F Σ_FF A_Fᵀ of every factor (1, 2 and 5 rows; 2 to 4 blocks)
// against dense, its diagonal equal to the row forms, and the same bits under every vector ISA.
TEST_F(SelectedInverseRuns, FactorGramEqualsDenseAndHasTheSameBitsUnderEveryVectorIsa) {
  const VectorIsa supported = supportedVectorIsa();
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_, landmarks_first_);
  chol.factorize(*system_);
  sel.compute();
  const Eigen::MatrixXd hat = A_ * Sigma_ * A_.transpose();
  for (int i = 0; i < static_cast<int>(system_->factorHandles().size()); ++i) {
    const LinearizedFactor& lin = system_->linearizedFactor(i);
    const std::span<const int> blocks = system_->factorBlocks(i);
    const int m = static_cast<int>(lin.b.size()), r0 = system_->factorRowOffset(i);
    std::vector<const double*> A;
    for (const Eigen::MatrixXd& Aa : lin.A) A.push_back(Aa.data());
    auto gram = [&](VectorIsa isa) {
      setVectorIsa(isa);
      Eigen::MatrixXd G(m, m);
      sel.factorGram(blocks.data(), static_cast<int>(blocks.size()), A.data(), m, G.data());
      return G;
    };
    const Eigen::MatrixXd base = gram(VectorIsa::kBaseline);
    EXPECT_LT((base - hat.block(r0, r0, m, m)).norm(), 1e-10 * std::max(hat.block(r0, r0, m, m).norm(), 1e-3))
        << "factor " << i;
    std::vector<double> h(m);
    sel.rowForms(blocks.data(), static_cast<int>(blocks.size()), A.data(), m, h.data());
    for (int r = 0; r < m; ++r) EXPECT_NEAR(base(r, r), h[r], 1e-12 * std::max(h[r], 1e-3)) << "factor " << i;
    for (VectorIsa isa : {VectorIsa::kAvx, VectorIsa::kAvx512}) {
      if (isa <= supported) {
        EXPECT_TRUE(gram(isa) == base) << "factor " << i << ", " << toString(isa);
      }
    }
  }
  setVectorIsa(supported);
}

TEST_F(SelectedInverseRuns, RowFormsRefuseBlocksBeforeTheComputedPart) {
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_, landmarks_first_);
  chol.factorize(*system_);
  sel.compute(60);  // the states only
  const int i = [&] {
    for (int f = 0; f < static_cast<int>(system_->factorHandles().size()); ++f)
      if (system_->linearizedFactor(f).b.size() == 2) return f;  // a landmark's factor
    return -1;
  }();
  ASSERT_GE(i, 0);
  const LinearizedFactor& lin = system_->linearizedFactor(i);
  std::vector<const double*> A;
  for (const Eigen::MatrixXd& Aa : lin.A) A.push_back(Aa.data());
  double h[2];
  EXPECT_THROW(sel.rowForms(system_->factorBlocks(i).data(), 3, A.data(), 2, h), std::out_of_range);
}

// selectedInverseMultiply: y_b += Σ_ba x_a for every pair of blocks the pattern holds, against the
// dense H⁻¹ x, for each factor's blocks as `from` (a factor's own blocks always pair) and, as
// `to`, every block that pairs with all of them; pairs outside the pattern are refused.
TEST_F(SelectedInverseRuns, SelectedInverseMultiplyEqualsDenseOnThePattern) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (bool first : {true, false}) {
    CholmodFactorization chol;
    SelectedInverse sel(chol);
    if (first) chol.analyze(*system_, landmarks_first_);
    else chol.analyze(*system_);
    chol.factorize(*system_);
    EXPECT_FALSE(sel.hasBlockPair(0, 0));  // nothing computed yet
    sel.compute();
    const int n = system_->dimension(), nb = system_->numBlocks();
    int refused = 0, products = 0;
    for (int i = 0; i < static_cast<int>(system_->factorHandles().size()); ++i) {
      const std::span<const int> from = system_->factorBlocks(i);
      std::vector<int> to;
      for (int b = 0; b < nb; ++b) {
        bool all = true;
        for (int a : from) all = all && sel.hasBlockPair(a, b);
        if (all) to.push_back(b);
        else if (refused < 3) {
          std::vector<int> one{b};
          Eigen::VectorXd x = Eigen::VectorXd::Zero(n), y = Eigen::VectorXd::Zero(n);
          EXPECT_THROW(sel.multiply(from, one, x.data(), y.data()), std::out_of_range);
          ++refused;
        }
      }
      for (int a : from) EXPECT_NE(std::find(to.begin(), to.end(), a), to.end());
      Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
      for (int a : from)
        for (int c = 0; c < system_->blockDim(a); ++c) x[system_->blockOffset(a) + c] = normal(rng);
      Eigen::VectorXd y = Eigen::VectorXd::Constant(n, 0.5);  // it adds to y
      sel.multiply(from, to, x.data(), y.data());
      const Eigen::VectorXd dense = Sigma_ * x;
      for (int b : to)
        for (int c = 0; c < system_->blockDim(b); ++c) {
          const int col = system_->blockOffset(b) + c;
          ASSERT_NEAR(y[col] - 0.5, dense[col], 1e-10 * (1.0 + dense.norm())) << "factor " << i << " block " << b;
        }
      ++products;
    }
    EXPECT_GT(products, 0);
    EXPECT_GT(refused, 0);
  }
}

TEST_F(SelectedInverseRuns, JacobianTimesSeveralColumnsEqualsDense) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int k : {1, 2, 3, 4, 5, 16}) {
    Eigen::MatrixXd X(system_->dimension(), k);
    for (int i = 0; i < X.rows(); ++i)
      for (int j = 0; j < k; ++j) X(i, j) = normal(rng);
    const Eigen::MatrixXd Y = system_->applyJacobianToColumns(X);
    EXPECT_LT((Y - A_ * X).norm(), 1e-13 * (A_ * X).norm()) << "k = " << k;
    // Each column is exactly the single-column product.
    for (int j = 0; j < k; ++j) EXPECT_EQ(Y.col(j), system_->applyJacobian(X.col(j))) << "k = " << k << ", column " << j;
  }
}

TEST(SelectedInverseRowForms, AFactorOfManyBlocksAsAMarginalizationPriorEqualsDense) {
  // 40 scalar and 3-dim variables, all in one 12-row factor (the shape of a marginalization
  // prior over a window), plus a prior on each so that H is regular.
  std::mt19937 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  FactorGraph graph;
  Values values;
  std::vector<Key> keys;
  std::vector<Eigen::MatrixXd> blocks;
  for (int v = 0; v < 40; ++v) {
    const Key k = Symbol('v', v);
    const int d = v % 2 == 0 ? 1 : 3;
    insertZeroVector(values, k, d);
    keys.push_back(k);
    Eigen::MatrixXd J(12, d);
    for (int i = 0; i < J.size(); ++i) J.data()[i] = normal(rng);
    blocks.push_back(J);
    graph.emplace<LinearFactor>(std::vector<Key>{k}, std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(d, d)},
                                Eigen::VectorXd::Zero(d), NoiseModel::Isotropic(d, 1.0), SensorBlock::kPrior, v);
  }
  graph.emplace<LinearFactor>(keys, blocks, Eigen::VectorXd::Zero(12), NoiseModel::Isotropic(12, 0.5), SensorBlock::kPrior, 99);
  SparseLinearSystem system(graph, values);
  system.linearize(values);
  const Eigen::MatrixXd A = system.denseJacobian();
  const Eigen::VectorXd h_dense = (A * (A.transpose() * A).inverse() * A.transpose()).diagonal();
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(system);
  chol.factorize(system);
  Marginals marginals(system, chol);
  const Eigen::VectorXd h = marginals.leverages();
  EXPECT_LT((h - h_dense).norm(), 1e-10 * h_dense.norm());
}

// The dense trailing block (every column holding every row below it) is inverted in panels of
// 16 columns from the last, each a nested run whose rows below are the rest of the block. Blocks
// of 16, 17, 31, 32, 33 and 50 columns (one panel, a panel and one column, ...), after scalar
// landmarks that the block's variables all see: against dense, and the same bits under every
// vector ISA.
TEST(SelectedInverseDenseBlock, PanelsOfEverySizeEqualDenseAndHaveTheSameBitsUnderEveryVectorIsa) {
  const VectorIsa supported = supportedVectorIsa();
  for (int dense : {16, 17, 31, 32, 33, 50}) {
    std::mt19937 rng(static_cast<unsigned>(dense));
    std::normal_distribution<double> normal;
    auto random = [&](int r, int c) { return randomMatrix(rng, normal, r, c); };
    FactorGraph graph;
    Values values;
    OrderingConstraints landmarks_first;
    std::vector<Key> states;
    for (int s = 0; s < dense; ++s) {
      states.push_back(Symbol('x', s));
      insertZeroVector(values, states.back(), 1);
      landmarks_first.groups[states.back()] = 1;
    }
    // One factor on every state (a dense block), of more rows than states.
    std::vector<Eigen::MatrixXd> blocks;
    for (int s = 0; s < dense; ++s) {
      blocks.push_back(random(dense + 3, 1));
      blocks.back()(s, 0) += 3.0;  // well conditioned
    }
    graph.emplace<LinearFactor>(states, blocks, random(dense + 3, 1).col(0), NoiseModel::Isotropic(dense + 3, 1.0),
                                SensorBlock::kPrior, 0);
    for (int l = 0; l < 12; ++l) {
      const Key lk = Symbol('l', l);
      insertZeroVector(values, lk, 1);
      landmarks_first.groups[lk] = 0;
      for (int s = l % 3; s < dense; s += 5)
        graph.emplace<LinearFactor>(std::vector<Key>{lk, states[static_cast<std::size_t>(s)]},
                                    std::vector<Eigen::MatrixXd>{random(2, 1), random(2, 1)}, random(2, 1).col(0),
                                    NoiseModel::Isotropic(2, 1.0), SensorBlock::kVision, l);
    }
    SparseLinearSystem system(graph, values);
    system.linearize(values);
    const Eigen::MatrixXd A = system.denseJacobian();
    const Eigen::MatrixXd Sigma = (A.transpose() * A).inverse();
    CholmodFactorization chol;
    SelectedInverse sel(chol);
    chol.analyze(system, landmarks_first);
    chol.factorize(system);
    auto entries = [&](VectorIsa isa) {
      EXPECT_EQ(setVectorIsa(isa), isa);
      sel.compute();
      std::vector<double> out;
      const int n = system.dimension();
      for (int j = 0; j < n; ++j)
        for (int i = j; i < n; ++i)
          if (sel.inPattern(i, j)) out.push_back(sel.entry(i, j));
      return out;
    };
    const std::vector<double> base = entries(VectorIsa::kBaseline);
    EXPECT_EQ(sel.stats().dense_columns, dense) << dense << " dense columns";
    const int n = system.dimension();
    int checked = 0;
    for (int j = 0; j < n; ++j)
      for (int i = j; i < n; ++i)
        if (sel.inPattern(i, j)) {
          EXPECT_NEAR(sel.entry(i, j), Sigma(i, j), 1e-10 * std::sqrt(Sigma(i, i) * Sigma(j, j)))
              << "(" << i << ", " << j << "), " << dense << " dense columns";
          ++checked;
        }
    EXPECT_EQ(checked, chol.factorNonZeros());
    for (VectorIsa isa : {VectorIsa::kAvx, VectorIsa::kAvx512}) {
      if (isa > supported) continue;
      EXPECT_TRUE(entries(isa) == base) << dense << " dense columns, " << toString(isa);
    }
  }
  setVectorIsa(supported);
}
