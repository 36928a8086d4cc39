#include "imgiv/sim/image_renderer.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "imgiv/sim/random.h"
#include "imgiv/sim/simulator.h"

namespace imgiv::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

// One landmark's sprite: a saddle (checker corner) c·tanh(a/e)·tanh(b/e) under a Gaussian
// window of σ = radius / radius_per_sigma, inside an opaque disk of the given radius (soft
// 1 px edge). Its one corner is the saddle point, the true distorted projection.
struct Sprite {
  double depth;
  double fade;  // contrast factor: 1 within the landmark's range, falling to 0 beyond
  int id;
  Eigen::Vector2d uv;
  double radius;
  // 0: a simulated feature's landmark drawn in the previous frame, 1: another landmark drawn
  // in the previous frame, 2: a simulated feature's landmark not drawn before, 3: other.
  int priority;
};

// The sprites of each frame, frame after frame (the choice depends on the previous frame).
class SpriteSelector {
 public:
  SpriteSelector(const SimulationResult& r, const RenderOptions& ro)
      : r_(r), ro_(ro), cam_(*r.rig.camera), params_(r.options.tracker),
        vis_((params_.border_px = -ro.max_radius_px, r.scene), cam_, params_, r.options.seed),
        drawn_prev_(r.scene.landmarks().size(), 0) {
    for (const auto& o : r.features) tracked_[o.t_ns].push_back(o.landmark_id);
    for (auto& [t, ids] : tracked_) std::sort(ids.begin(), ids.end());
    // Sprites whose centre lies just outside the image still show part of their disk: they
    // are drawn (and listed only when the centre is inside), so that none vanishes at the edge.
    cell_ = 2.0 * ro.max_radius_px + ro.clean_gap_px;
    gw_ = static_cast<int>(std::ceil(cam_.width() / cell_)) + 3;
    gh_ = static_cast<int>(std::ceil(cam_.height() / cell_)) + 3;
    grid_.resize(static_cast<std::size_t>(gw_ * gh_));
  }

