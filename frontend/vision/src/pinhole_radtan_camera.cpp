#include "imgiv/vision/pinhole_radtan_camera.h"

#include <cmath>
#include <stdexcept>

namespace imgiv::vision {

namespace {
constexpr double kMinDepth = 1e-9;
}

PinholeRadTanCamera::PinholeRadTanCamera(int width, int height, double fx, double fy, double cx,
                                         double cy, double k1, double k2, double p1, double p2)
    : CameraModel(width, height), fx_(fx), fy_(fy), cx_(cx), cy_(cy),
      distortion_(k1, k2, p1, p2) {
  if (!(fx > 0.0) || !(fy > 0.0))
    throw std::invalid_argument("PinholeRadTanCamera: focal lengths must be positive");
}

bool PinholeRadTanCamera::project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
                                  Eigen::Matrix<double, 2, 3>* H) const {
  const double z = p_c.z();
  if (!(z > kMinDepth)) return false;
  const double inv_z = 1.0 / z;
  const Eigen::Vector2d m(p_c.x() * inv_z, p_c.y() * inv_z);
  if (m.norm() > distortion_.maxRadius()) return false;
  Eigen::Matrix2d J_d;
  const Eigen::Vector2d m_d = distortion_.distort(m, H ? &J_d : nullptr);
  *uv = Eigen::Vector2d(fx_ * m_d.x() + cx_, fy_ * m_d.y() + cy_);
  if (H) {
    Eigen::Matrix<double, 2, 3> dm_dp;
    dm_dp << inv_z, 0.0, -m.x() * inv_z, 0.0, inv_z, -m.y() * inv_z;
    const Eigen::Matrix<double, 2, 3> dmd_dp = J_d * dm_dp;
    H->row(0) = fx_ * dmd_dp.row(0);
    H->row(1) = fy_ * dmd_dp.row(1);
  }
  return true;
}

bool PinholeRadTanCamera::liftToUnitPlane(const Eigen::Vector2d& uv, Eigen::Vector2d* xy) const {
  const Eigen::Vector2d m_d((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_);
  return distortion_.undistort(m_d, xy);
}

Eigen::Vector3d PinholeRadTanCamera::unprojectToBearing(const Eigen::Vector2d& uv) const {
  Eigen::Vector2d xy;
  if (!liftToUnitPlane(uv, &xy)) return Eigen::Vector3d::Zero();
  return Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
}

std::vector<double> PinholeRadTanCamera::parameters() const {
  return {fx_, fy_, cx_, cy_, distortion_.k1(), distortion_.k2(), distortion_.p1(),
          distortion_.p2()};
}

std::unique_ptr<CameraModel> PinholeRadTanCamera::clone() const {
  return std::make_unique<PinholeRadTanCamera>(*this);
}

}  // namespace imgiv::vision
