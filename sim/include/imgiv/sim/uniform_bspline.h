#pragma once
// UniformBSpline5: a scalar quintic uniform B-spline of time, C⁴ continuous, evaluated on a Jet2
// so that its first and second derivatives come out exactly.
//   f(t) = Σ_{j=0..5} c_{i+j} B_j(τ),  u = t/Δ,  i = ⌊u⌋,  τ = u - i,
// with B_j the uniform quintic basis ([1 τ … τ⁵] · M / 120, M the standard basis matrix).
// Segment i starts at t = iΔ with the weights (1, 26, 66, 26, 1, 0)/120 on c_i..c_{i+5}, so control
// point c_k is centred at t_k = (k − 2)Δ, and control points on a line, c_k = a + b t_k, give
// that line exactly.
#include <vector>

#include "imgiv/sim/jet2.h"

namespace imgiv::sim {

class UniformBSpline5 {
 public:
  UniformBSpline5() = default;
  /// knot_spacing_s: Δ; control points c_0..c_{n-1}; valid for 0 <= t/Δ < n - 5.
  UniformBSpline5(double knot_spacing_s, std::vector<double> control_points);

  /// Time at which control point k is centred.
  static double controlTime(int k, double knot_spacing_s) { return (k - 2.0) * knot_spacing_s; }

  /// f(t) with df/dt and d²f/dt²; t is clamped into the valid range.
  Jet2 evaluate(double t_s) const;
  double endTime() const;

 private:
  double dt_ = 1.0;
  std::vector<double> c_;
};

}  // namespace imgiv::sim
