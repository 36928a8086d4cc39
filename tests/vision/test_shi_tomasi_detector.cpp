// ShiTomasiDetector against cv::goodFeaturesToTrack (the same algorithm, OpenCV's code):
// the same corners, with and without a mask, on a real EuRoC frame and a synthetic one.
#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>
#include <utility>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "imgiv/vision/shi_tomasi_detector.h"

namespace fs = std::filesystem;
using imgiv::vision::ShiTomasiDetector;

namespace {

cv::Mat syntheticImage() {
  cv::Mat img(480, 752, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(img, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 2.5);
  for (int i = 0; i < 40; ++i)
    cv::rectangle(img, cv::Rect(rng.uniform(0, 700), rng.uniform(0, 440), rng.uniform(10, 60), rng.uniform(10, 60)),
                  cv::Scalar(rng.uniform(0, 255)), cv::FILLED);
  return img;
}

// The real recordings: $IMGIV_DATA, else their default location beside the source tree.
cv::Mat eurocFrame() {
  const char* env = std::getenv("IMGIV_DATA");
  const fs::path dir = fs::path(env ? std::string(env) : std::string(IMGIV_SOURCE_DIR) + "/../shared/data") /
                       "vision/euroc-v1_01-micro/cam0/data/1403715273262142976.png";
  return fs::exists(dir) ? cv::imread(dir.string(), cv::IMREAD_GRAYSCALE) : cv::Mat();
}

void expectSameCorners(const cv::Mat& img, const cv::Mat& mask, int n, double min_dist) {
  std::vector<cv::Point2f> ref, ours;
  cv::goodFeaturesToTrack(img, ref, n, 0.01, min_dist, mask, 3);
  ShiTomasiDetector det;
  det.detect(img, mask, n, 0.01, min_dist, 3, &ours);
  ASSERT_FALSE(ref.empty());
  std::set<std::pair<int, int>> a, b;
  for (const auto& p : ref) a.emplace(cvRound(p.x), cvRound(p.y));
  for (const auto& p : ours) b.emplace(cvRound(p.x), cvRound(p.y));
  int common = 0;
  for (const auto& p : a) common += b.count(p) ? 1 : 0;
  // Float rounding of the SIMD paths may swap near-equal strengths; nearly all must agree.
  EXPECT_GE(common, static_cast<int>(0.95 * a.size())) << "of " << a.size() << " OpenCV corners";
  EXPECT_NEAR(static_cast<double>(ours.size()), static_cast<double>(ref.size()), 0.05 * ref.size() + 1);
  for (size_t i = 0; i < ours.size(); ++i)
    for (size_t j = i + 1; j < ours.size(); ++j)
      ASSERT_GE(cv::norm(ours[i] - ours[j]), min_dist - 1e-9);
  if (!mask.empty()) {
    for (const auto& p : ours) ASSERT_TRUE(mask.at<unsigned char>(cvRound(p.y), cvRound(p.x)));
  }
}

}  // namespace

TEST(ShiTomasiDetector, MatchesGoodFeaturesToTrackOnSyntheticImage) {
  const cv::Mat img = syntheticImage();
  expectSameCorners(img, cv::Mat(), 150, 30);
  expectSameCorners(img, cv::Mat(), 500, 10);
  cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(255));
  for (int i = 0; i < 60; ++i) cv::circle(mask, cv::Point(12 * i, 8 * i), 30, cv::Scalar(0), cv::FILLED);
  expectSameCorners(img, mask, 150, 30);
}

TEST(ShiTomasiDetector, MatchesGoodFeaturesToTrackOnEurocFrame) {
  const cv::Mat img = eurocFrame();
  if (img.empty()) GTEST_SKIP() << "EuRoC excerpt not found";
  expectSameCorners(img, cv::Mat(), 150, 30);
  cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(255));
  cv::rectangle(mask, cv::Rect(100, 100, 300, 200), cv::Scalar(0), cv::FILLED);
  expectSameCorners(img, mask, 100, 20);
}

TEST(ShiTomasiDetector, FlatImageHasNoCorners) {
  ShiTomasiDetector det;
  std::vector<cv::Point2f> c;
  det.detect(cv::Mat(480, 752, CV_8UC1, cv::Scalar(128)), cv::Mat(), 150, 0.01, 30, 3, &c);
  EXPECT_TRUE(c.empty());
}
