#pragma once
// The distributions behind χ² detection thresholds, minimal detectable biases and normal
// quantiles, on Boost.Math: the one implementation used by the GNSS front end's RAIM and by the
// integrity layer (paper section III.A and III.C; docs/architecture.md, "Integrity").
#include <limits>
#include <vector>

namespace imgiv {

/// Detection threshold T = χ²⁻¹(1 − P_FA; dof) of a χ² test: a block test of eqs. (9)–(13),
/// or a snapshot RAIM test.
/// dof ≤ 0 (a block without redundancy cannot be tested): +∞.
double chiSquareThreshold(double p_fa, int dof);

/// P(χ²(dof, λ) < T) at one threshold T for many non-centralities λ (what a root finder for λ
/// asks): the Poisson mixture Σ_j w_j(λ/2) P(dof/2 + j, T/2), summed outward from the Poisson
/// mode as Boost.Math does for one λ, but with the regularized incomplete gammas P(dof/2 + j,
/// T/2) computed once for all j (Boost at the top j, then P(a − 1, z) = P(a, z) + z^(a−1) e^(−z)
/// / Γ(a) downward: positive terms added, no cancellation) and kept, so that each λ costs a few
/// hundred multiply-adds instead of an incomplete gamma. Agrees with Boost's CDF to 1e-12 and
/// with the series in 40-digit arithmetic to 1e-13 (for values above 1e-200). λ > 2·10⁶ goes
/// to Boost's CDF. The table grows with the λ asked for: one object per thread.
class NonCentralChiSquareCdfAt {
 public:
  NonCentralChiSquareCdfAt(int dof, double threshold);
  double operator()(double lambda);

 private:
  void extendTo(int j_max);  // the gammas up to j_max (at least)
  double a0_, z_;
  std::vector<double> p_;    // P(a0 + j, z), j = 0..size−1
};

/// λ_a: the non-centrality for which a fault is missed with probability P_MD by the test of
/// threshold T, i.e. P(χ²(dof, λ_a) < T) = P_MD (the "minimum measurable deviation" √λ_a of
/// eqs. 36, 38, 40). Solved by a bracketed root finder (TOMS 748) on the non-central χ² CDF
/// (NonCentralChiSquareCdfAt). Returns 0 when P(χ²(dof) < T) ≤ P_MD already, +∞ when dof ≤ 0
/// or T is infinite.
double missedDetectionNonCentrality(double threshold, int dof, double p_md);
/// The same with T = chiSquareThreshold(p_fa, dof).
double missedDetectionNonCentrality(double p_fa, double p_md, int dof);

/// K_md: the bilateral quantile of the standard normal for a probability p of exceeding,
/// P(|z| > K) = p, i.e. K = Φ⁻¹(1 − p/2) (eq. 30). p ≥ 1 gives 0; p ≤ 0 gives +∞.
double bilateralNormalQuantile(double p);

}  // namespace imgiv
