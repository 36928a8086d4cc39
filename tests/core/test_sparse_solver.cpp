// The sparse back end against dense linear algebra on random problems of VIO shape:
// solution, covariance blocks (selected inversion and solves), leverages, hat rows, and the
// reuse of the symbolic analysis.
#include <cstdint>
#include <iostream>
#include <memory>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core_test_problems.h"
#include "imgiv/core/cache_aligned.h"
#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/selected_inverse.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/core/vector_isa.h"

using namespace imgiv;
using namespace imgiv::testing;

namespace {

class VioShapedProblem : public ::testing::Test {
 protected:
  // ≥ 500 blocks of sizes 1–15 and ≥ 2000 rows.
  void SetUp() override {
    problem_ = makeVioShapedProblem(60, 460, 42);
    system_ = std::make_unique<SparseLinearSystem>(problem_.graph, problem_.values);
    system_->linearize(problem_.values);
    A_ = system_->denseJacobian();
    b_ = system_->whitenedErrors();
    H_ = A_.transpose() * A_;
    Sigma_ = H_.ldlt().solve(Eigen::MatrixXd::Identity(H_.rows(), H_.cols()));
  }
  RandomProblem problem_;
  std::unique_ptr<SparseLinearSystem> system_;
  Eigen::MatrixXd A_, H_, Sigma_;
  Eigen::VectorXd b_;
};

}  // namespace

TEST_F(VioShapedProblem, HasTheReferenceShape) {
  EXPECT_GE(system_->numBlocks(), 500);
  EXPECT_GE(system_->rows(), 2000);
  int min_dim = 99, max_dim = 0;
  for (int b = 0; b < system_->numBlocks(); ++b) {
    min_dim = std::min(min_dim, system_->blockDim(b));
    max_dim = std::max(max_dim, system_->blockDim(b));
  }
  EXPECT_EQ(min_dim, 1);
  EXPECT_EQ(max_dim, 15);
}

TEST_F(VioShapedProblem, AssembledNormalEquationsEqualDense) {
  EXPECT_LT(relativeError(system_->denseHessian(), H_), 1e-13);
  EXPECT_LT(relativeError(system_->gradient(), A_.transpose() * b_), 1e-13);
  EXPECT_NEAR(system_->cost(), 0.5 * b_.squaredNorm(), 1e-9 * b_.squaredNorm());
}

TEST_F(VioShapedProblem, SolutionEqualsDenseSolve) {
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_);
  chol.factorize(*system_);
  const Eigen::VectorXd x = chol.solve(Eigen::VectorXd(-system_->gradient()));
  const Eigen::VectorXd x_dense = H_.ldlt().solve(-A_.transpose() * b_);
  EXPECT_LT(relativeError(x, x_dense), 1e-9);
  // log det against the dense LDLᵀ.
  const Eigen::VectorXd d = H_.ldlt().vectorD();
  EXPECT_NEAR(chol.logDeterminant(), d.array().log().sum(), 1e-8 * std::abs(d.array().log().sum()));
}