  // The sprites of the frame with camera pose (R_wc, p_wc), farthest first (painting order).
  std::vector<Sprite> next(std::int64_t t_ns, RenderStats* stats) {
    const auto [R_wc, p_wc] = cameraPose(t_ns);
    static const std::vector<int> kNone;
    const auto tf = tracked_.find(t_ns);
    const std::vector<int>& tracked = tf == tracked_.end() ? kNone : tf->second;
    // Candidates: the landmarks the feature simulator could see (same test, occlusion by the
    // scene's solids included). Beyond its range a landmark is no longer detected there, but
    // it does not vanish from the image: it fades out over range_fade of its range, so that a
    // KLT track of it is lost as its contrast goes, not by a jump.
    std::vector<Sprite> cand;
    for (const Landmark& l : r_.scene.landmarks()) {
      Landmark far = l;
      far.max_range_m = l.max_range_m * (1.0 + ro_.range_fade);
      Eigen::Vector2d uv;
      if (!vis_.visible(far, R_wc, p_wc, &uv)) continue;
      const double depth = (l.p_w - p_wc).norm();
      const double fade =
          depth <= l.max_range_m ? 1.0 : std::clamp((far.max_range_m - depth) / (far.max_range_m - l.max_range_m), 0.0, 1.0);
      if (fade <= 0.0) continue;
      cand.push_back({depth, fade, l.id, uv, std::clamp(ro_.radius_at_1m_px / depth, ro_.min_radius_px, ro_.max_radius_px),
                      std::binary_search(tracked.begin(), tracked.end(), l.id) ? (drawn_prev_[l.id] ? 0 : 2)
                                                                               : (drawn_prev_[l.id] ? 1 : 3)});
    }
    // Greedy: the sprites of the previous frame first (no flicker; those of the simulated
    // features before the others), then the landmarks of the simulated features, then the
    // others, nearest first in each class. A sprite is kept only with a free ring of clean_gap_px to every kept
    // one: each drawn landmark gives one corner, a KLT window sees one sprite, and a landmark
    // that comes behind a nearer one's sprite is no longer drawn (nor listed). The choice is the
    // same after restrictFeaturesToDrawn: it only moves landmarks that were rejected to class 3,
    // and a rejected sprite never changes the grid.
    std::sort(cand.begin(), cand.end(), [](const Sprite& a, const Sprite& b) {
      return a.priority != b.priority ? a.priority < b.priority : a.depth < b.depth;
    });
    for (auto& g : grid_) g.clear();
    std::vector<Sprite> kept;
    for (const Sprite& s : cand) {
      const int cx = std::clamp(static_cast<int>(std::floor(s.uv.x() / cell_)) + 1, 0, gw_ - 1);
      const int cy = std::clamp(static_cast<int>(std::floor(s.uv.y() / cell_)) + 1, 0, gh_ - 1);
      bool clear = true;
      for (int y = std::max(0, cy - 1); y <= std::min(gh_ - 1, cy + 1) && clear; ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(gw_ - 1, cx + 1) && clear; ++x)
          for (int k : grid_[y * gw_ + x])
            if ((kept[k].uv - s.uv).norm() < kept[k].radius + s.radius + ro_.clean_gap_px) {
              clear = false;
              break;
            }
      if (!clear) {
        if (s.priority <= 1 && stats) ++stats->dropped_for_space;
        continue;
      }
      grid_[cy * gw_ + cx].push_back(static_cast<int>(kept.size()));
      kept.push_back(s);
    }
    std::fill(drawn_prev_.begin(), drawn_prev_.end(), 0);
    for (const Sprite& s : kept) drawn_prev_[s.id] = 1;
    if (stats) {
      stats->visible += static_cast<long>(cand.size());
      stats->drawn += static_cast<long>(kept.size());
      ++stats->frames;
    }
    std::sort(kept.begin(), kept.end(), [](const Sprite& a, const Sprite& b) { return a.depth > b.depth; });
    return kept;
  }

  std::pair<Eigen::Matrix3d, Eigen::Vector3d> cameraPose(std::int64_t t_ns) const {
    const TrajectoryState st = r_.trajectory->evaluate(static_cast<double>(t_ns - r_.t0_ns) * 1e-9);
    return {st.R_wb * cam_.R_imu_cam(), st.p_w + st.R_wb * cam_.t_imu_cam()};
  }

 private:
  const SimulationResult& r_;
  RenderOptions ro_;
  const vision::CameraModel& cam_;
  FeatureTrackerParams params_;
  FeatureTrackSimulator vis_;  // only its visibility test is used
  std::vector<char> drawn_prev_;
  std::map<std::int64_t, std::vector<int>> tracked_;  // landmarks of the simulated features, per frame
  double cell_ = 1.0;
  int gw_ = 1, gh_ = 1;
  std::vector<std::vector<int>> grid_;
};

}  // namespace

std::map<std::int64_t, std::vector<int>> drawnLandmarks(const SimulationResult& r, const RenderOptions& ro) {
  SpriteSelector sel(r, ro);
  std::map<std::int64_t, std::vector<int>> out;
  for (std::int64_t t_ns : r.camera_frames_ns) {
    std::vector<int>& ids = out[t_ns];
    for (const Sprite& s : sel.next(t_ns, nullptr))
      if (r.rig.camera->isInImage(s.uv)) ids.push_back(s.id);
    std::sort(ids.begin(), ids.end());
  }
  return out;
}

