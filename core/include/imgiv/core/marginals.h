#pragma once
// Marginals: what the integrity layer pulls out of the factorization, without a dense
// inverse (H = AᵀA, A the whitened Jacobian of the linear system, Σ = H⁻¹), and its only
// door to the factorization:
//  (a) covariance blocks of any set of variables, from the selected inverse of L where the
//      blocks lie in its pattern, otherwise by solves with unit right-hand sides;
//  (b) solve(): H⁻¹ B for a few right-hand sides, so that the hat rows K = G H⁻¹ Aᵀ of a
//      q×n map G cost q solves and one product with Aᵀ; solveInterleavedInPlace() for many
//      sparse right-hand sides at once, and only on the unknowns eliminated last;
//  (c) leverages h_m = a_mᵀ H⁻¹ a_m of every row m, from the selected inverse restricted to
//      the variables of the row's factor (a factor's variables always lie in the pattern), and
//      the whole block A_F Σ_FF A_Fᵀ of the hat matrix on a factor's rows (factorHatBlock());
//  (d) Σ x on a few variable blocks read from the selected inverse (addCovarianceTimes()).
// Unlike GTSAM's Marginals for more than two keys, nothing is re-eliminated. The selected
// inverse (selected_inverse.h) is computed on demand, from the first elimination position a
// request needs.
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/factor_graph.h"
#include "imgiv/core/ordering_constraints.h"
#include "imgiv/core/selected_inverse.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/core/values.h"

namespace imgiv {

class Marginals {
 public:
  /// Linearizes graph at values and factorizes (the selected inverse on demand, as below).
  Marginals(const FactorGraph& graph, const Values& values,
            const OrderingConstraints& constraints = {});
  /// Uses a linearized system and a SelectedInverse of its (undamped) numeric factorization,
  /// selected_inverse.factorization(); all must outlive this object. The selected inverse is
  /// computed on demand, only from the first elimination position a request needs (all of it
  /// for leverages()), and stays in selected_inverse: a caller that keeps one beside its
  /// factorization (NonlinearOptimizer::selectedInverse()) has the recursion's plan replayed
  /// from one Marginals to the next while the analysis holds.
  Marginals(const SparseLinearSystem& system, SelectedInverse& selected_inverse);
  /// The same with a SelectedInverse of its own, over factorization (which must outlive this
  /// object).
  Marginals(const SparseLinearSystem& system, const CholmodFactorization& factorization);

  /// Covariance of one variable in its tangent space.
  Eigen::MatrixXd marginalCovariance(Key key) const;
  /// Joint covariance of the variables, blocks in the order given.
  Eigen::MatrixXd jointMarginalCovariance(const std::vector<Key>& keys) const;
  /// H⁻¹ B, B with dimension() rows in the system's column order.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const { return factorization_->solve(B); }
  /// H⁻¹ b, b with dimension() entries in the system's column order.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return factorization_->solve(b); }
  /// X ← H⁻¹ X for k right-hand sides stored interleaved: X[c + k·i] is entry i (system
  /// column) of right-hand side c, a k × dimension() column-major matrix. One pass over L for
  /// all k, each right-hand side with the arithmetic of solve() (the same results); zero rows
  /// are skipped in the forward substitution, so a sparse right-hand side (Aᵀu of a few rows)
  /// costs there only its elimination-tree paths. first_position > 0: only the unknowns whose
  /// eliminationPosition() is at or after it are computed, the others are left undefined.
  void solveInterleavedInPlace(double* X, int k, int first_position = 0) const {
    factorization_->solveInterleavedInPlace(X, k, first_position);
  }
  /// The position of a system column in the elimination order (0 first, dimension() − 1
  /// last); a variable's columns are consecutive there. For solveInterleavedInPlace()'s
  /// first_position: the unknowns a caller reads decide where the back substitution may stop.
  int eliminationPosition(int column) const { return factorization_->eliminationPosition(column); }
  /// K = G H⁻¹ Aᵀ: for a q × dimension() matrix G, the q × rows() hat rows in whitened
  /// units (the unwhitened K of a row m is K_white(:, m) / σ_m).
  Eigen::MatrixXd hatRows(const Eigen::MatrixXd& G) const;
  /// a_mᵀ H⁻¹ a_m for every row of the system (0 for rows of invalid factors).
  Eigen::VectorXd leverages() const;
  /// A_F Σ_FF A_Fᵀ for the m rows of the system's factor `factor` (index in factorHandles()
  /// order, a valid factor), A_F its whitened Jacobian over its variables F and Σ_FF their
  /// joint covariance from the selected inverse: the factor's m × m block of the hat matrix
  /// A H⁻¹ Aᵀ (its diagonal: the rows' leverages), column-major into out, both triangles.
  void factorHatBlock(int factor, double* out) const;
  Eigen::MatrixXd factorHatBlock(int factor) const;
  /// Whether Σ between the system's variable blocks a and b is read from the selected inverse
  /// (a == b, or the pair lies in the pattern of L: e.g. two variables of one factor), so that
  /// addCovarianceTimes() can use it.
  bool hasCovarianceBlock(int a, int b) const;
  /// y_b += Σ_ba x_a for every block b of `to` and every block a of `from` (system variable
  /// blocks, no repeats within a list, every pair hasCovarianceBlock()): H⁻¹ x for an x
  /// supported on `from`, on the entries of `to`, read from the selected inverse without a
  /// solve. x and y in system column order (dimension() entries each), not overlapping.
  /// Throws std::out_of_range for a pair outside the pattern.
  void addCovarianceTimes(std::span<const int> from, std::span<const int> to, const double* x, double* y) const;

  const SparseLinearSystem& system() const { return *system_; }
  int dimension() const { return system_->dimension(); }

 private:
  // Columns of the keys, in order.
  std::vector<int> columnsOf(const std::vector<Key>& keys) const;
  /// Selected inverse of the factorization from elimination position first_position on.
  void ensureSelectedInverse(int first_position) const;
  /// The first elimination position of the blocks (dimension() for none).
  int firstPositionOf(std::span<const int> blocks) const;

  std::unique_ptr<SparseLinearSystem> owned_system_;
  std::unique_ptr<CholmodFactorization> owned_factorization_;
  std::unique_ptr<SelectedInverse> owned_selected_;
  const SparseLinearSystem* system_;
  const CholmodFactorization* factorization_;
  SelectedInverse* selected_;
};

}  // namespace imgiv
