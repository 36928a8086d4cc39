#include "imgiv/vision/feature_tracker.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace imgiv::vision {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

FeatureTracker::FeatureTracker(std::shared_ptr<const CameraModel> camera, TrackerOptions options)
    : camera_(std::move(camera)), options_(options) {
  if (!camera_) throw std::invalid_argument("FeatureTracker: no camera model");
  if (options_.max_features <= 0)
    throw std::invalid_argument("FeatureTracker: max_features must be positive");
  if (options_.lk_window_px < 3 || options_.lk_pyramid_levels < 0)
    throw std::invalid_argument("FeatureTracker: bad Lucas-Kanade window or pyramid levels");
}

void FeatureTracker::reset() {
  has_prev_ = false;
  features_.clear();
  last_t_ns_.reset();
}

FrameResult FeatureTracker::skip(std::int64_t t_ns, std::string reason) {
  FrameResult r;
  r.t_ns = t_ns;
  r.skipped = true;
  r.skip_reason = std::move(reason);
  return r;
}

std::optional<std::string> FeatureTracker::checkImage(std::int64_t t_ns, const cv::Mat& image) const {
  if (image.empty()) return "empty image";
  if (image.cols != camera_->width() || image.rows != camera_->height()) {
    std::ostringstream s;
    s << "wrong resolution " << image.cols << "x" << image.rows << ", the camera is "
      << camera_->width() << "x" << camera_->height();
    return s.str();
  }
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    return "unsupported pixel type (need 8-bit gray, BGR or BGRA)";
  if (last_t_ns_ && t_ns <= *last_t_ns_) {
    std::ostringstream s;
    s << "timestamp " << t_ns << " not after the previous frame's " << *last_t_ns_;
    return s.str();
  }
  return std::nullopt;
}

void FeatureTracker::liftFeature(TrackedFeature* f) const {
  f->xy_valid = camera_->liftToUnitPlane(f->uv, &f->xy);
}

