#pragma once
// CameraModel: the interface every intrinsic camera model of imgiv implements, plus the
// camera's extrinsic T_imu_cam and its nominal rate and pixel noise.
//
// Frames: p_c is a point in the camera frame (z along the optical axis, x right, y down);
// (u, v) are distorted pixel coordinates with the origin at the centre of the top-left pixel,
// as OpenCV, Kalibr and camodocal use them. T_imu_cam maps camera coordinates to IMU (body)
// coordinates: p_imu = R_imu_cam p_c + t_imu_cam (EuRoC's T_BS, VINS' extrinsicRotation/
// extrinsicTranslation).
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace YAML {
class Node;
}

namespace imgiv::vision {

class CameraModel {
 public:
  virtual ~CameraModel() = default;

  int width() const { return width_; }
  int height() const { return height_; }

  // Projects p_c to distorted pixel coordinates. Returns false when the point cannot be imaged
  // by the model (behind the camera, or outside the domain where the model is one-to-one);
  // then *uv and *H are left unspecified. A point that projects outside the image bounds is
  // still projected (true): use isInImage() for visibility. H = d(uv)/d(p_c), analytic.
  virtual bool project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
                       Eigen::Matrix<double, 2, 3>* H = nullptr) const = 0;

  // Undistorts a pixel to the normalized image plane z = 1: xy = (x/z, y/z) of its ray.
  // Returns false when the pixel is outside the model's domain or its ray does not point
  // in front of the camera (z <= 0, possible for fisheye and omnidirectional models).
  virtual bool liftToUnitPlane(const Eigen::Vector2d& uv, Eigen::Vector2d* xy) const = 0;

  // Unit bearing vector of the pixel's ray in the camera frame; the zero vector when the pixel
  // is outside the model's domain. Unlike liftToUnitPlane, works for rays with z <= 0.
  virtual Eigen::Vector3d unprojectToBearing(const Eigen::Vector2d& uv) const = 0;

  // "pinhole-radtan", "equidistant" or "mei", as in the dataset's config.yaml.
  virtual std::string modelName() const = 0;
  // The intrinsic parameters in the order of config.yaml: intrinsics, then distortion, then
  // (mei only) xi.
  virtual std::vector<double> parameters() const = 0;
  virtual std::unique_ptr<CameraModel> clone() const = 0;

  // True when uv lies inside the image, at least border_px from its edges.
  bool isInImage(const Eigen::Vector2d& uv, double border_px = 0.0) const {
    return uv.x() >= border_px && uv.y() >= border_px && uv.x() <= width_ - 1.0 - border_px &&
           uv.y() <= height_ - 1.0 - border_px;
  }

  // Extrinsic camera -> IMU. Identity / zero, and hasExtrinsic() false, unless the file had one.
  const Eigen::Matrix3d& R_imu_cam() const { return R_imu_cam_; }
  const Eigen::Vector3d& t_imu_cam() const { return t_imu_cam_; }
  Eigen::Matrix4d T_imu_cam() const;
  bool hasExtrinsic() const { return has_extrinsic_; }
  void setExtrinsic(const Eigen::Matrix3d& R_imu_cam, const Eigen::Vector3d& t_imu_cam);

  // Nominal frame rate [Hz] and pixel noise [px]; 0 when the file does not give them.
  double rateHz() const { return rate_hz_; }
  double sigmaPx() const { return sigma_px_; }
  void setRateHz(double rate_hz) { rate_hz_ = rate_hz; }
  void setSigmaPx(double sigma_px) { sigma_px_ = sigma_px; }

 protected:
  CameraModel(int width, int height);

 private:
  int width_;
  int height_;
  Eigen::Matrix3d R_imu_cam_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_imu_cam_ = Eigen::Vector3d::Zero();
  bool has_extrinsic_ = false;
  double rate_hz_ = 0.0;
  double sigma_px_ = 0.0;
};

// Reads a camera from a YAML file in any of these formats (detected from the keys):
//  (a) the imgiv dataset config.yaml: top-level `cam0:` with model, width, height,
//      intrinsics, distortion, xi (mei), T_imu_cam (16 numbers, row-major), rate_hz, sigma_px;
//  (b) an EuRoC/Kalibr sensor.yaml (camera_model, intrinsics, distortion_model,
//      distortion_coefficients, resolution, T_BS) or a Kalibr camchain (cam0: ..., T_cam_imu);
//  (c) a VINS/camodocal camera YAML (model_type MEI, PINHOLE or KANNALA_BRANDT, with the
//      OpenCV `%YAML:1.0` directive and `!!opencv-matrix` tags; extrinsicRotation/Translation).
// Throws std::runtime_error naming the file and the field when something is missing or wrong.
std::unique_ptr<CameraModel> loadCameraModel(const std::string& yaml_path);
// The same from a parsed node: the whole document, or the `cam0` node of a config.yaml.
std::unique_ptr<CameraModel> loadCameraModel(const YAML::Node& node);

}  // namespace imgiv::vision
