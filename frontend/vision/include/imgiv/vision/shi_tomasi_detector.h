#pragma once
// Shi-Tomasi corners ("good features to track", Shi & Tomasi, CVPR 1994), the algorithm of
// cv::goodFeaturesToTrack with its defaults (3x3 Sobel, unnormalized box window, 3x3
// non-maximum suppression, a quality threshold relative to the best corner in the mask, greedy
// minimum distance in order of strength), written over buffers that live as long as the
// detector: a 752x480 frame then allocates nothing, where OpenCV's call allocates ~7 MB of
// temporaries per frame (page faults cost more than the arithmetic on a virtual machine).
#include <vector>

#include <opencv2/core.hpp>

namespace imgiv::vision {

class ShiTomasiDetector {
 public:
  // gray: 8-bit single channel. mask: empty or 8-bit, same size, corners only where nonzero.
  // Returns at most max_corners corners, strongest first, pairwise at least min_distance apart.
  // A corner's strength (the smaller eigenvalue, in cv::cornerMinEigenVal's units) must exceed
  // quality_level times the strongest in the mask and, when > 0, min_eigenvalue: the relative
  // threshold alone accepts pure sensor noise where the mask leaves only flat image.
  void detect(const cv::Mat& gray, const cv::Mat& mask, int max_corners, double quality_level,
              double min_distance, int block_size, std::vector<cv::Point2f>* corners,
              double min_eigenvalue = 0.0);

 private:
  cv::Mat dx_, dy_, cov_, cov_box_, eig_, dilated_;
  std::vector<const float*> candidates_;
  std::vector<std::vector<cv::Point2f>> grid_;
};

}  // namespace imgiv::vision