// Several right-hand sides at once (solve(MatrixXd) and the interleaved panel solve behind it)
// against the dense solve: dense columns, sparse columns (Aᵀ of single rows: the forward pass
// skips their zero rows), a column of zeros, and widths from 2 to 37.
TEST_F(VioShapedProblem, InterleavedSolveOfManyRightHandSidesEqualsDense) {
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_);
  chol.factorize(*system_);
  const int n = system_->dimension();
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int k : {2, 3, 4, 8, 12, 16, 32, 37}) {
    Eigen::MatrixXd B(n, k);
    for (int c = 0; c < k; ++c) {
      if (c % 3 == 0) {
        for (int i = 0; i < n; ++i) B(i, c) = normal(rng);
      } else if (c % 3 == 1) {
        B.col(c) = A_.row((c * 97) % A_.rows()).transpose();  // a_mᵀ: a few blocks
      } else {
        B.col(c).setZero();
        if (c % 2 == 0) B((c * 31) % n, c) = 1.0;  // a unit vector, or zeros
      }
    }
    const Eigen::MatrixXd X_dense = Sigma_ * B;
    const Eigen::MatrixXd X = chol.solve(B);
    EXPECT_LT(relativeError(X, X_dense), 1e-9) << "k = " << k;
    // The interleaved layout directly: column i of the k × n matrix holds unknown i.
    Eigen::MatrixXd Xt = B.transpose();
    chol.solveInterleavedInPlace(Xt.data(), k);
    EXPECT_LT(relativeError(Xt.transpose(), X_dense), 1e-9) << "k = " << k;
    for (int c = 0; c < k; ++c) {
      // Each right-hand side gets the arithmetic of the one-vector solve.
      Eigen::VectorXd x = B.col(c);
      chol.solveInPlace(x);
      EXPECT_LT(relativeError(X.col(c), x), 1e-15) << "k = " << k << ", column " << c;
      if (B.col(c).isZero()) {
        EXPECT_TRUE(X.col(c).isZero());
      }
    }
    // Only the unknowns eliminated from a position on: those equal the dense solve's.
    const int first = n / 3;
    Eigen::MatrixXd Xp = B.transpose();
    chol.solveInterleavedInPlace(Xp.data(), k, first);
    for (int i = 0; i < n; ++i) {
      if (chol.eliminationPosition(i) < first) continue;
      EXPECT_LT((Xp.col(i) - X_dense.row(i).transpose()).norm(), 1e-9 * X_dense.norm()) << "k = " << k << ", unknown " << i;
    }
  }
}

// The AVX and AVX-512 kernels (chosen at run time) against the baseline ones: bit for bit, since
// all round every product and every sum alike (no FMA), for the solve and for A X, at every width.
TEST_F(VioShapedProblem, VectorKernelsGiveTheBaselineBitForBit) {
  const VectorIsa supported = supportedVectorIsa();
  EXPECT_EQ(setVectorIsa(VectorIsa::kBaseline), VectorIsa::kBaseline);
  EXPECT_EQ(vectorIsa(), VectorIsa::kBaseline);
  EXPECT_EQ(toString(VectorIsa::kBaseline), "baseline");
  EXPECT_EQ(toString(VectorIsa::kAvx), "avx");
  EXPECT_EQ(toString(VectorIsa::kAvx512), "avx512");
  EXPECT_EQ(setVectorIsa(VectorIsa::kAvx512), supported);  // capped at what the CPU has
  if (supported == VectorIsa::kBaseline) GTEST_SKIP() << "this CPU (or build) has no AVX kernels: only the baseline ones ran";
  if (supported == VectorIsa::kAvx) std::cout << "this CPU has no AVX-512: the AVX kernels only\n";
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_);
  chol.factorize(*system_);
  const int n = system_->dimension(), m = system_->rows();
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  for (int k : {3, 4, 8, 12, 16, 32, 37}) {
    Eigen::MatrixXd Bt(k, n);  // interleaved: column i holds unknown i of the k right-hand sides
    for (int c = 0; c < k; ++c) {
      if (c % 2 == 0) {
        for (int i = 0; i < n; ++i) Bt(c, i) = normal(rng);
      } else {
        Bt.row(c) = A_.row((c * 89) % m);  // sparse: the forward pass skips zero rows
      }
    }
    Bt.col(n / 2).setZero();  // an unknown that is zero in every column
    // X = H⁻¹ B (whole, and from position n / 3 on) and Y = A X, with the kernels of isa.
    struct Run {
      Eigen::MatrixXd X, X_partial, Y;
    };
    auto run = [&](VectorIsa isa) {
      EXPECT_EQ(setVectorIsa(isa), isa);
      Run r{Bt, Bt, Eigen::MatrixXd::Zero(k, m)};
      chol.solveInterleavedInPlace(r.X.data(), k);
      chol.solveInterleavedInPlace(r.X_partial.data(), k, n / 3);
      for (int f = 0; f < static_cast<int>(system_->factorHandles().size()); ++f)
        system_->addFactorJacobianTimesInterleaved(
            f, r.X.data(), k, r.Y.data() + static_cast<std::size_t>(system_->factorRowOffset(f)) * k);
      return r;
    };
    const Run base = run(VectorIsa::kBaseline);
    // The reference is right (dense algebra) ...
    const Eigen::MatrixXd X_dense = Sigma_ * Bt.transpose();
    EXPECT_LT(relativeError(base.X.transpose(), X_dense), 1e-9) << "k = " << k;
    EXPECT_LT(relativeError(base.Y.transpose(), A_ * X_dense), 1e-9) << "k = " << k;
    // ... and the vector kernels give it exactly.
    for (VectorIsa isa : {VectorIsa::kAvx, VectorIsa::kAvx512}) {
      if (isa > supported) continue;
      const Run vec = run(isa);
      const std::string what = "k = " + std::to_string(k) + ", " + toString(isa);
      EXPECT_TRUE(vec.X == base.X) << what << ": max |Δx| " << (vec.X - base.X).cwiseAbs().maxCoeff();
      EXPECT_TRUE(vec.Y == base.Y) << what << ": max |Δy| " << (vec.Y - base.Y).cwiseAbs().maxCoeff();
      for (int i = 0; i < n; ++i)
        if (chol.eliminationPosition(i) >= n / 3) {
          EXPECT_TRUE(vec.X_partial.col(i) == base.X_partial.col(i)) << what << ", unknown " << i;
        }
    }
  }
  setVectorIsa(supported);
}

