// features.csv round trip and errors, the EuRoC image list, gyro integration against the
// closed form of a constant rate.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "imgiv/vision/features_csv.h"
#include "imgiv/vision/gyro_integration.h"
#include "imgiv/vision/image_list.h"
#include "imgiv/vision/track_dataset.h"

namespace fs = std::filesystem;
using namespace imgiv::vision;

TEST(FeaturesCsv, RoundTripsInTheDatasetFormat) {
  const fs::path p = fs::temp_directory_path() / "imgiv_vision_features.csv";
  const std::vector<FeatureObservation> rows = {
      {1403715273262142976, 0, 474.123456, 376.5},
      {1403715273262142976, 17, 0.000001, 479.999999},
      {1403715273312143104, 18446744073709551615ull, 12.25, -3.5}};
  writeFeaturesCsv(p.string(), rows);
  std::ifstream in(p);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "t_ns,feature_id,u,v");
  EXPECT_EQ(first, "1403715273262142976,0,474.123456,376.500000");
  const auto back = readFeaturesCsv(p.string());
  ASSERT_EQ(back.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].t_ns, rows[i].t_ns);
    EXPECT_EQ(back[i].feature_id, rows[i].feature_id);
    EXPECT_NEAR(back[i].u, rows[i].u, 5e-7);
    EXPECT_NEAR(back[i].v, rows[i].v, 5e-7);
  }
  fs::remove(p);
}

TEST(FeaturesCsv, MalformedRowNamesFileLineAndField) {
  const fs::path p = fs::temp_directory_path() / "imgiv_vision_bad_features.csv";
  std::ofstream(p) << "t_ns,feature_id,u,v\n1,2,3.0,4.0\n5,x,1.0,2.0\n";
  try {
    readFeaturesCsv(p.string());
    FAIL() << "must throw";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(":3:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("feature_id"), std::string::npos) << msg;
  }
  std::ofstream(p) << "t_ns,feature_id,u,v\n1,2,3.0\n";
  EXPECT_THROW(readFeaturesCsv(p.string()), std::runtime_error);
  EXPECT_THROW(readFeaturesCsv("/nonexistent/features.csv"), std::runtime_error);
  fs::remove(p);
}

TEST(ImageList, ReadsEurocDataCsv) {
  const fs::path d = fs::temp_directory_path() / "imgiv_vision_list";
  fs::create_directories(d);
  std::ofstream(d / "data.csv") << "#timestamp [ns],filename\r\n1403715273262142976,1403715273262142976.png\r\n"
                                   "1403715273312143104, 1403715273312143104.png\n";
  const auto list = readEurocImageList(d.string());
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].t_ns, 1403715273312143104);
  EXPECT_EQ(list[1].path, (d / "data" / "1403715273312143104.png").string());
  EXPECT_THROW(readEurocImageList((d / "nothing").string()), std::runtime_error);
  fs::remove_all(d);
}

TEST(GyroIntegration, ConstantRateGivesTheExponential) {
  const Eigen::Vector3d w(0.3, -0.2, 0.9), bias(0.01, 0.02, -0.03);
  std::vector<GyroSample> s;
  for (int k = 0; k <= 200; ++k) s.push_back({k * 5'000'000LL, w + bias});  // 200 Hz, 1 s
  // Between two non-sample instants.
  const std::int64_t t0 = 12'345'678, t1 = 612'345'678;
  const Eigen::Matrix3d R = integrateGyro(s, t0, t1, bias);
  const double dt = 1e-9 * static_cast<double>(t1 - t0);
  const Eigen::Matrix3d R_ref = Eigen::AngleAxisd(w.norm() * dt, w.normalized()).toRotationMatrix();
  EXPECT_LT((R - R_ref).norm(), 1e-12);
  EXPECT_LT((integrateGyro(s, t1, t0) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

TEST(GyroIntegration, LinearRateAboutOneAxisIntegratesExactly) {
  // ω(t) = (0, 0, a t): angle a (t1² - t0²)/2; the trapezoid rule is exact for a linear rate.
  const double a = 2.0;
  std::vector<GyroSample> s;
  for (int k = 0; k <= 100; ++k) s.push_back({k * 10'000'000LL, Eigen::Vector3d(0, 0, a * k * 0.01)});
  const Eigen::Matrix3d R = integrateGyro(s, 100'000'000, 700'000'000);
  const double angle = a * (0.7 * 0.7 - 0.1 * 0.1) / 2;
  EXPECT_LT((R - Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix()).norm(), 1e-12);
}

TEST(TrackDatasetOptions, GyroFromTheImuFileAndRenderedImageSettingsForSimulatedData) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "imgiv_vision_track_options";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A real dataset without IMU: the defaults.
  std::ofstream(dir / "config.yaml") << "dataset:\n  generator: recorded\ncam0:\n  model: pinhole-radtan\n";
  imgiv::vision::TrackDatasetOptions o = imgiv::vision::datasetTrackOptions(dir.string());
  EXPECT_TRUE(o.imu_csv.empty());
  EXPECT_EQ(o.tracker.min_corner_eigenvalue, imgiv::vision::TrackerOptions{}.min_corner_eigenvalue);
  EXPECT_EQ(o.tracker.subpixel_half_window, imgiv::vision::TrackerOptions{}.subpixel_half_window);
  // Simulated, with an IMU file.
  std::ofstream(dir / "config.yaml") << "dataset:\n  generator: imgiv simulate\ncam0:\n  model: pinhole-radtan\n";
  std::ofstream(dir / "imu.csv") << "#t\n";
  o = imgiv::vision::datasetTrackOptions(dir.string());
  EXPECT_EQ(fs::path(o.imu_csv), dir / "imu.csv");
  EXPECT_GT(o.tracker.min_corner_eigenvalue, 0.0);
  EXPECT_GT(o.tracker.subpixel_half_window, 0);
  EXPECT_FALSE(imgiv::vision::datasetHasImages(dir.string()));
  fs::remove_all(dir);
}