long restrictFeaturesToDrawn(SimulationResult* r, const RenderOptions& ro) {
  const auto drawn = drawnLandmarks(*r, ro);
  std::int64_t next_id = 0;
  for (const auto& o : r->features) next_id = std::max(next_id, o.feature_id + 1);
  // feature id -> (id it is written with, its previous frame was dropped)
  std::unordered_map<std::int64_t, std::pair<std::int64_t, bool>> ids;
  std::vector<FeatureObservation> kept;
  kept.reserve(r->features.size());
  long removed = 0;
  for (const FeatureObservation& o : r->features) {
    const auto d = drawn.find(o.t_ns);
    auto [it, fresh] = ids.try_emplace(o.feature_id, o.feature_id, false);
    const bool shown = d != drawn.end() && std::binary_search(d->second.begin(), d->second.end(), o.landmark_id);
    if (!shown) {
      it->second.second = true;
      ++removed;
      continue;
    }
    if (it->second.second) it->second = {next_id++, false};  // seen again: a new track, as a re-detection
    FeatureObservation k = o;
    k.feature_id = it->second.first;
    kept.push_back(k);
  }
  // Observations stay ordered by time; within a frame, by the id they are written with.
  std::stable_sort(kept.begin(), kept.end(), [](const FeatureObservation& a, const FeatureObservation& b) {
    return a.t_ns != b.t_ns ? a.t_ns < b.t_ns : a.feature_id < b.feature_id;
  });
  r->features = std::move(kept);
  return removed;
}

