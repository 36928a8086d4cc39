#include "imgiv/sim/uniform_bspline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace imgiv::sim {
namespace {
// Uniform quintic B-spline basis matrix (rows: powers τ⁰..τ⁵, columns: control points), ×120.
constexpr double kM[6][6] = {{1, 26, 66, 26, 1, 0},     {-5, -50, 0, 50, 5, 0},
                             {10, 20, -60, 20, 10, 0},  {-10, 20, 0, -20, 10, 0},
                             {5, -20, 30, -20, 5, 0},   {-1, 5, -10, 10, -5, 1}};
}  // namespace

UniformBSpline5::UniformBSpline5(double knot_spacing_s, std::vector<double> control_points)
    : dt_(knot_spacing_s), c_(std::move(control_points)) {
  if (c_.size() < 6) throw std::invalid_argument("UniformBSpline5: needs at least 6 control points");
  if (!(dt_ > 0.0)) throw std::invalid_argument("UniformBSpline5: knot spacing must be positive");
}

double UniformBSpline5::endTime() const { return (static_cast<double>(c_.size()) - 5.0) * dt_; }

Jet2 UniformBSpline5::evaluate(double t_s) const {
  const double u = std::clamp(t_s / dt_, 0.0, static_cast<double>(c_.size()) - 5.0);
  int i = static_cast<int>(std::floor(u));
  i = std::min(i, static_cast<int>(c_.size()) - 6);
  const double tau = u - i;
  // Coefficients of the polynomial in τ for this segment.
  double a[6];
  for (int r = 0; r < 6; ++r) {
    double s = 0.0;
    for (int j = 0; j < 6; ++j) s += kM[r][j] * c_[i + j];
    a[r] = s / 120.0;
  }
  // Horner for the value and the first two τ-derivatives.
  double f = a[5], f1 = 0.0, f2 = 0.0;
  for (int r = 4; r >= 0; --r) {
    f2 = f2 * tau + 2.0 * f1;
    f1 = f1 * tau + f;
    f = f * tau + a[r];
  }
  const double inv = 1.0 / dt_;
  return {f, f1 * inv, f2 * inv * inv};
}

}  // namespace imgiv::sim
