#include "imgiv/vision/mei_camera.h"

#include <cmath>
#include <stdexcept>

namespace imgiv::vision {

MeiCamera::MeiCamera(int width, int height, double xi, double gamma1, double gamma2, double u0,
                     double v0, double k1, double k2, double p1, double p2)
    : CameraModel(width, height), xi_(xi), gamma1_(gamma1), gamma2_(gamma2), u0_(u0), v0_(v0),
      distortion_(k1, k2, p1, p2) {
  if (!(xi >= 0.0)) throw std::invalid_argument("MeiCamera: xi must be non-negative");
  if (!(gamma1 > 0.0) || !(gamma2 > 0.0))
    throw std::invalid_argument("MeiCamera: gamma1 and gamma2 must be positive");
}

bool MeiCamera::project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
                        Eigen::Matrix<double, 2, 3>* H) const {
  const double d = p_c.norm();
  if (!(d > 1e-12)) return false;
  const double X = p_c.x(), Y = p_c.y(), Z = p_c.z();
  // Visible part of the sphere: s_z > -w (Mei & Rives; Usenko et al., double sphere, eq. 43).
  const double w = xi_ <= 1.0 ? xi_ : 1.0 / xi_;
  if (!(Z > -w * d)) return false;
  const double D = Z + xi_ * d;  // > 0 inside the domain
  if (!(D > 1e-12 * d)) return false;
  const Eigen::Vector2d m(X / D, Y / D);
  if (m.norm() > distortion_.maxRadius()) return false;
  Eigen::Matrix2d J_d;
  const Eigen::Vector2d m_d = distortion_.distort(m, H ? &J_d : nullptr);
  *uv = Eigen::Vector2d(gamma1_ * m_d.x() + u0_, gamma2_ * m_d.y() + v0_);
  if (H) {
    // dD/dp = e_z + xi p/d;  dm/dp = (I_2x3 - m dD/dp) / D.
    const Eigen::RowVector3d dD_dp = Eigen::RowVector3d(0.0, 0.0, 1.0) + (xi_ / d) * p_c.transpose();
    Eigen::Matrix<double, 2, 3> dm_dp;
    dm_dp << 1.0, 0.0, 0.0, 0.0, 1.0, 0.0;
    dm_dp = (dm_dp - m * dD_dp) / D;
    const Eigen::Matrix<double, 2, 3> dmd_dp = J_d * dm_dp;
    H->row(0) = gamma1_ * dmd_dp.row(0);
    H->row(1) = gamma2_ * dmd_dp.row(1);
  }
  return true;
}

Eigen::Vector3d MeiCamera::unprojectToBearing(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d m_d((uv.x() - u0_) / gamma1_, (uv.y() - v0_) / gamma2_);
  Eigen::Vector2d m;
  if (!distortion_.undistort(m_d, &m)) return Eigen::Vector3d::Zero();
  // Intersect the ray from the projection centre (0, 0, -xi) along (m, 1) with the unit sphere: the point
  // s = (λ m, λ - xi) with |s| = 1, λ = (xi + √(1 + (1 - xi²) r²)) / (1 + r²).
  const double r2 = m.squaredNorm();
  const double disc = 1.0 + (1.0 - xi_ * xi_) * r2;
  if (disc < 0.0) return Eigen::Vector3d::Zero();
  const double lambda = (xi_ + std::sqrt(disc)) / (1.0 + r2);
  const Eigen::Vector3d s(lambda * m.x(), lambda * m.y(), lambda - xi_);
  // Reject the far intersection (outside the visible part of the sphere).
  const double w = xi_ <= 1.0 ? xi_ : 1.0 / xi_;
  if (!(s.z() > -w)) return Eigen::Vector3d::Zero();
  return s.normalized();
}

bool MeiCamera::liftToUnitPlane(const Eigen::Vector2d& uv, Eigen::Vector2d* xy) const {
  const Eigen::Vector3d s = unprojectToBearing(uv);
  if (!(s.z() > 1e-12)) return false;
  *xy = Eigen::Vector2d(s.x() / s.z(), s.y() / s.z());
  return true;
}

std::vector<double> MeiCamera::parameters() const {
  return {gamma1_, gamma2_, u0_, v0_, distortion_.k1(), distortion_.k2(), distortion_.p1(),
          distortion_.p2(), xi_};
}

std::unique_ptr<CameraModel> MeiCamera::clone() const { return std::make_unique<MeiCamera>(*this); }

}  // namespace imgiv::vision
