#include "imgiv/sim/feature_track_simulator.h"

#include <algorithm>
#include <cmath>

#include "imgiv/vision/camera_model.h"

namespace imgiv::sim {

FeatureTrackSimulator::FeatureTrackSimulator(const Scene& scene, const vision::CameraModel& camera,
                                             const FeatureTrackerParams& params, std::uint64_t seed)
    : scene_(scene),
      camera_(camera),
      params_(params),
      rng_track_(makeRng(seed, RngStream::kTracks)),
      rng_noise_(makeRng(seed, RngStream::kCameraNoise)),
      landmark_track_(scene.landmarks().size(), -1) {}

bool FeatureTrackSimulator::visible(const Landmark& l, const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& p_wc,
                                    Eigen::Vector2d* uv, bool check_occlusion) const {
  const Eigen::Vector3d d = l.p_w - p_wc;
  const double dist2 = d.squaredNorm();
  if (dist2 > l.max_range_m * l.max_range_m) return false;
  const Eigen::Vector3d p_c = R_wc.transpose() * d;
  if (p_c.z() < params_.min_depth_m) return false;
  // Facing: the camera must be on the side the surface faces (and not at grazing incidence).
  if (!l.normal_w.isZero() && -l.normal_w.dot(d) < 0.1 * std::sqrt(dist2)) return false;
  if (!camera_.project(p_c, uv)) return false;
  if (!camera_.isInImage(*uv, params_.border_px)) return false;
  return !check_occlusion || !scene_.segmentBlocked(p_wc, l.p_w);
}

void FeatureTrackSimulator::step(std::int64_t t_ns, const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& p_wc,
                                 std::vector<FeatureObservation>* out) {
  const auto& landmarks = scene_.landmarks();
  const double cell = params_.min_distance_px;
  const int gw = static_cast<int>(std::ceil(camera_.width() / cell)) + 1;
  const int gh = static_cast<int>(std::ceil(camera_.height() / cell)) + 1;
  std::vector<std::vector<Eigen::Vector2d>> grid(static_cast<std::size_t>(gw * gh));
  auto cellOf = [&](const Eigen::Vector2d& uv) {
    const int cx = std::clamp(static_cast<int>(uv.x() / cell), 0, gw - 1);
    const int cy = std::clamp(static_cast<int>(uv.y() / cell), 0, gh - 1);
    return std::pair{cx, cy};
  };

  // 1. Continue the tracks.
  std::vector<Track> kept;
  std::vector<std::pair<Track, Eigen::Vector2d>> alive;
  kept.reserve(tracks_.size());
  for (const Track& tr : tracks_) {
    Eigen::Vector2d uv;
    const bool vis = visible(landmarks[tr.landmark], R_wc, p_wc, &uv);
    const double flow = vis ? (uv - tr.uv_prev).norm() : 0.0;
    const double p_loss = params_.loss_probability + params_.loss_probability_per_px * flow;
    const bool lost = rng_track_.uniform() < p_loss;  // drawn for every track: stable stream
    if (!vis || lost) {
      landmark_track_[tr.landmark] = -1;
      continue;
    }
    kept.push_back({tr.id, tr.landmark, uv});
    auto [cx, cy] = cellOf(uv);
    grid[cy * gw + cx].push_back(uv);
  }
  tracks_ = std::move(kept);

  // 2. Detect new features while below the maximum.
  if (static_cast<int>(tracks_.size()) < params_.max_features) {
    std::vector<std::pair<int, Eigen::Vector2d>> candidates;
    for (const Landmark& l : landmarks) {
      if (landmark_track_[l.id] >= 0) continue;
      Eigen::Vector2d uv;
      if (visible(l, R_wc, p_wc, &uv, false)) candidates.push_back({l.id, uv});
    }
    const double md2 = params_.min_distance_px * params_.min_distance_px;
    for (std::size_t i = 0; i < candidates.size() && static_cast<int>(tracks_.size()) < params_.max_features; ++i) {
      // Partial Fisher-Yates: random order of detection.
      const std::size_t j = i + static_cast<std::size_t>(rng_track_.uniformInt(candidates.size() - i));
      std::swap(candidates[i], candidates[j]);
      if (rng_track_.uniform() >= params_.detection_probability) continue;
      const auto& [lid, uv] = candidates[i];
      auto [cx, cy] = cellOf(uv);
      bool too_close = false;
      for (int y = std::max(0, cy - 1); y <= std::min(gh - 1, cy + 1) && !too_close; ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(gw - 1, cx + 1) && !too_close; ++x)
          for (const auto& q : grid[y * gw + x])
            if ((q - uv).squaredNorm() < md2) {
              too_close = true;
              break;
            }
      if (too_close) continue;
      if (scene_.segmentBlocked(p_wc, landmarks[lid].p_w)) continue;  // occlusion, checked last (costly)
      grid[cy * gw + cx].push_back(uv);
      tracks_.push_back({next_id_, lid, uv});
      landmark_track_[lid] = next_id_;
      ++next_id_;
    }
  }

  // 3. Measurements, in feature id order (tracks_ is kept in birth order).
  for (const Track& tr : tracks_) {
    FeatureObservation o;
    o.t_ns = t_ns;
    o.feature_id = tr.id;
    o.landmark_id = tr.landmark;
    o.uv_true = tr.uv_prev;
    const double nu = rng_noise_.gaussian(), nv = rng_noise_.gaussian();
    o.uv = tr.uv_prev + params_.sigma_px * Eigen::Vector2d(nu, nv);
    out->push_back(o);
  }
}

}  // namespace imgiv::sim
