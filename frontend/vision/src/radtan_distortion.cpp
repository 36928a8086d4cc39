#include "imgiv/vision/radtan_distortion.h"

#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace imgiv::vision {

RadTanDistortion::RadTanDistortion(double k1, double k2, double p1, double p2)
    : k1_(k1), k2_(k2), p1_(p1), p2_(p2), r_max_(std::numeric_limits<double>::infinity()) {
  // d(r a(r))/dr = 1 + 3 k1 r² + 5 k2 r⁴: its smallest positive root in s = r² ends the domain.
  const double a = 5.0 * k2, b = 3.0 * k1, c = 1.0;
  double s_min = std::numeric_limits<double>::infinity();
  if (std::abs(a) < 1e-300) {
    if (b < 0.0) s_min = -c / b;
  } else {
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      for (double s : {(-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)})
        if (s > 0.0 && s < s_min) s_min = s;
    }
  }
  if (std::isfinite(s_min)) r_max_ = std::sqrt(s_min);
}

Eigen::Vector2d RadTanDistortion::distort(const Eigen::Vector2d& m, Eigen::Matrix2d* J) const {
  const double x = m.x(), y = m.y();
  const double x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
  const double a = 1.0 + r2 * (k1_ + k2_ * r2);
  const Eigen::Vector2d m_d(a * x + 2.0 * p1_ * xy + p2_ * (r2 + 2.0 * x2),
                            a * y + p1_ * (r2 + 2.0 * y2) + 2.0 * p2_ * xy);
  if (J) {
    const double da_dr2 = k1_ + 2.0 * k2_ * r2;  // da/dx = 2x da_dr2
    (*J)(0, 0) = a + 2.0 * x2 * da_dr2 + 2.0 * p1_ * y + 6.0 * p2_ * x;
    (*J)(0, 1) = 2.0 * xy * da_dr2 + 2.0 * p1_ * x + 2.0 * p2_ * y;
    (*J)(1, 0) = 2.0 * xy * da_dr2 + 2.0 * p1_ * x + 2.0 * p2_ * y;
    (*J)(1, 1) = a + 2.0 * y2 * da_dr2 + 6.0 * p1_ * y + 2.0 * p2_ * x;
  }
  return m_d;
}

bool RadTanDistortion::undistort(const Eigen::Vector2d& m_d, Eigen::Vector2d* m) const {
  Eigen::Vector2d x = m_d;
  Eigen::Matrix2d J;
  Eigen::Vector2d f = distort(x, &J) - m_d;
  const double tol = 1e-13 * std::max(1.0, m_d.norm());
  for (int it = 0; it < 50 && f.norm() > tol; ++it) {
    const double det = J.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-14) return false;
    Eigen::Vector2d step = J.inverse() * f;
    // Damped Newton: halve the step until the residual decreases.
    double lambda = 1.0;
    Eigen::Matrix2d J_new;
    Eigen::Vector2d f_new;
    Eigen::Vector2d x_new;
    for (int k = 0; k < 30; ++k) {
      x_new = x - lambda * step;
      f_new = distort(x_new, &J_new) - m_d;
      if (f_new.norm() < f.norm()) break;
      lambda *= 0.5;
    }
    x = x_new;
    f = f_new;
    J = J_new;
  }
  if (!(f.norm() <= 1e-9 * std::max(1.0, m_d.norm()))) return false;
  if (x.norm() > r_max_) return false;
  *m = x;
  return true;
}

}  // namespace imgiv::vision
