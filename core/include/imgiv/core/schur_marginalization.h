#pragma once
// Marginalization by Schur complement. The factors touching the variables M to remove are
// linearized at the current values into H, g over M ∪ S (S: their other variables); then
//   H_S* = H_SS − H_SM H_MM⁻¹ H_MS,   g_S* = g_S − H_SM H_MM⁻¹ g_M,
// and the prior ½ δᵀ H_S* δ + g_S*ᵀ δ is written as |r0 + R δ|² with RᵀR = H_S*, Rᵀr0 = g_S*:
// R = Lᵀ, r0 = L⁻¹ g_S* from the Cholesky factor H_S* = L Lᵀ when every eigenvalue is certified
// above eigenvalue_tolerance · λ_max (1/trace(H_S*⁻¹) > 10 · tol · ‖H_S*‖_F); otherwise, with
// H_S* = V Λ Vᵀ, R = Λ^½ Vᵀ, r0 = Λ^-½ Vᵀ g_S* over the eigenvalues above that tolerance
// (directions without information are dropped, not inverted).
#include <vector>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/linear_prior_factor.h"
#include "imgiv/core/values.h"

namespace imgiv {

struct MarginalizationResult {
  /// The prior on the remaining variables; nullptr when no variable remains.
  std::shared_ptr<LinearPriorFactor> prior;
  /// The dense H_S*, g_S* (in the prior's key order), for inspection and tests.
  Eigen::MatrixXd hessian;
  Eigen::VectorXd gradient;
  /// Eigenvalues dropped as uninformative.
  int dropped_directions = 0;
};

/// Marginalizes the keys in `marginalized` out of the factors `handles` of graph at values.
/// The caller removes those factors and variables afterwards and adds the prior.
MarginalizationResult marginalize(const FactorGraph& graph, const Values& values,
                                  const std::vector<FactorHandle>& handles,
                                  const std::vector<Key>& marginalized,
                                  double eigenvalue_tolerance = 1e-12);

/// The present factors of graph that touch any of keys.
std::vector<FactorHandle> factorsTouching(const FactorGraph& graph, const std::vector<Key>& keys);

}  // namespace imgiv
