#pragma once
// Equidistant fisheye (Kannala-Brandt with four coefficients), as Kalibr's "equidistant",
// OpenCV's cv::fisheye and VINS' KANNALA_BRANDT model (there with k2..k5 = our k1..k4):
//   θ = atan2(√(X²+Y²), Z),  θ_d = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸),
//   m_d = θ_d (X, Y) / √(X²+Y²),  u = fx m_d,x + cx,  v = fy m_d,y + cy.
// The domain is θ < θ_max, where θ_max ≤ π is where θ_d(θ) stops increasing; points with
// Z ≤ 0 are imaged when θ_max > π/2.
#include "imgiv/vision/camera_model.h"

namespace imgiv::vision {

class EquidistantCamera final : public CameraModel {
 public:
  EquidistantCamera(int width, int height, double fx, double fy, double cx, double cy,
                    double k1 = 0.0, double k2 = 0.0, double k3 = 0.0, double k4 = 0.0);

  bool project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* H = nullptr) const override;
  bool liftToUnitPlane(const Eigen::Vector2d& uv, Eigen::Vector2d* xy) const override;
  Eigen::Vector3d unprojectToBearing(const Eigen::Vector2d& uv) const override;
  std::string modelName() const override { return "equidistant"; }
  // fx fy cx cy k1 k2 k3 k4
  std::vector<double> parameters() const override;
  std::unique_ptr<CameraModel> clone() const override;

  double maxTheta() const { return theta_max_; }

 private:
  // θ from θ_d by Newton's method; false outside [0, θ_max).
  bool solveTheta(double theta_d, double* theta) const;
  double thetaD(double theta, double* dthetad_dtheta = nullptr) const;

  double fx_, fy_, cx_, cy_;
  double k_[4];
  double theta_max_;
};

}  // namespace imgiv::vision