TEST_F(VioShapedProblem, CovarianceBlocksAndLeveragesEqualDenseInverse) {
  Marginals marginals(problem_.graph, problem_.values);
  // Every state's block and a few joint blocks (some inside the pattern of L, some outside).
  for (Key k : problem_.states) {
    const int b = system_->blockIndex(k);
    const Eigen::MatrixXd dense = Sigma_.block(system_->blockOffset(b), system_->blockOffset(b),
                                               system_->blockDim(b), system_->blockDim(b));
    EXPECT_LT(relativeError(marginals.marginalCovariance(k), dense), 1e-8) << keyToString(k);
  }
  std::mt19937 rng(3);
  std::vector<Key> all = problem_.states;
  all.insert(all.end(), problem_.landmarks.begin(), problem_.landmarks.end());
  std::uniform_int_distribution<std::size_t> pick(0, all.size() - 1);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<Key> keys{all[pick(rng)], all[pick(rng)], all[pick(rng)]};
    if (keys[0] == keys[1] || keys[1] == keys[2] || keys[0] == keys[2]) continue;
    std::vector<int> cols;
    for (Key k : keys) {
      const int b = system_->blockIndex(k);
      for (int d = 0; d < system_->blockDim(b); ++d) cols.push_back(system_->blockOffset(b) + d);
    }
    Eigen::MatrixXd dense(cols.size(), cols.size());
    for (std::size_t i = 0; i < cols.size(); ++i)
      for (std::size_t j = 0; j < cols.size(); ++j) dense(i, j) = Sigma_(cols[i], cols[j]);
    EXPECT_LT(relativeError(marginals.jointMarginalCovariance(keys), dense), 1e-8);
  }
  // Leverages a_mᵀ H⁻¹ a_m of every row.
  const Eigen::VectorXd h = marginals.leverages();
  const Eigen::VectorXd h_dense = (A_ * Sigma_).cwiseProduct(A_).rowwise().sum();
  ASSERT_EQ(h.size(), h_dense.size());
  for (int m = 0; m < h.size(); ++m) ASSERT_NEAR(h[m], h_dense[m], 1e-8 * std::max(h_dense[m], 1e-3)) << "row " << m;
  // Redundancies sum to rows − unknowns.
  EXPECT_NEAR((1.0 - h.array()).sum(), system_->rows() - system_->dimension(), 1e-6);
}

TEST_F(VioShapedProblem, EverySelectedInverseEntryEqualsDense) {
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_);
  chol.factorize(*system_);
  sel.compute();
  int checked = 0;
  for (int j = 0; j < system_->dimension(); ++j)
    for (int i = j; i < system_->dimension(); ++i)
      if (sel.inPattern(i, j)) {
        ASSERT_NEAR(sel.entry(i, j), Sigma_(i, j), 1e-8 * std::sqrt(Sigma_(i, i) * Sigma_(j, j)));
        ++checked;
      }
  EXPECT_GE(checked, chol.factorNonZeros());
}

