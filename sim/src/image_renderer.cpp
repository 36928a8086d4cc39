#include "imgiv/sim/image_renderer.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "imgiv/sim/random.h"
#include "imgiv/sim/simulator.h"

namespace imgiv::sim {

void renderImages(const SimulationResult& r, const std::string& out_dir) {
  namespace fs = std::filesystem;
  const fs::path cam_dir = fs::path(out_dir) / "cam0";
  fs::create_directories(cam_dir / "data");
  const vision::CameraModel& cam = *r.rig.camera;
  FeatureTrackerParams tp = r.options.tracker;
  FeatureTrackSimulator vis(r.scene, cam, tp, r.options.seed);  // only its visibility test is used
  Rng rng = makeRng(r.options.seed, RngStream::kImages);
  const auto& lms = r.scene.landmarks();
  // Per-landmark look: orientation, contrast.
  std::vector<double> angle(lms.size()), contrast(lms.size());
  for (std::size_t i = 0; i < lms.size(); ++i) {
    angle[i] = rng.uniform(0.0, 3.14159265358979);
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

  const Eigen::Matrix3d R_bc = cam.R_imu_cam();
  const Eigen::Vector3d t_bc = cam.t_imu_cam();
  cv::Mat img(cam.height(), cam.width(), CV_8UC1), noise(cam.height(), cam.width(), CV_16SC1);
  for (std::int64_t t_ns : r.camera_frames_ns) {
    const TrajectoryState st = r.trajectory->evaluate(static_cast<double>(t_ns - r.t0_ns) * 1e-9);
    const Eigen::Matrix3d R_wc = st.R_wb * R_bc;
    const Eigen::Vector3d p_wc = st.p_w + st.R_wb * t_bc;
    // Background: brighter sky above the horizon row of the optical axis, darker ground.
    const Eigen::Vector3d fwd = R_wc.col(2);
    const double pitch = std::asin(std::clamp(fwd.z(), -1.0, 1.0));
    const int horizon = std::clamp(static_cast<int>(cam.height() / 2.0 - 460.0 * std::tan(pitch)), 0, cam.height());
    img.rowRange(0, horizon).setTo(170);
    img.rowRange(horizon, cam.height()).setTo(95);
    cv::GaussianBlur(img, img, cv::Size(0, 0), 6.0);

    struct Item { double depth; int id; Eigen::Vector2d uv; };
    std::vector<Item> items;
    for (const auto& l : lms) {
      Eigen::Vector2d uv;
      if (!vis.visible(l, R_wc, p_wc, &uv)) continue;
      items.push_back({(l.p_w - p_wc).norm(), l.id, uv});
    }
    std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.depth > b.depth; });
    const auto& tr = tracked[t_ns];
    for (const Item& it : items) {
      // A saddle (checker corner) under a Gaussian window, added to what is already there:
      // its only corner is at the centre, so a corner detector finds the projection itself.
      const double sigma = std::clamp(70.0 / it.depth, 1.6, 4.5);
      const double half = 3.0 * sigma;
      const double c = contrast[it.id];
      const double ca = std::cos(angle[it.id]), sa = std::sin(angle[it.id]);
      const int x0 = static_cast<int>(std::floor(it.uv.x() - half)), x1 = static_cast<int>(std::ceil(it.uv.x() + half));
      const int y0 = static_cast<int>(std::floor(it.uv.y() - half)), y1 = static_cast<int>(std::ceil(it.uv.y() + half));
      for (int y = std::max(0, y0); y <= std::min(cam.height() - 1, y1); ++y) {
        auto* row = img.ptr<std::uint8_t>(y);
        for (int x = std::max(0, x0); x <= std::min(cam.width() - 1, x1); ++x) {
          const double dx = x - it.uv.x(), dy = y - it.uv.y();
          const double a = ca * dx + sa * dy, b = -sa * dx + ca * dy;
          const double w = std::exp(-(a * a + b * b) / (2.0 * sigma * sigma));
          row[x] = cv::saturate_cast<std::uint8_t>(row[x] + 0.6 * c * std::tanh(a) * std::tanh(b) * w);
        }
      }
      auto f = tr.find(it.id);
      std::fprintf(proj, "%" PRId64 ",%d,%" PRId64 ",%.6f,%.6f\n", t_ns, it.id, f == tr.end() ? std::int64_t{-1} : f->second,
                   it.uv.x(), it.uv.y());
    }
    // Sensor noise, deterministic.
    for (int y = 0; y < cam.height(); ++y) {
      auto* row = img.ptr<std::uint8_t>(y);
      for (int x = 0; x < cam.width(); ++x)
        row[x] = cv::saturate_cast<std::uint8_t>(row[x] + 2.0 * rng.gaussian());
    }
    const std::string name = std::to_string(t_ns) + ".png";
    if (!cv::imwrite((cam_dir / "data" / name).string(), img))
      throw std::runtime_error((cam_dir / "data" / name).string() + ": cannot write");
    std::fprintf(list, "%" PRId64 ",%s\n", t_ns, name.c_str());
  }
  std::fclose(list);
  std::fclose(proj);
}

}  // namespace imgiv::sim
