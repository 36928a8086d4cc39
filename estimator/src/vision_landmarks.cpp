#include "imgiv/estimator/vision_landmarks.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Cholesky>

#include "imgiv/core/rot3.h"
#include "imgiv/core/schur_marginalization.h"
#include "imgiv/factors/inverse_depth_factor.h"

namespace imgiv::estimator {

using namespace imgiv::symbol_shorthand;

namespace {

// Every factor of a landmark carries one observation's pixel noise, mapped to the unit plane
// through the camera's projection at that observation (inverse_depth_factor.h); the anchor
// bearing is a state observed by its own factor, so no noise is shared between factors.
// An observation's own sigma_px (a time-compensated one's) replaces the camera's.
factors::InverseDepthFactor::Options factorOptions(const CameraOptions& cam, const Eigen::Matrix2d& pixel_jacobian,
                                                   double sigma_px) {
  factors::InverseDepthFactor::Options fo;
  fo.fx = cam.fx;
  fo.fy = cam.fy;
  fo.sigma_px = sigma_px > 0.0 ? sigma_px : cam.sigma_px;
  fo.anchor_bearing_state = true;
  if (!pixel_jacobian.isZero()) fo.pixel_jacobian = pixel_jacobian;
  return fo;
}

}  // namespace

void VisionLandmarks::addFrame(double t, const std::vector<FeatureObservation>& features, double t_keep) {
  frames_.add(t, features, t_keep);
}

CameraFrameStats VisionLandmarks::frameStats() const {
  CameraFrameStats s = stats_;
  s.frames = frames_.received();
  return s;
}

bool VisionLandmarks::parallaxReached(double t, double parallax_px, int min_tracked) const {
  if (last_keyframe_features_.empty()) return false;
  const std::optional<KeyframeFrame> frame = frameAt(t);
  if (!frame) return false;
  // Mean pixel displacement of the shared features (VINS-Mono's parallax, no rotation compensation).
  double sum_px = 0.0;
  int shared = 0;
  for (const FeatureObservation& f : frame->features) {
    auto it = last_keyframe_features_.find(f.id);
    if (it == last_keyframe_features_.end() || !f.point.allFinite()) continue;
    const Eigen::Vector2d d = f.point - it->second;
    sum_px += std::hypot(d.x() * opt_.fx, d.y() * opt_.fy);
    ++shared;
  }
  if (shared < min_tracked) return true;
  return sum_px / shared >= parallax_px;
}

double VisionLandmarks::parallaxCos(const WindowUpdate& values, std::uint64_t a, const Eigen::Vector2d& uv_a,
                                    std::uint64_t k, const Eigen::Vector2d& uv_k) const {
  const Eigen::Matrix3d R_ic = opt_.T_imu_cam.rotation().matrix();
  const Eigen::Vector3d da = values.at<Rot3>(Q(a)).matrix() * R_ic * uv_a.homogeneous();
  const Eigen::Vector3d dk = values.at<Rot3>(Q(k)).matrix() * R_ic * uv_k.homogeneous();
  return da.normalized().dot(dk.normalized());
}

std::optional<double> VisionLandmarks::triangulateInverseDepth(const WindowUpdate& values, std::uint64_t a,
                                                               const Eigen::Vector2d& uv_a, std::uint64_t k,
                                                               const Eigen::Vector2d& uv_k) const {
  if (parallaxCos(values, a, uv_a, k, uv_k) > std::cos(opt_.min_parallax_rad)) return std::nullopt;
  const Rot3 Ra = values.at<Rot3>(Q(a)), Rk = values.at<Rot3>(Q(k));
  const Eigen::Matrix3d Rca = Ra.matrix() * opt_.T_imu_cam.rotation().matrix();
  const Eigen::Matrix3d Rck = Rk.matrix() * opt_.T_imu_cam.rotation().matrix();
  const Eigen::Vector3d pa = values.at<Eigen::Vector3d>(P(a)) + Ra.matrix() * opt_.T_imu_cam.translation();
  const Eigen::Vector3d pk = values.at<Eigen::Vector3d>(P(k)) + Rk.matrix() * opt_.T_imu_cam.translation();
  const Eigen::Vector3d da = Rca * uv_a.homogeneous(), dk = Rck * uv_k.homogeneous();
  // Closest points of the two rays: pa + s da ≈ pk + u dk (least squares in s, u); s is the
  // depth in the anchor camera because da's camera-frame z component is 1.
  Eigen::Matrix<double, 3, 2> M;
  M << da, -dk;
  const Eigen::Vector2d su = (M.transpose() * M).ldlt().solve(M.transpose() * (pk - pa));
  if (!(su(0) >= opt_.min_depth_m && su(0) <= opt_.max_depth_m && su(1) > 0.0)) return std::nullopt;
  return 1.0 / su(0);
}

bool VisionLandmarks::hasParallax(const WindowUpdate& values, const Track& track) const {
  const double cos_min = std::cos(opt_.min_parallax_rad);
  return std::any_of(track.later.begin(), track.later.end(), [&](const auto& obs) {
    return parallaxCos(values, track.anchor, track.anchor_uv, obs.first, obs.second.point) <= cos_min;
  });
}

void VisionLandmarks::addObservation(std::int64_t id, const Track& track, std::uint64_t k,
                                     const FeatureObservation& obs, WindowUpdate& update) const {
  update.add(std::make_shared<factors::InverseDepthFactor>(P(track.anchor), Q(track.anchor), P(k), Q(k), track.key,
                                                           track.anchor_uv, obs.point, opt_.T_imu_cam,
                                                           factorOptions(opt_, obs.pixel_jacobian, obs.sigma_px), id),
             k);
}

void VisionLandmarks::insertLandmark(std::int64_t id, Track& track, const Eigen::Vector3d& value,
                                     WindowUpdate& update) {
  // Re-anchored or marginalized: a new key each time (the smoother's values cannot be
  // overwritten, and the key of a re-anchored landmark leaves with its last factor in the same
  // update). Dropped, a feature enters the window once, under its id.
  track.key = opt_.landmark_exit == LandmarkExit::kDrop ? L(static_cast<std::uint64_t>(id)) : L(next_landmark_++);
  feature_of_[track.key] = id;
  update.insert(track.key, value);
  update.add(std::make_shared<factors::InverseDepthAnchorFactor>(track.key, track.anchor_uv,
                                                                 factorOptions(opt_, track.anchor_jacobian, track.anchor_sigma_px),
                                                                 id),
             track.anchor);
  for (const auto& [j, obs] : track.later) addObservation(id, track, j, obs, update);
  track.in_window = true;
  ++in_window_;
}

void VisionLandmarks::addKeyframe(std::uint64_t k, double t, WindowUpdate& update) {
  const std::optional<KeyframeFrame> frame = frameAt(t);
  last_keyframe_features_.clear();
  if (!frame) {
    ++stats_.keyframes_without_frame;
    return;
  }
  ++stats_.taken;
  stats_.taken_compensated += frame->compensated;
  stats_.observations_without_velocity += frame->without_velocity;
  for (const FeatureObservation& f : frame->features)
    if (f.point.allFinite()) last_keyframe_features_[f.id] = f.point;
  for (const FeatureObservation& f : frame->features) {
    if (!f.point.allFinite()) continue;
    ++stats_.observations;
    auto it = tracks_.find(f.id);
    if (it == tracks_.end()) {
      tracks_.emplace(f.id, Track{k, f.point, f.pixel_jacobian, f.sigma_px, 0, false, false, {}});
      continue;
    }
    Track& tr = it->second;
    if (tr.dropped) continue;
    tr.later.emplace_back(k, f);
    if (tr.in_window) {
      addObservation(f.id, tr, k, f, update);
      continue;
    }
    const std::optional<double> rho = triangulateInverseDepth(update, tr.anchor, tr.anchor_uv, k, f.point);
    if (rho) insertLandmark(f.id, tr, Eigen::Vector3d(tr.anchor_uv.x(), tr.anchor_uv.y(), *rho), update);
  }
}

bool VisionLandmarks::reanchor(std::int64_t id, Track& track, WindowUpdate& update, std::vector<Key>& leaving) {
  if (track.later.empty()) return false;
  const auto [j, obs_j] = track.later.front();
  std::optional<Eigen::Vector3d> value;  // (x, y, λ) in the new anchor's camera
  if (track.in_window) {
    // The point at the present estimate, in the world and then in camera j.
    const Eigen::Vector3d l = update.at<Eigen::Vector3d>(track.key);
    const Pose3 T_wca = Pose3(update.at<Rot3>(Q(track.anchor)), update.at<Eigen::Vector3d>(P(track.anchor))) *
                        opt_.T_imu_cam;
    const Pose3 T_wcj = Pose3(update.at<Rot3>(Q(j)), update.at<Eigen::Vector3d>(P(j))) * opt_.T_imu_cam;
    const Eigen::Vector3d p_cj = T_wcj.transformTo(T_wca.transformFrom(Eigen::Vector3d(l.x(), l.y(), 1.0) / l.z()));
    if (p_cj.z() > opt_.min_depth_m) value = Eigen::Vector3d(p_cj.x() / p_cj.z(), p_cj.y() / p_cj.z(), 1.0 / p_cj.z());
    leaving.push_back(track.key);
    feature_of_.erase(track.key);
    track.in_window = false;
    --in_window_;
    // Behind (or at) the new anchor's camera: not representable there, the track is forgotten.
    if (!value) return false;
  }
  track.anchor = j;
  track.anchor_uv = obs_j.point;
  track.anchor_jacobian = obs_j.pixel_jacobian;
  track.anchor_sigma_px = obs_j.sigma_px;
  track.later.erase(track.later.begin());
  // With the new anchor's observation alone, or later ones within min_parallax_rad of it, the
  // inverse depth is unobserved or nearly so: LM then wanders along it (20 iterations without
  // converging, λ driven to 0 and the landmark dropped). The track waits, out of the window, for
  // a later keyframe to triangulate it again, as a new track does.
  if (value && hasParallax(update, track)) {
    insertLandmark(id, track, *value, update);
    ++reanchored_;
  }
  return true;
}

void VisionLandmarks::dropAnchoredIn(std::uint64_t k, WindowUpdate& update) {
  // The landmarks anchored in k are marginalized with it (the default), re-anchored
  // (only the observation in k is lost, and with it vision's hold on the gyro bias: the file
  // comment of the header) or dropped.
  std::vector<Key> leaving;  // the old keys, whose factors leave in one pass over the graph
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    Track& track = it->second;
    if (track.anchor != k) { ++it; continue; }
    if (opt_.landmark_exit == LandmarkExit::kMarginalize) {
      // Into the prior with the keyframe; the feature's next observation starts a new track.
      if (track.in_window) {
        update.marginalize(track.key);
        feature_of_.erase(track.key);
        --in_window_;
      }
      it = tracks_.erase(it);
      continue;
    }
    if (opt_.landmark_exit == LandmarkExit::kDrop) {
      // The landmark leaves with its factors, and the track is forgotten.
      if (track.in_window) {
        leaving.push_back(track.key);
        feature_of_.erase(track.key);
        --in_window_;
      }
      it = tracks_.erase(it);
      continue;
    }
    if (track.dropped || !reanchor(it->first, track, update, leaving))
      it = tracks_.erase(it);
    else
      ++it;
  }
  // A pass per landmark was 5 % of a keyframe. The new keys' factors are not touched.
  if (!leaving.empty()) update.removeTouching(leaving);
}