TEST_F(VioShapedProblem, HatRowsEqualDense) {
  Marginals marginals(problem_.graph, problem_.values);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(3, system_->dimension());
  const int b = system_->blockIndex(problem_.states.back());
  for (int q = 0; q < 3; ++q) G(q, system_->blockOffset(b) + q) = 1.0;
  const Eigen::MatrixXd K = marginals.hatRows(G);
  const Eigen::MatrixXd K_dense = G * Sigma_ * A_.transpose();
  EXPECT_LT(relativeError(K, K_dense), 1e-9);
}

TEST_F(VioShapedProblem, ConstrainedOrderingPutsGroupsInOrder) {
  OrderingConstraints constraints;
  for (Key l : problem_.landmarks) constraints.groups[l] = 0;
  for (Key s : problem_.states) constraints.groups[s] = 1;
  constraints.groups[problem_.states.back()] = 2;
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(*system_, constraints);
  const auto& perm = chol.permutation();
  int last_group = 0;
  for (int col : perm) {
    const int g = constraints.groupOf(system_->keys()[system_->blockOfColumn(col)]);
    EXPECT_GE(g, last_group);
    last_group = g;
  }
  // The newest state's columns come last.
  const int b = system_->blockIndex(problem_.states.back());
  EXPECT_EQ(perm.back(), system_->blockOffset(b) + system_->blockDim(b) - 1);
  chol.factorize(*system_);
  const Eigen::VectorXd x = chol.solve(Eigen::VectorXd(-system_->gradient()));
  EXPECT_LT(relativeError(x, H_.ldlt().solve(-A_.transpose() * b_)), 1e-9);
}

TEST(SymbolicReuse, SecondFactorizationWithTheSameStructureSkipsAnalysis) {
  RandomProblem p = makeVioShapedProblem(20, 100, 5);
  SparseLinearSystem system(p.graph, p.values);
  system.linearize(p.values);
  CholmodFactorization reused;
  EXPECT_TRUE(reused.prepare(system));
  reused.factorize(system);
  EXPECT_EQ(reused.analysisCount(), 1);

  // Same structure, new numbers: a second system over the same graph, its H damped.
  SparseLinearSystem system2(p.graph, p.values);
  system2.linearize(p.values);
  ASSERT_TRUE(system2.sameStructure(system));
  std::vector<double> damped = system2.hessianValues();
  for (int p_diag : system2.diagonalPositions()) damped[p_diag] *= 1.5;
  EXPECT_FALSE(reused.prepare(system2));
  reused.factorize(system2, damped);
  EXPECT_EQ(reused.analysisCount(), 1);

  CholmodFactorization fresh;
  fresh.analyze(system2);
  fresh.factorize(system2, damped);
  const Eigen::VectorXd g = system2.gradient();
  EXPECT_LT(relativeError(reused.solve(g), fresh.solve(g)), 1e-12);
  // And both against the dense solve of the damped matrix.
  Eigen::MatrixXd H = system2.denseHessian();
  H.diagonal() *= 1.5;
  EXPECT_LT(relativeError(reused.solve(g), H.ldlt().solve(g)), 1e-9);

  // A structural change (a new factor between far-apart states) forces a new analysis.
  p.graph.emplace<LinearFactor>(std::vector<Key>{p.states.front(), p.states.back()},
                                std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Ones(1, p.values.dim(p.states.front())),
                                                             Eigen::MatrixXd::Ones(1, p.values.dim(p.states.back()))},
                                Eigen::VectorXd::Ones(1), NoiseModel::Isotropic(1, 1.0));
  SparseLinearSystem system3(p.graph, p.values);
  system3.linearize(p.values);
  EXPECT_FALSE(system3.sameStructure(system));
  EXPECT_TRUE(reused.prepare(system3));
  EXPECT_EQ(reused.analysisCount(), 2);
}

