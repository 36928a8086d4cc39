#include "imgiv/vision/camera_model.h"

#include <stdexcept>
#include <string>

namespace imgiv::vision {

CameraModel::CameraModel(int width, int height) : width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("CameraModel: image size must be positive, got " +
                                std::to_string(width) + "x" + std::to_string(height));
}

Eigen::Matrix4d CameraModel::T_imu_cam() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R_imu_cam_;
  T.topRightCorner<3, 1>() = t_imu_cam_;
  return T;
}

void CameraModel::setExtrinsic(const Eigen::Matrix3d& R_imu_cam, const Eigen::Vector3d& t_imu_cam) {
  R_imu_cam_ = R_imu_cam;
  t_imu_cam_ = t_imu_cam;
  has_extrinsic_ = true;
}

}  // namespace imgiv::vision
