// SparseLinearSystem's block adjacency (the input of CAMD and the key of a reused analysis)
// against the pairs of blocks that share a factor, found by brute force over the factors.
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "core_test_problems.h"
#include "imgiv/core/sparse_linear_system.h"

using namespace imgiv;
using namespace imgiv::testing;

namespace {

TEST(BlockAdjacency, ListsEveryBlockSharingAFactorOnceInIncreasingOrder) {
  for (unsigned seed : {1u, 2u, 3u}) {
    RandomProblem p = makeVioShapedProblem(25, 150, seed);
    // A factor on many blocks, as the marginalization prior is.
    std::vector<Key> wide(p.states.begin(), p.states.begin() + 8);
    std::vector<Eigen::MatrixXd> blocks;
    for (Key k : wide) blocks.push_back(Eigen::MatrixXd::Ones(2, p.values.dim(k)));
    p.graph.emplace<LinearFactor>(wide, blocks, Eigen::VectorXd::Ones(2), NoiseModel::Isotropic(2, 1.0));
    const SparseLinearSystem system(p.graph, p.values);
    std::vector<std::set<int>> expected(system.numBlocks());
    for (const auto& f : p.graph.slots()) {
      if (!f) continue;
      for (Key a : f->keys())
        for (Key b : f->keys())
          if (a != b) expected[system.blockIndex(a)].insert(system.blockIndex(b));
    }
    const std::vector<int>& begin = system.neighborPointers();
    const std::vector<int>& neighbors = system.neighborIndices();
    ASSERT_EQ(static_cast<int>(begin.size()), system.numBlocks() + 1);
    for (int c = 0; c < system.numBlocks(); ++c) {
      const std::vector<int> listed(neighbors.begin() + begin[c], neighbors.begin() + begin[c + 1]);
      EXPECT_EQ(listed, std::vector<int>(expected[c].begin(), expected[c].end())) << "block " << c << ", seed " << seed;
    }
  }
}

}  // namespace