TEST(SymbolicReuse, ASystemOfTheSameShapeWithOtherKeysReusesTheAnalysis) {
  // The same random problem with every key renamed (state s → s + 1000, landmark l → l + 1000):
  // the same block shape, other keys. The reused analysis must solve it as a fresh one does.
  RandomProblem p = makeVioShapedProblem(15, 60, 21);
  auto rename = [](Key k) { return Symbol(symbolChr(k), symbolIndex(k) + 1000); };
  FactorGraph renamed;
  Values renamed_values;
  for (Key k : p.values.keys()) insertZeroVector(renamed_values, rename(k), p.values.dim(k));
  for (const auto& f : p.graph.slots()) {
    const auto& lf = static_cast<const LinearFactor&>(*f);
    std::vector<Key> keys;
    for (Key k : lf.keys()) keys.push_back(rename(k));
    renamed.emplace<LinearFactor>(keys, lf.A(), lf.z(), NoiseModel::Isotropic(lf.dim(), lf.noiseModel().sigmas()[0]));
  }
  SparseLinearSystem first(p.graph, p.values), second(renamed, renamed_values);
  first.linearize(p.values);
  second.linearize(renamed_values);
  ASSERT_NE(first.keys(), second.keys());
  CholmodFactorization reused;
  EXPECT_TRUE(reused.prepare(first));
  reused.factorize(first);
  EXPECT_FALSE(reused.prepare(second));
  EXPECT_EQ(reused.analysisCount(), 1);
  reused.factorize(second);
  CholmodFactorization fresh;
  fresh.analyze(second);
  fresh.factorize(second);
  EXPECT_EQ(reused.permutation(), fresh.permutation());
  const Eigen::VectorXd g = second.gradient();
  EXPECT_EQ(reused.solve(g), fresh.solve(g));  // the same analysis: the same arithmetic
  EXPECT_LT(relativeError(reused.solve(g), second.denseHessian().ldlt().solve(g)), 1e-9);
  // Other constraint groups (the last state eliminated last) are another shape.
  OrderingConstraints constraints;
  constraints.groups[rename(p.states.back())] = 1;
  EXPECT_TRUE(reused.prepare(second, constraints));
  // The same groups under other numbers (ranks 0 and 1 either way) are the same shape.
  OrderingConstraints renumbered;
  renumbered.default_group = 5;
  renumbered.groups[rename(p.states.back())] = 9;
  EXPECT_FALSE(reused.prepare(second, renumbered));
  EXPECT_EQ(reused.analysisCount(), 2);
}

TEST(RankDeficiency, NamesTheUnconstrainedVariables) {
  // x0 has a prior; x1 only appears in a factor that does not observe it (zero Jacobian),
  // so H is singular in x1's columns.
  FactorGraph graph;
  Values values;
  insertZeroVector(values, Symbol('x', 0), 2);
  insertZeroVector(values, Symbol('x', 1), 3);
  graph.emplace<LinearFactor>(std::vector<Key>{Symbol('x', 0)}, std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(2, 2)},
                              Eigen::VectorXd::Ones(2), NoiseModel::Isotropic(2, 1.0));
  Eigen::MatrixXd A1 = Eigen::MatrixXd::Zero(2, 3);
  A1(0, 0) = 1.0;  // x1's components 1 and 2 are not observed
  graph.emplace<LinearFactor>(std::vector<Key>{Symbol('x', 0), Symbol('x', 1)},
                              std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(2, 2), A1},
                              Eigen::VectorXd::Ones(2), NoiseModel::Isotropic(2, 1.0));
  SparseLinearSystem system(graph, values);
  system.linearize(values);
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(system);
  try {
    chol.factorize(system);
    FAIL() << "a singular system was factorized";
  } catch (const RankDeficiencyError& e) {
    ASSERT_EQ(e.keys().size(), 1u);
    EXPECT_EQ(e.keys()[0], Symbol('x', 1));
    EXPECT_NE(std::string(e.what()).find("x1"), std::string::npos) << e.what();
  }
}

TEST(CacheAlignedVector, StorageStartsOnACacheLineWhateverTheHeapHoldsBefore) {
  // Odd-sized allocations in between shift where malloc's next block starts (16-byte aligned).
  std::vector<std::unique_ptr<char[]>> clutter;
  std::vector<CacheAlignedVector<double>> buffers;
  for (std::size_t n = 1; n <= 600; n += 37) {
    clutter.emplace_back(new char[n * 3 + 8]);
    buffers.emplace_back(n, 1.0);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(buffers.back().data()) % 64, 0u) << n << " doubles";
    buffers.back().resize(3 * n + 5);  // regrowing keeps the alignment and the contents
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(buffers.back().data()) % 64, 0u) << 3 * n + 5 << " doubles";
    EXPECT_EQ(buffers.back()[n - 1], 1.0);
  }
}
