// Camera features: they reproject to their landmarks within the configured noise (projection
// written out here from the EuRoC model's formulas, not through the vision module), the track
// life cycle is a KLT tracker's, and cam0/features.csv and cam0/landmarks.csv read back.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "imgiv/csv/csv_table.h"
#include "imgiv/sim/dataset_csv.h"
#include "imgiv/sim/simulator.h"
#include "imgiv/vision/camera_model.h"
#include "imgiv/vision/features_csv.h"
#include "sim_test_support.h"

namespace imgiv::sim {
namespace {

// EuRoC cam0 (cam0/sensor.yaml), radial-tangential distortion.
Eigen::Vector2d eurocProject(const Eigen::Vector3d& p_c) {
  const double fx = 458.654, fy = 457.296, cx = 367.215, cy = 248.375;
  const double k1 = -0.28340811, k2 = 0.07395907, p1 = 0.00019359, p2 = 1.76187114e-05;
  const double x = p_c.x() / p_c.z(), y = p_c.y() / p_c.z();
  const double r2 = x * x + y * y, a = 1 + k1 * r2 + k2 * r2 * r2;
  const double xd = a * x + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = a * y + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {fx * xd + cx, fy * yd + cy};
}

class SimCamera : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SimulationOptions o;
    o.duration_s = 90.0;
    o.simulate_gnss = false;
    result_ = new SimulationResult(runSimulation(o));
  }
  static void TearDownTestSuite() {
    delete result_;
    result_ = nullptr;
  }
  static SimulationResult* result_;
};
SimulationResult* SimCamera::result_ = nullptr;

TEST_F(SimCamera, FeaturesReprojectWithinTheConfiguredNoise) {
  const SimulationResult& r = *result_;
  Eigen::Matrix4d T_bc;  // EuRoC T_BS of cam0
  T_bc << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975, 0.999557249008, 0.0149672133247,
      0.025715529948, -0.064676986768, -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949, 0, 0, 0, 1;
  const auto& lms = r.scene.landmarks();
  std::vector<std::vector<double>> du(1), dv(1);
  double max_true_err = 0;
  std::size_t outside = 0;
  for (const auto& o : r.features) {
    const TrajectoryState st = r.trajectory->evaluate((o.t_ns - r.t0_ns) * 1e-9);
    const Eigen::Matrix3d R_wc = st.R_wb * T_bc.topLeftCorner<3, 3>();
    const Eigen::Vector3d p_wc = st.p_w + st.R_wb * T_bc.topRightCorner<3, 1>();
    const Eigen::Vector3d p_c = R_wc.transpose() * (lms[o.landmark_id].p_w - p_wc);
    ASSERT_GT(p_c.z(), 0.0);
    const Eigen::Vector2d uv = eurocProject(p_c);
    max_true_err = std::max(max_true_err, (uv - o.uv_true).norm());
    du[0].push_back(o.uv.x() - uv.x());
    dv[0].push_back(o.uv.y() - uv.y());
    if (uv.x() < 0 || uv.y() < 0 || uv.x() > 751 || uv.y() > 479) ++outside;
  }
  ASSERT_GT(r.features.size(), 50000u);
  EXPECT_LT(max_true_err, 1e-6);
  EXPECT_EQ(outside, 0u);
  const auto su = testing::seriesStats(du), sv = testing::seriesStats(dv);
  EXPECT_NEAR(su.sigma, 1.0, 0.03);
  EXPECT_NEAR(sv.sigma, 1.0, 0.03);
  EXPECT_LT(std::abs(su.mean), 0.02);
  EXPECT_LT(std::abs(sv.mean), 0.02);
  std::cout << "reprojection residual: u mean " << su.mean << " sigma " << su.sigma << ", v mean " << sv.mean
            << " sigma " << sv.sigma << " px over " << su.n << " observations\n";
}