FrameResult FeatureTracker::track(std::int64_t t_ns, const cv::Mat& image,
                                  const std::optional<Eigen::Matrix3d>& R_iprev_icur) {
  const auto t_start = Clock::now();
  const double cpu_start = threadCpuMs();
  if (const auto reason = checkImage(t_ns, image)) return skip(t_ns, *reason);

  if (image.channels() == 1)
    image.copyTo(gray_);  // own copy: the caller may reuse its buffer
  else
    cv::cvtColor(image, gray_, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray_, mean, stddev);
  if (stddev[0] < options_.min_intensity_stddev) {
    std::ostringstream s;
    s << "featureless frame (intensity std dev " << stddev[0] << ")";
    return skip(t_ns, s.str());
  }
  const cv::Mat* gray_ptr = &gray_;
  if (options_.equalize) {
    static thread_local cv::Ptr<cv::CLAHE> clahe = cv::createCLAHE(3.0, cv::Size(8, 8));
    clahe->apply(gray_, equalized_);
    gray_ptr = &equalized_;
  }
  const cv::Mat& gray = *gray_ptr;

  FrameResult result;
  result.t_ns = t_ns;
  FrameStats& stats = result.stats;
  const cv::Size win(options_.lk_window_px, options_.lk_window_px);
  auto t_stage = Clock::now();
  std::vector<cv::Mat>& pyramid = pyramid_;  // reuses last-but-one frame's buffers
  cv::buildOpticalFlowPyramid(gray, pyramid, win, options_.lk_pyramid_levels, true);

  if (!features_.empty() && has_prev_) {
    const size_t n = features_.size();
    std::vector<cv::Point2f> prev_pts(n), cur_pts(n);
    for (size_t i = 0; i < n; ++i)
      prev_pts[i] = cv::Point2f(static_cast<float>(features_[i].uv.x()), static_cast<float>(features_[i].uv.y()));
    int flags = 0;
    if (R_iprev_icur) {
      // Rotation-only prediction: b_cur = R_cprev_ccurᵀ b_prev.
      const Eigen::Matrix3d& R_ic = camera_->R_imu_cam();
      const Eigen::Matrix3d R_ccur_cprev = (R_ic.transpose() * (*R_iprev_icur) * R_ic).transpose();
      for (size_t i = 0; i < n; ++i) {
        cur_pts[i] = prev_pts[i];
        const Eigen::Vector3d b = camera_->unprojectToBearing(features_[i].uv);
        Eigen::Vector2d uv;
        if (!b.isZero() && camera_->project(R_ccur_cprev * b, &uv) && camera_->isInImage(uv))
          cur_pts[i] = cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
      }
      flags = cv::OPTFLOW_USE_INITIAL_FLOW;
    }
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    options_.lk_max_iterations, options_.lk_epsilon);
    std::vector<unsigned char> status;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(prev_pyramid_, pyramid, prev_pts, cur_pts, status, err, win,
                             options_.lk_pyramid_levels, criteria, flags);
    const double b = options_.border_px;
    std::vector<size_t> keep;
    keep.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      const cv::Point2f& p = cur_pts[i];
      const bool inside = p.x >= b && p.y >= b && p.x <= gray.cols - 1 - b && p.y <= gray.rows - 1 - b;
      if (status[i] && inside) keep.push_back(i);
      else ++stats.lost_lk;
    }
    if (options_.forward_backward_check && !keep.empty()) {
      std::vector<cv::Point2f> fwd(keep.size()), back(keep.size());
      for (size_t k = 0; k < keep.size(); ++k) {
        fwd[k] = cur_pts[keep[k]];
        back[k] = prev_pts[keep[k]];
      }
      std::vector<unsigned char> status_b;
      // Seeded with the original positions: one pyramid level suffices, as in VINS.
      cv::calcOpticalFlowPyrLK(pyramid, prev_pyramid_, fwd, back, status_b, err, win, 1, criteria,
                               cv::OPTFLOW_USE_INITIAL_FLOW);
      std::vector<size_t> kept;
      kept.reserve(keep.size());
      const double thr2 = options_.fb_threshold_px * options_.fb_threshold_px;
      for (size_t k = 0; k < keep.size(); ++k) {
        const cv::Point2f d = back[k] - prev_pts[keep[k]];
        if (status_b[k] && d.x * d.x + d.y * d.y <= thr2) kept.push_back(keep[k]);
        else ++stats.rejected_fb;
      }
      keep.swap(kept);
    }
    stats.lk_ms = msSince(t_stage);
    t_stage = Clock::now();
    std::vector<TrackedFeature> next;
    next.reserve(keep.size());
    for (size_t i : keep) {
      TrackedFeature f = features_[i];
      f.uv = Eigen::Vector2d(cur_pts[i].x, cur_pts[i].y);
      ++f.track_length;
      liftFeature(&f);
      if (!f.xy_valid || !features_[i].xy_valid) {
        ++stats.lost_lk;
        continue;
      }
      next.push_back(f);
    }
    if (options_.ransac && next.size() >= 8) {
      // next keeps the order of features_, so one forward scan pairs each with its previous.
      std::vector<cv::Point2f> un_prev, un_cur;
      un_prev.reserve(next.size());
      un_cur.reserve(next.size());
      const double f = options_.ransac_focal_px;
      const double cx = 0.5 * gray.cols, cy = 0.5 * gray.rows;
      size_t j = 0;
      for (const TrackedFeature& tf : next) {
        while (features_[j].id != tf.id) ++j;
        const Eigen::Vector2d& xp = features_[j].xy;
        un_prev.emplace_back(static_cast<float>(f * xp.x() + cx), static_cast<float>(f * xp.y() + cy));
        un_cur.emplace_back(static_cast<float>(f * tf.xy.x() + cx), static_cast<float>(f * tf.xy.y() + cy));
      }
      std::vector<unsigned char> inlier;
      const cv::Mat F = cv::findFundamentalMat(un_prev, un_cur, cv::FM_RANSAC,
                                               options_.ransac_threshold_px,
                                               options_.ransac_confidence, inlier);
      if (!F.empty() && inlier.size() == next.size()) {
        std::vector<TrackedFeature> kept;
        kept.reserve(next.size());
        for (size_t k = 0; k < next.size(); ++k) {
          if (inlier[k]) kept.push_back(next[k]);
          else ++stats.rejected_ransac;
        }
        next.swap(kept);
      }
    }
    features_.swap(next);
    stats.tracked = static_cast<int>(features_.size());
    stats.ransac_ms = msSince(t_stage);
  } else {
    features_.clear();
    stats.lk_ms = msSince(t_stage);
  }

  t_stage = Clock::now();
  detectNewFeatures(gray, &stats);
  stats.detect_ms = msSince(t_stage);
  std::swap(prev_pyramid_, pyramid_);
  has_prev_ = true;
  last_t_ns_ = t_ns;
  result.features = features_;
  stats.time_ms = msSince(t_start);
  stats.cpu_ms = threadCpuMs() - cpu_start;
  return result;
}

