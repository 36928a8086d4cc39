#pragma once
// Marginals: what the integrity layer pulls out of the factorization, without a dense
// inverse (H = AᵀA, A the whitened Jacobian of the linear system):
//  (a) covariance blocks of any set of variables, from the selected inverse of L where the
//      blocks lie in its pattern, otherwise by solves with unit right-hand sides;
//  (b) solve(): H⁻¹ B for a few right-hand sides, so that the hat rows K = G H⁻¹ Aᵀ of a
//      q×n map G cost q solves and one product with Aᵀ;
//  (c) leverages h_m = a_mᵀ H⁻¹ a_m of every row m, from the selected inverse restricted to
//      the variables of the row's factor (a factor's variables always lie in the pattern).
// Unlike GTSAM's Marginals for more than two keys, nothing is re-eliminated.
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/factor_graph.h"
#include "imgiv/core/ordering_constraints.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/core/values.h"

namespace imgiv {

class Marginals {
 public:
  /// Linearizes graph at values and factorizes (the selected inverse on demand, as below).
  Marginals(const FactorGraph& graph, const Values& values,
            const OrderingConstraints& constraints = {});
  /// Uses a linearized system and its (undamped) numeric factorization. Both must outlive
  /// this object. The selected inverse is computed on demand, only from the first
  /// elimination position a request needs (all of it for leverages()).
  Marginals(const SparseLinearSystem& system, CholmodFactorization& factorization);

  /// Covariance of one variable in its tangent space.
  Eigen::MatrixXd marginalCovariance(Key key) const;
  /// Joint covariance of the variables, blocks in the order given.
  Eigen::MatrixXd jointMarginalCovariance(const std::vector<Key>& keys) const;
  /// H⁻¹ B, B with dimension() rows in the system's column order.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const { return factorization_->solve(B); }
  /// K = G H⁻¹ Aᵀ: for a q × dimension() matrix G, the q × rows() hat rows in whitened
  /// units (the unwhitened K of a row m is K_white(:, m) / σ_m).
  Eigen::MatrixXd hatRows(const Eigen::MatrixXd& G) const;
  /// a_mᵀ H⁻¹ a_m for every row of the system (0 for rows of invalid factors).
  Eigen::VectorXd leverages() const;

  const SparseLinearSystem& system() const { return *system_; }
  const CholmodFactorization& factorization() const { return *factorization_; }
  int dimension() const { return system_->dimension(); }

 private:
  // Columns of the keys, in order.
  std::vector<int> columnsOf(const std::vector<Key>& keys) const;
  /// Selected inverse of the factorization from elimination position first_position on.
  void ensureSelectedInverse(int first_position) const;

  std::unique_ptr<SparseLinearSystem> owned_system_;
  std::unique_ptr<CholmodFactorization> owned_factorization_;
  const SparseLinearSystem* system_;
  CholmodFactorization* factorization_;
};

}  // namespace imgiv
