#pragma once
// The same factor code in Ceres: every imgiv Factor of a ReferenceWindow wrapped as a
// ceres::CostFunction (the whitened error and the analytic Jacobians of Factor::linearize),
// rotations as 4-number quaternions (Eigen's x, y, z, w order) with a ceres::Manifold whose
// Plus is Rot3's retraction R Exp(δ). The cost functions return their Jacobians in the
// tangent space padded with a zero column, and PlusJacobian is [I₃; 0], so that Ceres'
// product J_ambient · PlusJacobian is the tangent Jacobian itself (the VINS/GVINS way).
#include <map>
#include <memory>
#include <vector>

#include <ceres/ceres.h>

#include "imgiv/core/factor.h"
#include "imgiv/core/values.h"
#include "reference_window.h"

namespace imgiv::bench {

int ambientSize(VariableKind kind);
int tangentSize(VariableKind kind);
/// A variable of `v` into its Ceres parameter storage (a rotation as Eigen's x, y, z, w).
void toParameters(const Values& v, Key key, VariableKind kind, double* p);

/// Rot3's retraction on Eigen-ordered unit quaternions.
class Rot3Manifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// One imgiv factor as a Ceres cost function. Not thread-safe per instance (a cache of
/// Values is refilled on each call), which is fine: Ceres evaluates a residual block on one
/// thread at a time and each block has its own instance.
class ImgivCostFunction final : public ceres::CostFunction {
 public:
  ImgivCostFunction(Factor::shared_ptr factor, const std::map<Key, VariableKind>& kinds, const Values& init);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Factor::shared_ptr factor_;
  std::vector<VariableKind> kinds_;
  mutable Values values_;
  mutable LinearizedFactor linearized_;
  mutable Eigen::VectorXd error_;
};

/// Which cost functions a CeresWindow is made of: every factor through ImgivCostFunction with
/// Rot3Manifold (the adapter), or the native SizedCostFunctions of native_cost_functions.h with
/// ceres::EigenQuaternionManifold (what a Ceres user writes).
enum class CeresCosts { kAdapter, kNative };

/// The window as a ceres::Problem, with its parameter storage.
class CeresWindow {
 public:
  explicit CeresWindow(const ReferenceWindow& window, CeresCosts costs = CeresCosts::kAdapter);

  ceres::Problem& problem() { return *problem_; }
  /// Parameters ← the window's initial values.
  void reset();
  /// The parameter block of a key.
  double* block(Key key) { return storage_.data() + offset_.at(key); }
  /// The current parameters as imgiv Values.
  Values values() const;
  /// Landmarks in group 0 (eliminated first), the states in group 1.
  std::shared_ptr<ceres::ParameterBlockOrdering> schurOrdering() const;
  /// Parameter blocks in the order they were added (the columns of Problem::Evaluate).
  const std::vector<Key>& keys() const { return keys_; }
  const std::vector<ceres::ResidualBlockId>& residualBlocks() const { return residual_blocks_; }

 private:
  void write(const Values& v);
  const ReferenceWindow& w_;
  std::vector<double> storage_, initial_;
  std::map<Key, int> offset_;
  std::vector<Key> keys_;
  std::vector<ceres::ResidualBlockId> residual_blocks_;
  std::unique_ptr<ceres::Problem> problem_;
};

}  // namespace imgiv::bench
