#pragma once
// Radial-tangential (Brown-Conrady, "plumb bob") distortion with k1 k2 p1 p2, as OpenCV,
// Kalibr ("radial-tangential") and camodocal use it, on normalized coordinates m = (x, y):
//   r² = x² + y²,  a = 1 + k1 r² + k2 r⁴
//   x_d = a x + 2 p1 x y + p2 (r² + 2 x²)
//   y_d = a y + p1 (r² + 2 y²) + 2 p2 x y
#include <Eigen/Core>

namespace imgiv::vision {

class RadTanDistortion {
 public:
  RadTanDistortion() = default;
  RadTanDistortion(double k1, double k2, double p1, double p2);

  double k1() const { return k1_; }
  double k2() const { return k2_; }
  double p1() const { return p1_; }
  double p2() const { return p2_; }

  // m -> m_d, with J = d(m_d)/d(m) on request.
  Eigen::Vector2d distort(const Eigen::Vector2d& m, Eigen::Matrix2d* J = nullptr) const;
  // Inverse by Newton's method; false when it does not converge to 1e-12 or the result lies
  // outside the domain (r > maxRadius()).
  bool undistort(const Eigen::Vector2d& m_d, Eigen::Vector2d* m) const;
  // Radius up to which the radial part r·a(r) is increasing (the model's one-to-one domain);
  // +inf when it increases everywhere.
  double maxRadius() const { return r_max_; }

 private:
  double k1_ = 0.0, k2_ = 0.0, p1_ = 0.0, p2_ = 0.0;
  double r_max_ = 0.0;
};

}  // namespace imgiv::vision