TEST_F(SimCamera, TracksLiveAndDieLikeKltTracks) {
  const SimulationResult& r = *result_;
  std::map<std::int64_t, std::vector<const FeatureObservation*>> frames;
  for (const auto& o : r.features) frames[o.t_ns].push_back(&o);
  std::map<std::int64_t, int> landmark_of;           // feature id -> landmark
  std::map<std::int64_t, std::int64_t> last_frame;   // feature id -> last frame index
  std::map<std::int64_t, int> length;
  std::vector<std::int64_t> frame_times(r.camera_frames_ns);
  std::map<std::int64_t, std::size_t> frame_index;
  for (std::size_t i = 0; i < frame_times.size(); ++i) frame_index[frame_times[i]] = i;
  std::size_t max_per_frame = 0, sum_per_frame = 0, walking_frames = 0;
  for (const auto& [t, obs] : frames) {
    max_per_frame = std::max(max_per_frame, obs.size());
    if ((t - r.t0_ns) * 1e-9 > 20) {
      sum_per_frame += obs.size();
      ++walking_frames;
    }
    std::set<std::int64_t> ids;
    std::set<int> lms;
    const std::int64_t fi = static_cast<std::int64_t>(frame_index.at(t));
    for (const auto* o : obs) {
      EXPECT_TRUE(ids.insert(o->feature_id).second) << "feature id twice in a frame";
      EXPECT_TRUE(lms.insert(o->landmark_id).second) << "landmark tracked twice in a frame";
      auto it = landmark_of.find(o->feature_id);
      if (it == landmark_of.end()) {
        landmark_of[o->feature_id] = o->landmark_id;
      } else {
        EXPECT_EQ(it->second, o->landmark_id) << "a feature id changed landmark";
        EXPECT_EQ(last_frame[o->feature_id], fi - 1) << "a track came back after a gap";
      }
      last_frame[o->feature_id] = fi;
      ++length[o->feature_id];
    }
  }
  EXPECT_LE(max_per_frame, 150u);
  const double mean_per_frame = static_cast<double>(sum_per_frame) / walking_frames;
  double mean_len = 0;
  for (const auto& [id, n] : length) mean_len += n;
  mean_len /= length.size();
  std::cout << "features per frame while walking: mean " << mean_per_frame << ", max " << max_per_frame
            << "; tracks " << length.size() << ", mean length " << mean_len << " frames\n";
  EXPECT_GT(mean_per_frame, 60.0);
  EXPECT_GT(mean_len, 10.0);
  EXPECT_LT(mean_len, 400.0);
}

TEST_F(SimCamera, FeatureAndLandmarkFilesReadBackWithoutLoss) {
  const SimulationResult& r = *result_;
  const auto dir = testing::scratchDir("camera_files");
  writeDataset(r, dir.string());
  const auto rows = vision::readFeaturesCsv((dir / "cam0/features.csv").string());
  ASSERT_EQ(rows.size(), r.features.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].t_ns, r.features[i].t_ns);
    ASSERT_EQ(static_cast<std::int64_t>(rows[i].feature_id), r.features[i].feature_id);
    ASSERT_NEAR(rows[i].u, r.features[i].uv.x(), 5e-7);
    ASSERT_NEAR(rows[i].v, r.features[i].uv.y(), 5e-7);
  }
  std::map<std::int64_t, std::int64_t> landmark_of;
  csv::forEachRow((dir / "cam0/feature_landmarks.csv").string(), csv::TableFormat{{"feature_id", "landmark_id"}},
                  [&](const csv::Row& f) { landmark_of[f.integer(0)] = f.integer(1); });
  for (const auto& o : r.features) ASSERT_EQ(landmark_of.at(o.feature_id), o.landmark_id);
  const auto lms = readLandmarksCsv((dir / "cam0/landmarks.csv").string());
  ASSERT_EQ(lms.size(), r.scene.landmarks().size());
  for (std::size_t i = 0; i < lms.size(); ++i) {
    EXPECT_EQ(lms[i].id, r.scene.landmarks()[i].id);
    EXPECT_LT((lms[i].p_w - r.scene.landmarks()[i].p_w).norm(), 1e-6);
  }
  // The camera section of config.yaml loads with the vision module's factory to the same model.
  const auto cam = vision::loadCameraModel((dir / "config.yaml").string());
  EXPECT_EQ(cam->modelName(), "pinhole-radtan");
  EXPECT_EQ(cam->width(), 752);
  EXPECT_EQ(cam->height(), 480);
  const auto p0 = r.rig.camera->parameters(), p1 = cam->parameters();
  ASSERT_EQ(p0.size(), p1.size());
  for (std::size_t i = 0; i < p0.size(); ++i) EXPECT_NEAR(p1[i], p0[i], 1e-9 * std::max(1.0, std::abs(p0[i])));
  EXPECT_LT((cam->T_imu_cam() - r.rig.camera->T_imu_cam()).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(cam->rateHz(), 20.0);
  EXPECT_DOUBLE_EQ(cam->sigmaPx(), 1.0);
  std::filesystem::remove_all(dir);
}

