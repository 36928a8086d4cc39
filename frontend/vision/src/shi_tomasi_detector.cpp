#include "imgiv/vision/shi_tomasi_detector.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace imgiv::vision {

void ShiTomasiDetector::detect(const cv::Mat& gray, const cv::Mat& mask, int max_corners,
                               double quality_level, double min_distance, int block_size,
                               std::vector<cv::Point2f>* corners, double min_eigenvalue) {
  corners->clear();
  if (gray.empty() || gray.type() != CV_8UC1)
    throw std::invalid_argument("ShiTomasiDetector: need an 8-bit single-channel image");
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != gray.size()))
    throw std::invalid_argument("ShiTomasiDetector: mask must be 8-bit and the image's size");
  if (max_corners <= 0) return;
  const int rows = gray.rows, cols = gray.cols;

  // Structure tensor: Sobel gradients scaled as OpenCV's cornerEigenValsVecs, summed over a
  // block_size window; the smaller eigenvalue of [[a, b], [b, c]] is (a + c)/2 - √(((a - c)/2)² + b²).
  const double scale = 1.0 / (4.0 * block_size * 255.0);
  cv::Sobel(gray, dx_, CV_32F, 1, 0, 3, scale, 0, cv::BORDER_DEFAULT);
  cv::Sobel(gray, dy_, CV_32F, 0, 1, 3, scale, 0, cv::BORDER_DEFAULT);
  cov_.create(rows, cols, CV_32FC3);
  for (int y = 0; y < rows; ++y) {
    const float* gx = dx_.ptr<float>(y);
    const float* gy = dy_.ptr<float>(y);
    float* c = cov_.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      c[3 * x] = gx[x] * gx[x];
      c[3 * x + 1] = gx[x] * gy[x];
      c[3 * x + 2] = gy[x] * gy[x];
    }
  }
  cv::boxFilter(cov_, cov_box_, CV_32F, cv::Size(block_size, block_size), cv::Point(-1, -1), false,
                cv::BORDER_DEFAULT);
  eig_.create(rows, cols, CV_32F);
  float max_val = 0.0f;
  for (int y = 0; y < rows; ++y) {
    const float* c = cov_box_.ptr<float>(y);
    const unsigned char* m = mask.empty() ? nullptr : mask.ptr<unsigned char>(y);
    float* e = eig_.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      const float a = c[3 * x] * 0.5f, b = c[3 * x + 1], cc = c[3 * x + 2] * 0.5f;
      e[x] = (a + cc) - std::sqrt((a - cc) * (a - cc) + b * b);
      if ((!m || m[x]) && e[x] > max_val) max_val = e[x];
    }
  }
  if (!(max_val > 0.0f)) return;
  const float threshold = static_cast<float>(std::max(max_val * quality_level, min_eigenvalue));

  // Local maxima of the 3x3 neighbourhood above the threshold, inside the mask.
  cv::dilate(eig_, dilated_, cv::Mat());
  candidates_.clear();
  for (int y = 1; y < rows - 1; ++y) {
    const float* e = eig_.ptr<float>(y);
    const float* d = dilated_.ptr<float>(y);
    const unsigned char* m = mask.empty() ? nullptr : mask.ptr<unsigned char>(y);
    for (int x = 1; x < cols - 1; ++x)
      if (e[x] > threshold && e[x] == d[x] && (!m || m[x])) candidates_.push_back(e + x);
  }
  // Strongest first; equal strengths in raster order.
  std::sort(candidates_.begin(), candidates_.end(),
            [](const float* a, const float* b) { return *a > *b || (*a == *b && a < b); });

  const size_t step = eig_.step / sizeof(float);
  const float* base = eig_.ptr<float>(0);
  auto pointOf = [&](const float* p) {
    const std::ptrdiff_t ofs = p - base;
    return cv::Point2f(static_cast<float>(ofs % static_cast<std::ptrdiff_t>(step)),
                       static_cast<float>(ofs / static_cast<std::ptrdiff_t>(step)));
  };
  if (min_distance < 1.0) {
    for (size_t i = 0; i < candidates_.size() && static_cast<int>(corners->size()) < max_corners; ++i)
      corners->push_back(pointOf(candidates_[i]));
    return;
  }
  // Greedy selection on a grid of min_distance cells: a candidate is kept when no kept corner
  // in the neighbouring cells is closer than min_distance.
  const int cell = static_cast<int>(std::lround(min_distance));
  const int gw = (cols + cell - 1) / cell, gh = (rows + cell - 1) / cell;
  grid_.resize(static_cast<size_t>(gw) * gh);
  for (auto& g : grid_) g.clear();
  const double d2 = min_distance * min_distance;
  for (const float* c : candidates_) {
    const cv::Point2f p = pointOf(c);
    const int cx = static_cast<int>(p.x) / cell, cy = static_cast<int>(p.y) / cell;
    bool good = true;
    for (int yy = std::max(cy - 1, 0); good && yy <= std::min(cy + 1, gh - 1); ++yy)
      for (int xx = std::max(cx - 1, 0); good && xx <= std::min(cx + 1, gw - 1); ++xx)
        for (const cv::Point2f& q : grid_[static_cast<size_t>(yy) * gw + xx]) {
          const double dx = q.x - p.x, dy = q.y - p.y;
          if (dx * dx + dy * dy < d2) {
            good = false;
            break;
          }
        }
    if (!good) continue;
    grid_[static_cast<size_t>(cy) * gw + cx].push_back(p);
    corners->push_back(p);
    if (static_cast<int>(corners->size()) >= max_corners) break;
  }
}

}  // namespace imgiv::vision
