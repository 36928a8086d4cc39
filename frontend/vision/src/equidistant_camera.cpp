#include "imgiv/vision/equidistant_camera.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace imgiv::vision {

EquidistantCamera::EquidistantCamera(int width, int height, double fx, double fy, double cx,
                                     double cy, double k1, double k2, double k3, double k4)
    : CameraModel(width, height), fx_(fx), fy_(fy), cx_(cx), cy_(cy), k_{k1, k2, k3, k4} {
  if (!(fx > 0.0) || !(fy > 0.0))
    throw std::invalid_argument("EquidistantCamera: focal lengths must be positive");
  // θ_max: first zero of dθ_d/dθ on (0, π], found by a scan and refined by bisection.
  theta_max_ = std::numbers::pi;
  constexpr int kSteps = 4096;
  double prev = 0.0;
  for (int i = 1; i <= kSteps; ++i) {
    const double theta = std::numbers::pi * i / kSteps;
    double d;
    thetaD(theta, &d);
    if (d <= 0.0) {
      double lo = prev, hi = theta;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        double dm;
        thetaD(mid, &dm);
        (dm > 0.0 ? lo : hi) = mid;
      }
      theta_max_ = lo;
      break;
    }
    prev = theta;
  }
}

double EquidistantCamera::thetaD(double theta, double* dthetad_dtheta) const {
  const double t2 = theta * theta;
  const double poly = 1.0 + t2 * (k_[0] + t2 * (k_[1] + t2 * (k_[2] + t2 * k_[3])));
  if (dthetad_dtheta)
    *dthetad_dtheta =
        1.0 + t2 * (3.0 * k_[0] + t2 * (5.0 * k_[1] + t2 * (7.0 * k_[2] + t2 * 9.0 * k_[3])));
  return theta * poly;
}

bool EquidistantCamera::solveTheta(double theta_d, double* theta) const {
  if (theta_d < 0.0 || theta_d >= thetaD(theta_max_)) return false;
  // Safeguarded Newton on the increasing function θ_d(θ) over the bracket [lo, hi].
  double lo = 0.0, hi = theta_max_;
  double t = std::min(theta_d, 0.5 * theta_max_);
  for (int it = 0; it < 100; ++it) {
    double d;
    const double f = thetaD(t, &d) - theta_d;
    if (std::abs(f) < 1e-15) break;
    (f > 0.0 ? hi : lo) = t;
    double t_new = (d > 0.0) ? t - f / d : 0.5 * (lo + hi);
    if (!(t_new > lo && t_new < hi)) t_new = 0.5 * (lo + hi);
    if (std::abs(t_new - t) < 1e-16) {
      t = t_new;
      break;
    }
    t = t_new;
  }
  *theta = t;
  return true;
}

bool EquidistantCamera::project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
                                Eigen::Matrix<double, 2, 3>* H) const {
  const double X = p_c.x(), Y = p_c.y(), Z = p_c.z();
  const double rho2 = X * X + Y * Y;
  const double rho = std::sqrt(rho2);
  const double n2 = rho2 + Z * Z;
  if (!(n2 > 0.0)) return false;
  const double theta = std::atan2(rho, Z);
  if (!(theta < theta_max_)) return false;
  if (rho < 1e-12 * std::sqrt(n2)) {
    // On the optical axis (Z > 0 here since θ ≈ 0): θ_d/ρ → 1/Z.
    if (!(Z > 0.0)) return false;
    *uv = Eigen::Vector2d(fx_ * X / Z + cx_, fy_ * Y / Z + cy_);
    if (H) *H << fx_ / Z, 0.0, -fx_ * X / (Z * Z), 0.0, fy_ / Z, -fy_ * Y / (Z * Z);
    return true;
  }
  double dtd;
  const double td = thetaD(theta, &dtd);
  const double s = td / rho;
  *uv = Eigen::Vector2d(fx_ * s * X + cx_, fy_ * s * Y + cy_);
  if (H) {
    const double ds_drho = dtd * Z / (n2 * rho) - td / rho2;
    const double ds_dX = ds_drho * X / rho, ds_dY = ds_drho * Y / rho, ds_dZ = -dtd / n2;
    *H << fx_ * (s + X * ds_dX), fx_ * X * ds_dY, fx_ * X * ds_dZ,  //
        fy_ * Y * ds_dX, fy_ * (s + Y * ds_dY), fy_ * Y * ds_dZ;
  }
  return true;
}

Eigen::Vector3d EquidistantCamera::unprojectToBearing(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d m_d((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_);
  const double td = m_d.norm();
  if (td < 1e-15) return Eigen::Vector3d::UnitZ();
  double theta;
  if (!solveTheta(td, &theta)) return Eigen::Vector3d::Zero();
  const Eigen::Vector2d dir = m_d / td;
  return Eigen::Vector3d(std::sin(theta) * dir.x(), std::sin(theta) * dir.y(), std::cos(theta));
}

bool EquidistantCamera::liftToUnitPlane(const Eigen::Vector2d& uv, Eigen::Vector2d* xy) const {
  const Eigen::Vector2d m_d((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_);
  const double td = m_d.norm();
  if (td < 1e-15) {
    *xy = m_d;
    return true;
  }
  double theta;
  if (!solveTheta(td, &theta)) return false;
  if (!(theta < 0.5 * std::numbers::pi - 1e-9)) return false;
  *xy = std::tan(theta) * m_d / td;
  return true;
}

std::vector<double> EquidistantCamera::parameters() const {
  return {fx_, fy_, cx_, cy_, k_[0], k_[1], k_[2], k_[3]};
}

std::unique_ptr<CameraModel> EquidistantCamera::clone() const {
  return std::make_unique<EquidistantCamera>(*this);
}

}  // namespace imgiv::vision