RenderStats renderImages(const SimulationResult& r, const std::string& out_dir, const RenderOptions& ro) {
  namespace fs = std::filesystem;
  const fs::path cam_dir = fs::path(out_dir) / "cam0";
  fs::create_directories(cam_dir / "data");
  const vision::CameraModel& cam = *r.rig.camera;
  Rng rng = makeRng(r.options.seed, RngStream::kImages);
  const auto& lms = r.scene.landmarks();
  // Per-landmark look: orientation, contrast.
  std::vector<double> angle(lms.size()), contrast(lms.size());
  for (std::size_t i = 0; i < lms.size(); ++i) {
    angle[i] = rng.uniform(0.0, kPi);
    contrast[i] = rng.uniform(60.0, 110.0);
  }
  // Features of each frame: landmark -> feature id.
  std::map<std::int64_t, std::map<int, std::int64_t>> tracked;
  for (const auto& o : r.features) tracked[o.t_ns][o.landmark_id] = o.feature_id;

  std::FILE* list = std::fopen((cam_dir / "data.csv").string().c_str(), "wb");
  std::FILE* proj = std::fopen((cam_dir / "true_projections.csv").string().c_str(), "wb");
  if (!list || !proj) throw std::runtime_error(cam_dir.string() + ": cannot write data.csv/true_projections.csv");
  std::fputs("#timestamp [ns],filename\n", list);
  std::fputs("#t_ns,landmark_id,feature_id,u,v\n", proj);

  RenderStats stats;
  SpriteSelector sel(r, ro);
  cv::Mat img(cam.height(), cam.width(), CV_8UC1), bg(cam.height(), cam.width(), CV_8UC1);
  // Unit ray of every pixel (camera frame), for the background.
  std::vector<Eigen::Vector3f> rays(static_cast<std::size_t>(cam.width()) * cam.height());
  for (int y = 0; y < cam.height(); ++y)
    for (int x = 0; x < cam.width(); ++x)
      rays[static_cast<std::size_t>(y) * cam.width() + x] = cam.unprojectToBearing(Eigen::Vector2d(x, y)).cast<float>();
  const double sin_ramp = std::sin(ro.background_ramp_deg * kPi / 180.0);
  for (std::int64_t t_ns : r.camera_frames_ns) {
    const auto [R_wc, p_wc] = sel.cameraPose(t_ns);
    // Background: sky and ground by the elevation of each pixel's ray in w (the horizon at
    // infinity, so it moves with the camera's rotation as far landmarks do), a ramp of
    // ±background_ramp_deg between them: a gradient well under a grey level per pixel, no
    // corner, nothing that pulls a KLT window away from a sprite.
    const Eigen::Vector3f up_c = R_wc.row(2).transpose().cast<float>();  // w's z axis, camera frame
    for (int y = 0; y < cam.height(); ++y) {
      auto* row = bg.ptr<std::uint8_t>(y);
      const Eigen::Vector3f* ray = &rays[static_cast<std::size_t>(y) * cam.width()];
      for (int x = 0; x < cam.width(); ++x) {
        const double t = std::clamp(up_c.dot(ray[x]) / sin_ramp, -1.0, 1.0);
        row[x] = static_cast<std::uint8_t>(
            std::lround(0.5 * (ro.sky_grey + ro.ground_grey) + 0.5 * (ro.sky_grey - ro.ground_grey) * t));
      }
    }
    bg.copyTo(img);

    // Paint far to near: a nearer sprite's disk covers what is behind it.
    const std::vector<Sprite> sprites = sel.next(t_ns, &stats);
    for (const Sprite& s : sprites) {
      const double sigma = s.radius / ro.radius_per_sigma;
      const double c = 0.5 * contrast[s.id] * s.fade;
      const double ca = std::cos(angle[s.id]), sa = std::sin(angle[s.id]);
      const double half = s.radius + 1.0;
      const int x0 = static_cast<int>(std::floor(s.uv.x() - half)), x1 = static_cast<int>(std::ceil(s.uv.x() + half));
      const int y0 = static_cast<int>(std::floor(s.uv.y() - half)), y1 = static_cast<int>(std::ceil(s.uv.y() + half));
      for (int y = std::max(0, y0); y <= std::min(cam.height() - 1, y1); ++y) {
        auto* row = img.ptr<std::uint8_t>(y);
        const auto* brow = bg.ptr<std::uint8_t>(y);
        for (int x = std::max(0, x0); x <= std::min(cam.width() - 1, x1); ++x) {
          const double dx = x - s.uv.x(), dy = y - s.uv.y();
          const double rr = std::sqrt(dx * dx + dy * dy);
          const double m = std::clamp(s.radius + 0.5 - rr, 0.0, 1.0);  // opaque disk, 1 px soft edge
          if (m <= 0.0) continue;
          const double a = ca * dx + sa * dy, b = -sa * dx + ca * dy;
          const double w = std::exp(-(rr * rr) / (2.0 * sigma * sigma));
          const double value = brow[x] + c * std::tanh(a / ro.edge_px) * std::tanh(b / ro.edge_px) * w;
          row[x] = cv::saturate_cast<std::uint8_t>((1.0 - m) * row[x] + m * value);
        }
      }
    }
    // Listed in landmark order: every drawn sprite whose centre is in the image.
    std::vector<const Sprite*> listed;
    for (const Sprite& s : sprites)
      if (cam.isInImage(s.uv)) listed.push_back(&s);
    std::sort(listed.begin(), listed.end(), [](const Sprite* a, const Sprite* b) { return a->id < b->id; });
    const auto& tr = tracked[t_ns];
    for (const Sprite* s : listed) {
      const auto f = tr.find(s->id);
      std::fprintf(proj, "%" PRId64 ",%d,%" PRId64 ",%.6f,%.6f\n", t_ns, s->id, f == tr.end() ? std::int64_t{-1} : f->second,
                   s->uv.x(), s->uv.y());
    }
    // Sensor noise, deterministic.
    for (int y = 0; y < cam.height(); ++y) {
      auto* row = img.ptr<std::uint8_t>(y);
      for (int x = 0; x < cam.width(); ++x)
        row[x] = cv::saturate_cast<std::uint8_t>(row[x] + ro.noise_sigma * rng.gaussian());
    }
    const std::string name = std::to_string(t_ns) + ".png";
    if (!cv::imwrite((cam_dir / "data" / name).string(), img))
      throw std::runtime_error((cam_dir / "data" / name).string() + ": cannot write");
    std::fprintf(list, "%" PRId64 ",%s\n", t_ns, name.c_str());
  }
  std::fclose(list);
  std::fclose(proj);
  return stats;
}

}  // namespace imgiv::sim
