// ExcludedFactor against its definition: the wrapped factor's residual with its information
// scaled by scale⁻², and its rows outside every sensor block.
#include <memory>

#include <gtest/gtest.h>

#include "imgiv/core/key.h"
#include "imgiv/factors/excluded_factor.h"
#include "imgiv/factors/prior_factor.h"

namespace imgiv::factors {
namespace {

TEST(ExcludedFactor, SameResidualWithScaledInformationOutsideEveryBlock) {
  using namespace imgiv::symbol_shorthand;
  Values v;
  v.insert(P(0), Eigen::Vector3d(1.0, -2.0, 0.5));
  auto prior = std::make_shared<PriorFactor<Eigen::Vector3d>>(
      P(0), Eigen::Vector3d(0.2, 0.1, -0.3), NoiseModel::Diagonal(Eigen::Vector3d(0.5, 1.0, 2.0)), 7);
  const ExcludedFactor ex(prior, 100.0);
  EXPECT_EQ(ex.block(), SensorBlock::kOther);
  EXPECT_EQ(ex.originalBlock(), prior->block());
  EXPECT_EQ(ex.blockId(), 7);
  EXPECT_EQ(prior->role(), RowRole::kPrior);  // the role of SensorBlock::kPrior
  EXPECT_EQ(ex.role(), RowRole::kExcluded);
  EXPECT_EQ(ex.row(0).role, RowRole::kExcluded);
  LinearizedFactor a, b;
  ASSERT_TRUE(prior->linearize(v, a));
  ASSERT_TRUE(ex.linearize(v, b));
  // Whitened Jacobian and error are 1/scale of the original's: information / scale².
  EXPECT_LT((b.A[0] * 100.0 - a.A[0]).norm(), 1e-12);
  EXPECT_LT((b.b * 100.0 - a.b).norm(), 1e-12);
}

}  // namespace
}  // namespace imgiv::factors
