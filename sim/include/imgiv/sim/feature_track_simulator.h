#pragma once
// FeatureTrackSimulator: what a KLT tracker with corner detection (as VINS' feature_tracker)
// would report for the scene's landmarks, frame after frame:
//  * a landmark is visible when it lies within its range, in front of the camera, on the side
//    its surface faces, projects inside the image (border_px from the edges) and the line of
//    sight is not blocked by the scene's solids;
//  * a tracked feature keeps its id while visible; it dies when its landmark leaves the image,
//    is occluded or out of range, or at random with probability
//    loss_probability + loss_probability_per_px · (image motion in px) per frame;
//  * while fewer than max_features are tracked, new features are born on visible, untracked
//    landmarks (each found with probability detection_probability per frame, in random order)
//    at least min_distance_px from every tracked feature; a landmark seen again after its
//    track died gets a new id, as a KLT tracker's re-detection would;
//  * measured (u, v) = distorted true projection + N(0, sigma_px²) per axis.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "imgiv/sim/random.h"
#include "imgiv/sim/scene.h"

namespace imgiv::vision {
class CameraModel;
}

namespace imgiv::sim {

struct FeatureTrackerParams {
  int max_features = 150;
  double min_distance_px = 25.0;
  double border_px = 2.0;
  double sigma_px = 1.0;
  double loss_probability = 0.006;
  double loss_probability_per_px = 0.0015;
  double detection_probability = 0.8;
  double min_depth_m = 0.3;
};

struct FeatureObservation {
  std::int64_t t_ns = 0;
  std::int64_t feature_id = 0;
  int landmark_id = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();       // measured (with noise, and faults when injected)
  Eigen::Vector2d uv_true = Eigen::Vector2d::Zero();  // noise-free projection
};

class FeatureTrackSimulator {
 public:
  FeatureTrackSimulator(const Scene& scene, const vision::CameraModel& camera,
                        const FeatureTrackerParams& params, std::uint64_t seed);

  /// The features of one frame taken with camera pose (R_wc, p_wc); appended to *out in
  /// increasing feature_id order.
  void step(std::int64_t t_ns, const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& p_wc,
            std::vector<FeatureObservation>* out);

  /// Landmark visibility test used by step (public for the tests).
  bool visible(const Landmark& l, const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& p_wc,
               Eigen::Vector2d* uv, bool check_occlusion = true) const;

  std::int64_t featuresBorn() const { return next_id_; }

 private:
  struct Track {
    std::int64_t id;
    int landmark;
    Eigen::Vector2d uv_prev;
  };
  const Scene& scene_;
  const vision::CameraModel& camera_;
  FeatureTrackerParams params_;
  Rng rng_track_, rng_noise_;
  std::vector<Track> tracks_;
  std::vector<std::int64_t> landmark_track_;  // landmark -> current feature id, -1 if none
  std::int64_t next_id_ = 0;
};

}  // namespace imgiv::sim
