#pragma once
// Pinhole camera with radial-tangential distortion: the EuRoC / Kalibr "pinhole" +
// "radial-tangential" model and OpenCV's default model with k3 = 0.
//   m = (X/Z, Y/Z),  m_d = distort(m),  u = fx m_d,x + cx,  v = fy m_d,y + cy.
#include "imgiv/vision/camera_model.h"
#include "imgiv/vision/radtan_distortion.h"

namespace imgiv::vision {

class PinholeRadTanCamera final : public CameraModel {
 public:
  PinholeRadTanCamera(int width, int height, double fx, double fy, double cx, double cy,
                      double k1 = 0.0, double k2 = 0.0, double p1 = 0.0, double p2 = 0.0);

  bool project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* H = nullptr) const override;
  bool liftToUnitPlane(const Eigen::Vector2d& uv, Eigen::Vector2d* xy) const override;
  Eigen::Vector3d unprojectToBearing(const Eigen::Vector2d& uv) const override;
  std::string modelName() const override { return "pinhole-radtan"; }
  // fx fy cx cy k1 k2 p1 p2
  std::vector<double> parameters() const override;
  std::unique_ptr<CameraModel> clone() const override;

  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  const RadTanDistortion& distortion() const { return distortion_; }

 private:
  double fx_, fy_, cx_, cy_;
  RadTanDistortion distortion_;
};

}  // namespace imgiv::vision