void FeatureTracker::detectNewFeatures(const cv::Mat& gray, FrameStats* stats) {
  // Longest tracks first; a feature inside the disc of a longer one is dropped.
  std::vector<size_t> order(features_.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return features_[a].track_length > features_[b].track_length;
  });
  mask_.create(gray.size(), CV_8UC1);
  mask_.setTo(cv::Scalar(255));
  cv::Mat& mask = mask_;
  const int border = std::max(options_.border_px, 0);
  if (border > 0) {
    mask.rowRange(0, border).setTo(0);
    mask.rowRange(gray.rows - border, gray.rows).setTo(0);
    mask.colRange(0, border).setTo(0);
    mask.colRange(gray.cols - border, gray.cols).setTo(0);
  }
  const int radius = static_cast<int>(std::lround(options_.min_distance_px));
  std::vector<char> survive(features_.size(), 0);
  int kept = 0;
  for (size_t i : order) {
    const cv::Point p(static_cast<int>(std::lround(features_[i].uv.x())),
                      static_cast<int>(std::lround(features_[i].uv.y())));
    const bool free = p.x >= 0 && p.y >= 0 && p.x < gray.cols && p.y < gray.rows &&
                      mask.at<unsigned char>(p) == 255;
    // Tracks that have survived are never dropped for each other's sake beyond max_features.
    if (free && kept < options_.max_features) {
      survive[i] = 1;
      ++kept;
      if (radius > 0) cv::circle(mask, p, radius, cv::Scalar(0), cv::FILLED);
    }
  }
  std::vector<TrackedFeature> next;
  next.reserve(options_.max_features);
  for (size_t i = 0; i < features_.size(); ++i)
    if (survive[i]) next.push_back(features_[i]);
  features_.swap(next);

  const int wanted = options_.max_features - static_cast<int>(features_.size());
  if (wanted <= 0 || wanted < options_.min_new_features) return;
  std::vector<cv::Point2f> corners;
  detector_.detect(gray, mask, wanted, options_.quality_level,
                   std::max(options_.min_distance_px, 1.0), options_.corner_block_size, &corners,
                   options_.min_corner_eigenvalue);
  if (options_.subpixel_half_window > 0 && !corners.empty()) {
    const int w = options_.subpixel_half_window;
    cv::cornerSubPix(gray, corners, cv::Size(w, w), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01));
  }
  for (const cv::Point2f& c : corners) {
    TrackedFeature f;
    f.id = next_id_++;
    f.uv = Eigen::Vector2d(c.x, c.y);
    f.track_length = 1;
    liftFeature(&f);
    if (!f.xy_valid) continue;
    features_.push_back(f);
    ++stats->detected;
  }
}

}  // namespace imgiv::vision
