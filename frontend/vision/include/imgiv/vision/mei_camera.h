#pragma once
// MEI unified omnidirectional camera (C. Mei, P. Rives, ICRA 2007), as camodocal's
// CataCamera and VINS' model_type MEI: the point is put on the unit sphere, projected from a
// centre at distance xi behind the sphere's centre, then radial-tangential distortion:
//   s = p_c/|p_c|,  m = (s_x, s_y) / (s_z + xi),  m_d = distort(m),
//   u = gamma1 m_d,x + u0,  v = gamma2 m_d,y + v0.
// Domain: s_z > -w with w = xi for xi ≤ 1 and w = 1/xi for xi > 1 (the part of the sphere seen
// from the projection centre), and |m| inside the distortion's one-to-one radius.
#include "imgiv/vision/camera_model.h"
#include "imgiv/vision/radtan_distortion.h"

namespace imgiv::vision {

class MeiCamera final : public CameraModel {
 public:
  MeiCamera(int width, int height, double xi, double gamma1, double gamma2, double u0, double v0,
            double k1 = 0.0, double k2 = 0.0, double p1 = 0.0, double p2 = 0.0);

  bool project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* H = nullptr) const override;
  bool liftToUnitPlane(const Eigen::Vector2d& uv, Eigen::Vector2d* xy) const override;
  Eigen::Vector3d unprojectToBearing(const Eigen::Vector2d& uv) const override;
  std::string modelName() const override { return "mei"; }
  // gamma1 gamma2 u0 v0 k1 k2 p1 p2 xi
  std::vector<double> parameters() const override;
  std::unique_ptr<CameraModel> clone() const override;

  double xi() const { return xi_; }
  const RadTanDistortion& distortion() const { return distortion_; }

 private:
  double xi_, gamma1_, gamma2_, u0_, v0_;
  RadTanDistortion distortion_;
};

}  // namespace imgiv::vision
