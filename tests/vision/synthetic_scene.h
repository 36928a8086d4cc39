#pragma once
// A synthetic textured scene for the tracker tests, rendered with OpenCV alone: a wall at
// z = 6 m and a floor at y = 1.5 m (world frame = first camera frame: x right, y down,
// z forward), each with its own smooth random texture, seen by the EuRoC cam0 intrinsics
// (pinhole + radial-tangential). Each pixel's ray comes from cv::undistortPoints, the true
// projection of a scene point from cv::projectPoints: the ground truth does not use imgiv's
// camera models.
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace imgiv::vision::testing {

class SyntheticScene {
 public:
  static constexpr int kWidth = 752, kHeight = 480;
  static constexpr double kWallZ = 6.0, kFloorY = 1.5;
  static constexpr double kTexel = 0.01;            // m
  static constexpr double kXMin = -8.0, kXMax = 8.0;
  static constexpr double kWallYMin = -6.0;         // wall spans y in [kWallYMin, kFloorY]
  static constexpr double kFloorZMin = 0.3;         // floor spans z in [kFloorZMin, kWallZ]

  SyntheticScene() {
    K_ = cv::Matx33d(458.654, 0, 367.215, 0, 457.296, 248.375, 0, 0, 1);
    D_ = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
    // Texture atlas: wall on top, floor below.
    wall_cols_ = static_cast<int>((kXMax - kXMin) / kTexel);
    wall_rows_ = static_cast<int>((kFloorY - kWallYMin) / kTexel);
    floor_rows_ = static_cast<int>((kWallZ - kFloorZMin) / kTexel);
    atlas_.create(wall_rows_ + floor_rows_, wall_cols_, CV_8UC1);
    cv::RNG rng(20261214);
    cv::Mat noise(atlas_.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    cv::Mat coarse, fine;
    cv::GaussianBlur(noise, coarse, cv::Size(0, 0), 6.0);
    cv::GaussianBlur(noise, fine, cv::Size(0, 0), 2.0);
    cv::Mat tex = 128.0 + 900.0 * coarse + 120.0 * fine;
    tex.convertTo(atlas_, CV_8U);
    for (int i = 0; i < 600; ++i) {  // blobs and boxes: strong corners
      const cv::Point c(rng.uniform(0, atlas_.cols), rng.uniform(0, atlas_.rows));
      const int s = rng.uniform(8, 40);
      if (i % 2)
        cv::rectangle(atlas_, cv::Rect(c.x, c.y, s, s), cv::Scalar(rng.uniform(0, 255)), cv::FILLED);
      else
        cv::circle(atlas_, c, s / 2, cv::Scalar(rng.uniform(0, 255)), cv::FILLED);
    }
    cv::GaussianBlur(atlas_, atlas_, cv::Size(0, 0), 1.2);
    // Rays of every pixel, once: the intrinsics do not change.
    std::vector<cv::Point2f> px;
    px.reserve(static_cast<size_t>(kWidth) * kHeight);
    for (int v = 0; v < kHeight; ++v)
      for (int u = 0; u < kWidth; ++u) px.emplace_back(static_cast<float>(u), static_cast<float>(v));
    cv::undistortPoints(px, rays_, K_, D_, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-10));
  }

  // First scene point hit by the ray from p_w along d_w; false when none.
  bool intersect(const Eigen::Vector3d& p_w, const Eigen::Vector3d& d_w, Eigen::Vector3d* hit,
                 double* atlas_x = nullptr, double* atlas_y = nullptr) const {
    double best = 1e300;
    int which = -1;
    if (d_w.z() > 1e-12) {
      const double t = (kWallZ - p_w.z()) / d_w.z();
      const Eigen::Vector3d q = p_w + t * d_w;
      if (t > 0 && q.x() > kXMin && q.x() < kXMax && q.y() > kWallYMin && q.y() < kFloorY) best = t, which = 0;
    }
    if (d_w.y() > 1e-12) {
      const double t = (kFloorY - p_w.y()) / d_w.y();
      const Eigen::Vector3d q = p_w + t * d_w;
      if (t > 0 && t < best && q.x() > kXMin && q.x() < kXMax && q.z() > kFloorZMin && q.z() < kWallZ)
        best = t, which = 1;
    }
    if (which < 0) return false;
    *hit = p_w + best * d_w;
    if (atlas_x && atlas_y) {
      *atlas_x = (hit->x() - kXMin) / kTexel;
      *atlas_y = which == 0 ? (hit->y() - kWallYMin) / kTexel : wall_rows_ + (hit->z() - kFloorZMin) / kTexel;
    }
    return true;
  }

  // The image seen from camera pose (R_wc, p_wc), with Gaussian noise of noise_sigma grey levels.
  cv::Mat render(const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& p_wc, double noise_sigma,
                 cv::RNG& rng) const {
    cv::Mat map_x(kHeight, kWidth, CV_32F), map_y(kHeight, kWidth, CV_32F);
    for (int v = 0; v < kHeight; ++v)
      for (int u = 0; u < kWidth; ++u) {
        const cv::Point2f& r = rays_[static_cast<size_t>(v) * kWidth + u];
        const Eigen::Vector3d d = R_wc * Eigen::Vector3d(r.x, r.y, 1.0);
        Eigen::Vector3d hit;
        double ax = -100, ay = -100;
        intersect(p_wc, d, &hit, &ax, &ay);
        map_x.at<float>(v, u) = static_cast<float>(ax - 0.5);  // texel centres
        map_y.at<float>(v, u) = static_cast<float>(ay - 0.5);
      }
    cv::Mat img;
    cv::remap(atlas_, img, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    if (noise_sigma > 0) {
      cv::Mat n(img.size(), CV_16S);
      rng.fill(n, cv::RNG::NORMAL, 0.0, noise_sigma);
      cv::Mat s;
      img.convertTo(s, CV_16S);
      s += n;
      s.convertTo(img, CV_8U);
    }
    return img;
  }

  // Scene point seen at distorted pixel uv from (R_wc, p_wc); false when the ray hits nothing.
  bool backProject(const Eigen::Vector2d& uv, const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& p_wc,
                   Eigen::Vector3d* p_w) const {
    std::vector<cv::Point2d> in{{uv.x(), uv.y()}}, out;
    cv::undistortPoints(in, out, K_, D_, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
    return intersect(p_wc, R_wc * Eigen::Vector3d(out[0].x, out[0].y, 1.0), p_w);
  }

  // True distorted projection by cv::projectPoints; false behind the camera.
  bool project(const Eigen::Vector3d& p_w, const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& p_wc,
               Eigen::Vector2d* uv) const {
    const Eigen::Vector3d p_c = R_wc.transpose() * (p_w - p_wc);
    if (p_c.z() <= 0.05) return false;
    std::vector<cv::Point3d> obj{{p_c.x(), p_c.y(), p_c.z()}};
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K_, D_, img);
    *uv = Eigen::Vector2d(img[0].x, img[0].y);
    return true;
  }

 private:
  cv::Matx33d K_;
  std::vector<double> D_;
  cv::Mat atlas_;
  int wall_cols_ = 0, wall_rows_ = 0, floor_rows_ = 0;
  std::vector<cv::Point2f> rays_;
};

// A smooth camera path: frame k of n at 20 Hz.
struct CameraPose {
  Eigen::Matrix3d R_wc;
  Eigen::Vector3d p_wc;
};

inline CameraPose smoothPath(int k, int n, double yaw_amplitude = 0.08) {
  const double s = 2.0 * M_PI * k / n;
  CameraPose pose;
  pose.p_wc = Eigen::Vector3d(0.4 * std::sin(s), 0.1 * std::sin(2 * s), 0.6 * k / n);
  pose.R_wc = (Eigen::AngleAxisd(yaw_amplitude * std::sin(s), Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(0.03 * std::sin(2 * s), Eigen::Vector3d::UnitX()) *
               Eigen::AngleAxisd(0.02 * std::cos(s), Eigen::Vector3d::UnitZ()))
                  .toRotationMatrix();
  return pose;
}

}  // namespace imgiv::vision::testing