TEST(SimCameraGvins, MeiRigProjectsAndWritesItsOwnCalibration) {
  SimulationOptions o;
  o.duration_s = 20.0;
  o.simulate_gnss = false;
  o.rig = "gvins";
  const SimulationResult r = runSimulation(o);
  ASSERT_GT(r.features.size(), 1000u);
  const auto& lms = r.scene.landmarks();
  for (std::size_t i = 0; i < r.features.size(); i += 97) {
    const auto& f = r.features[i];
    const TrajectoryState st = r.trajectory->evaluate((f.t_ns - r.t0_ns) * 1e-9);
    // MEI (unified) model written out: sphere, shift by xi, radtan, gamma/u0/v0.
    const Eigen::Matrix3d R_bc = r.rig.camera->R_imu_cam();
    const Eigen::Vector3d p_c = (st.R_wb * R_bc).transpose() * (lms[f.landmark_id].p_w - st.p_w - st.R_wb * r.rig.camera->t_imu_cam());
    const Eigen::Vector3d s = p_c.normalized();
    const double xi = 1.8476540167437447;
    const double x = s.x() / (s.z() + xi), y = s.y() / (s.z() + xi);
    const double k1 = -0.06597811223735722, k2 = 0.8559479340704287, p1 = -0.0006445829733139821, p2 = 0.0015137487236065916;
    const double r2 = x * x + y * y, a = 1 + k1 * r2 + k2 * r2 * r2;
    const double xd = a * x + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double yd = a * y + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    const Eigen::Vector2d uv(1338.1845333957547 * xd + 378.7909740462579, 1340.1190112672946 * yd + 217.69105287172025);
    EXPECT_LT((uv - f.uv_true).norm(), 1e-6);
  }
  const auto dir = testing::scratchDir("gvins_config");
  writeDataset(r, dir.string());
  const auto cam = vision::loadCameraModel((dir / "config.yaml").string());
  EXPECT_EQ(cam->modelName(), "mei");
  const auto p0 = r.rig.camera->parameters(), p1 = cam->parameters();
  ASSERT_EQ(p0.size(), p1.size());
  for (std::size_t i = 0; i < p0.size(); ++i) EXPECT_NEAR(p1[i], p0[i], 1e-9 * std::max(1.0, std::abs(p0[i])));
  EXPECT_LT((cam->T_imu_cam() - r.rig.camera->T_imu_cam()).norm(), 1e-9);
  std::filesystem::remove_all(dir);
  const std::string cfg = datasetConfigYaml(r);
  EXPECT_NE(cfg.find("model: mei"), std::string::npos);
  EXPECT_NE(cfg.find("accelerometer_noise_density: 0.08"), std::string::npos) << cfg;
  EXPECT_NE(cfg.find("imu_accelerometer_noise_density: 0.002"), std::string::npos) << cfg;
}

}  // namespace
}  // namespace imgiv::sim