int VisionLandmarks::dropInvalid(WindowUpdate& update) {
  const FactorGraph& graph = update.window().graph();
  const Values& values = update.window().values();
  // One pass over the graph: the landmarks of the factors on a landmark that cannot be evaluated
  // (factorsTouching per landmark walked the whole graph once for each of them, every keyframe).
  constexpr char kLandmark = symbolChr(L(0));
  std::set<std::int64_t> invalid;
  // Past drop_depth_m: the inverse depth is ~0 and LM steps towards λ ≤ 0 are all rejected (a
  // 5 px bias on every feature pushed landmarks to 1e-6..3e-4 m⁻¹ and stalled the window for 10 s).
  // Nearer than min_depth_m, the entry bound: the point has run into the camera (CameraOptions).
  const double min_inverse_depth = 1.0 / opt_.drop_depth_m, max_inverse_depth = 1.0 / opt_.min_depth_m;
  for (const auto& [id, track] : tracks_) {
    if (!track.in_window || !values.exists(track.key)) continue;
    const double rho = values.at<Eigen::Vector3d>(track.key)(2);
    if (!(rho >= min_inverse_depth && rho <= max_inverse_depth)) invalid.insert(id);
  }
  for (const auto& f : graph.slots()) {
    if (!f) continue;
    const bool on_landmark =
        std::any_of(f->keys().begin(), f->keys().end(), [&](Key key) { return symbolChr(key) == kLandmark; });
    if (!on_landmark || std::isfinite(f->error(values))) continue;
    for (Key key : f->keys())
      if (symbolChr(key) == kLandmark && feature_of_.count(key)) invalid.insert(feature_of_.at(key));
  }
  int dropped = 0;
  for (std::int64_t id : invalid) {
    const auto it = tracks_.find(id);
    if (it == tracks_.end() || !it->second.in_window) continue;
    Track& track = it->second;
    // Its value leaves the window with its last factor.
    for (FactorHandle h : factorsTouching(graph, {track.key})) update.remove(h);
    feature_of_.erase(track.key);
    // The track stays, out of the window: its later observations are not re-triangulated
    // against an anchor whose bearing already failed.
    track.in_window = false;
    track.later.clear();
    track.dropped = true;
    --in_window_;
    ++dropped;
  }
  dropped_ += dropped;
  return dropped;
}

void VisionLandmarks::forgetWindow() {
  last_keyframe_features_.clear();
  tracks_.clear();
  feature_of_.clear();
  next_landmark_ = 0;
  in_window_ = 0;
}

}  // namespace imgiv::estimator
