// The Marginals methods the integrity layer reads the factorization through, against dense
// algebra on a small random problem: Σ = H⁻¹ from Eigen, A the stacked whitened Jacobian.
#include <algorithm>
#include <memory>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core_test_problems.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/sparse_linear_system.h"

using namespace imgiv;
using namespace imgiv::testing;

namespace {

class SmallProblem : public ::testing::Test {
 protected:
  void SetUp() override {
    problem_ = makeVioShapedProblem(10, 30, 7);
    marginals_ = std::make_unique<Marginals>(problem_.graph, problem_.values);
    const SparseLinearSystem& s = marginals_->system();
    A_ = s.denseJacobian();
    Sigma_ = (A_.transpose() * A_).inverse();
  }
  const SparseLinearSystem& system() const { return marginals_->system(); }
  Eigen::MatrixXd random(int rows, int cols, unsigned seed) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    Eigen::MatrixXd M(rows, cols);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) M(i, j) = normal(rng);
    return M;
  }
  RandomProblem problem_;
  std::unique_ptr<Marginals> marginals_;
  Eigen::MatrixXd A_, Sigma_;
};

}  // namespace

TEST_F(SmallProblem, SolveOfAVectorIsTheDenseInverseTimesIt) {
  const Eigen::VectorXd b = random(system().dimension(), 1, 1).col(0);
  EXPECT_LT(relativeError(marginals_->solve(b), Sigma_ * b), 1e-10);
}

TEST_F(SmallProblem, EliminationPositionsAreAPermutationWithEachBlockConsecutive) {
  const int n = system().dimension();
  std::vector<int> positions;
  for (int c = 0; c < n; ++c) positions.push_back(marginals_->eliminationPosition(c));
  std::vector<int> sorted = positions;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < n; ++k) ASSERT_EQ(sorted[k], k);
  for (int b = 0; b < system().numBlocks(); ++b)
    for (int d = 1; d < system().blockDim(b); ++d)
      EXPECT_EQ(positions[system().blockOffset(b) + d], positions[system().blockOffset(b)] + d);
}

TEST_F(SmallProblem, InterleavedSolvesWholeAndPartialAreTheDenseInverse) {
  const int n = system().dimension(), k = 5;
  const Eigen::MatrixXd B = random(n, k, 2);
  const Eigen::MatrixXd X_dense = Sigma_ * B;
  Eigen::MatrixXd Xt = B.transpose();  // interleaved: column i holds unknown i of every right-hand side
  marginals_->solveInterleavedInPlace(Xt.data(), k);
  EXPECT_LT(relativeError(Xt.transpose(), X_dense), 1e-10);
  // Only the unknowns eliminated at or after the middle position: those are exact.
  const int first = n / 2;
  Xt = B.transpose();
  marginals_->solveInterleavedInPlace(Xt.data(), k, first);
  int checked = 0;
  for (int c = 0; c < n; ++c) {
    if (marginals_->eliminationPosition(c) < first) continue;
    EXPECT_LT(relativeError(Xt.col(c), X_dense.row(c).transpose()), 1e-10) << "column " << c;
    ++checked;
  }
  EXPECT_EQ(checked, n - first);
}

TEST_F(SmallProblem, FactorHatBlockIsTheDenseHatMatrixOnTheFactorsRows) {
  const Eigen::MatrixXd hat = A_ * Sigma_ * A_.transpose();
  for (int i = 0; i < static_cast<int>(system().factorHandles().size()); ++i) {
    const int m = system().linearizedFactor(i).b.size(), r0 = system().factorRowOffset(i);
    const Eigen::MatrixXd block = marginals_->factorHatBlock(i);
    EXPECT_LT(relativeError(block, hat.block(r0, r0, m, m)), 1e-9) << "factor " << i;
  }
}

TEST_F(SmallProblem, CovarianceTimesOnBlocksIsTheDenseInverseTimesX) {
  const int n = system().dimension(), nb = system().numBlocks();
  const Eigen::VectorXd x = random(n, 1, 3).col(0);
  // Every pair of a factor's blocks is in the pattern; the pairs of other blocks where it says so.
  for (int i = 0; i < static_cast<int>(system().factorHandles().size()); ++i) {
    const std::vector<int> blocks(system().factorBlocks(i).begin(), system().factorBlocks(i).end());
    for (int a : blocks)
      for (int b : blocks) ASSERT_TRUE(marginals_->hasCovarianceBlock(a, b));
  }
  int available = 0, unavailable = 0;
  for (int a = 0; a < nb; ++a)
    for (int b = 0; b < nb; ++b) {
      const int from[1] = {a}, to[1] = {b};
      Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
      if (!marginals_->hasCovarianceBlock(a, b)) {
        ++unavailable;
        EXPECT_THROW(marginals_->addCovarianceTimes(from, to, x.data(), y.data()), std::out_of_range);
        continue;
      }
      ++available;
      marginals_->addCovarianceTimes(from, to, x.data(), y.data());
      const int oa = system().blockOffset(a), da = system().blockDim(a);
      const int ob = system().blockOffset(b), db = system().blockDim(b);
      const Eigen::VectorXd expected = Sigma_.block(ob, oa, db, da) * x.segment(oa, da);
      ASSERT_LT(relativeError(y.segment(ob, db), expected), 1e-9) << a << ", " << b;
      EXPECT_EQ((y.head(ob).norm() + y.tail(n - ob - db).norm()), 0.0);  // nothing outside `to`
    }
  EXPECT_GT(available, nb);
  EXPECT_GT(unavailable, 0);  // the test covers both answers
  // Several blocks at once add up: y_to += Σ_{to, from} x_from.
  const std::vector<int> blocks(system().factorBlocks(0).begin(), system().factorBlocks(0).end());
  Eigen::VectorXd x_from = Eigen::VectorXd::Zero(n), y = Eigen::VectorXd::Ones(n);
  for (int b : blocks) x_from.segment(system().blockOffset(b), system().blockDim(b)) = x.segment(system().blockOffset(b), system().blockDim(b));
  marginals_->addCovarianceTimes(blocks, blocks, x_from.data(), y.data());
  const Eigen::VectorXd dense = Sigma_ * x_from;
  for (int b : blocks) {
    const int o = system().blockOffset(b), d = system().blockDim(b);
    EXPECT_LT(relativeError(y.segment(o, d) - Eigen::VectorXd::Ones(d), dense.segment(o, d)), 1e-9);
  }
}
