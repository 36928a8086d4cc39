// Camera models: project against OpenCV's own implementations (cv::projectPoints for the
// pinhole, cv::fisheye for the equidistant, cv::omnidir for MEI), analytic Jacobians against
// central differences, project∘lift round trips, domains, and the three YAML formats.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/ccalib/omnidir.hpp>
#include <yaml-cpp/yaml.h>

#include "imgiv/vision/camera_model.h"
#include "imgiv/vision/equidistant_camera.h"
#include "imgiv/vision/mei_camera.h"
#include "imgiv/vision/pinhole_radtan_camera.h"

namespace fs = std::filesystem;
using namespace imgiv::vision;

namespace {

// The real recordings: $IMGIV_DATA, else their default location beside the source tree.
std::string dataDir() {
  const char* env = std::getenv("IMGIV_DATA");
  return env ? std::string(env) : std::string(IMGIV_SOURCE_DIR) + "/../shared/data";
}

// EuRoC V1_01 cam0 (sensor.yaml).
PinholeRadTanCamera euroc() {
  return PinholeRadTanCamera(752, 480, 458.654, 457.296, 367.215, 248.375, -0.28340811,
                             0.07395907, 0.00019359, 1.76187114e-05);
}
// A Kalibr-style fisheye (values of the TUM-VI cam0 equidistant calibration).
EquidistantCamera fisheye() {
  return EquidistantCamera(512, 512, 190.978, 190.973, 254.932, 256.897, 0.00348238,
                           0.000715034, -0.00205323, 0.000202936);
}
// The GVINS rig's left camera (left_camera.yaml).
MeiCamera gvins() {
  return MeiCamera(752, 480, 1.8476540167437447, 1338.1845333957547, 1340.1190112672946,
                   378.7909740462579, 217.69105287172025, -0.06597811223735722,
                   0.8559479340704287, -0.0006445829733139821, 0.0015137487236065916);
}

std::vector<std::unique_ptr<CameraModel>> allModels() {
  std::vector<std::unique_ptr<CameraModel>> v;
  v.push_back(euroc().clone());
  v.push_back(fisheye().clone());
  v.push_back(gvins().clone());
  return v;
}

// Random pixels over the image, lifted to bearings, as the test points.
std::vector<Eigen::Vector2d> gridPixels(const CameraModel& cam, int n = 15) {
  std::vector<Eigen::Vector2d> px;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      px.emplace_back((cam.width() - 1.0) * i / (n - 1), (cam.height() - 1.0) * j / (n - 1));
  return px;
}

}  // namespace

TEST(CameraModels, PinholeMatchesOpenCvProjectPoints) {
  const PinholeRadTanCamera cam = euroc();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(-0.7, 0.7), uz(0.5, 20.0);
  std::vector<cv::Point3d> obj;
  for (int i = 0; i < 200; ++i) {
    const double z = uz(rng);
    obj.emplace_back(ux(rng) * z, ux(rng) * z * 0.6, z);
  }
  const cv::Matx33d K(458.654, 0, 367.215, 0, 457.296, 248.375, 0, 0, 1);
  const std::vector<double> D = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  std::vector<cv::Point2d> ref;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, ref);
  for (size_t i = 0; i < obj.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.project(Eigen::Vector3d(obj[i].x, obj[i].y, obj[i].z), &uv));
    EXPECT_NEAR(uv.x(), ref[i].x, 1e-9);
    EXPECT_NEAR(uv.y(), ref[i].y, 1e-9);
  }
  // Undistortion against cv::undistortPoints (iterative there: agree to its tolerance).
  std::vector<cv::Point2d> px = {{10, 10}, {700, 20}, {367, 248}, {30, 460}, {740, 470}};
  std::vector<cv::Point2d> und;
  cv::undistortPoints(px, und, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
  for (size_t i = 0; i < px.size(); ++i) {
    Eigen::Vector2d xy;
    ASSERT_TRUE(cam.liftToUnitPlane(Eigen::Vector2d(px[i].x, px[i].y), &xy));
    EXPECT_NEAR(xy.x(), und[i].x, 1e-6);
    EXPECT_NEAR(xy.y(), und[i].y, 1e-6);
  }
}

TEST(CameraModels, EquidistantMatchesOpenCvFisheye) {
  const EquidistantCamera cam = fisheye();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> ux(-2.0, 2.0), uz(0.5, 10.0);
  std::vector<cv::Point3d> obj;
  for (int i = 0; i < 200; ++i) {
    const double z = uz(rng);
    obj.emplace_back(ux(rng) * z, ux(rng) * z, z);
  }
  const cv::Matx33d K(190.978, 0, 254.932, 0, 190.973, 256.897, 0, 0, 1);
  const cv::Vec4d D(0.00348238, 0.000715034, -0.00205323, 0.000202936);
  std::vector<cv::Point2d> ref;
  cv::fisheye::projectPoints(obj, ref, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
  for (size_t i = 0; i < obj.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.project(Eigen::Vector3d(obj[i].x, obj[i].y, obj[i].z), &uv));
    EXPECT_NEAR(uv.x(), ref[i].x, 1e-8);
    EXPECT_NEAR(uv.y(), ref[i].y, 1e-8);
  }
}

TEST(CameraModels, MeiMatchesOpenCvOmnidir) {
  const MeiCamera cam = gvins();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-0.25, 0.25), uz(0.5, 30.0);
  std::vector<cv::Point3d> obj;
  for (int i = 0; i < 200; ++i) {
    const double z = uz(rng);
    obj.emplace_back(ux(rng) * z, ux(rng) * z, z);
  }
  const cv::Matx33d K(1338.1845333957547, 0, 378.7909740462579, 0, 1340.1190112672946,
                      217.69105287172025, 0, 0, 1);
  const cv::Vec4d D(-0.06597811223735722, 0.8559479340704287, -0.0006445829733139821,
                    0.0015137487236065916);
  std::vector<cv::Point2d> ref;
  cv::omnidir::projectPoints(obj, ref, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                             1.8476540167437447, D);
  for (size_t i = 0; i < obj.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.project(Eigen::Vector3d(obj[i].x, obj[i].y, obj[i].z), &uv));
    EXPECT_NEAR(uv.x(), ref[i].x, 1e-7);
    EXPECT_NEAR(uv.y(), ref[i].y, 1e-7);
  }
}

TEST(CameraModels, MeiSpecialCasesHaveClosedForms) {
  // xi = 0: a pinhole.  xi = 1: stereographic, |m| = tan(θ/2).
  const MeiCamera pin(640, 480, 0.0, 400, 410, 320, 240);
  const MeiCamera stereo(640, 480, 1.0, 400, 410, 320, 240);
  const Eigen::Vector3d p(0.3, -0.2, 1.7);
  Eigen::Vector2d uv;
  ASSERT_TRUE(pin.project(p, &uv));
  EXPECT_NEAR(uv.x(), 400 * 0.3 / 1.7 + 320, 1e-12);
  EXPECT_NEAR(uv.y(), 410 * -0.2 / 1.7 + 240, 1e-12);
  ASSERT_TRUE(stereo.project(p, &uv));
  const double theta = std::atan2(std::hypot(0.3, -0.2), 1.7);
  const double r = std::tan(theta / 2);
  EXPECT_NEAR(uv.x(), 400 * r * 0.3 / std::hypot(0.3, -0.2) + 320, 1e-12);
  EXPECT_NEAR(uv.y(), 410 * r * -0.2 / std::hypot(0.3, -0.2) + 240, 1e-12);
}

TEST(CameraModels, JacobiansMatchCentralDifferences) {
  for (const auto& cam : allModels()) {
    int checked = 0;
    for (const Eigen::Vector2d& px : gridPixels(*cam, 9)) {
      const Eigen::Vector3d b = cam->unprojectToBearing(px);
      if (b.isZero()) continue;
      const Eigen::Vector3d p = 3.7 * b;
      Eigen::Vector2d uv;
      Eigen::Matrix<double, 2, 3> H;
      ASSERT_TRUE(cam->project(p, &uv, &H)) << cam->modelName();
      Eigen::Matrix<double, 2, 3> Hn;
      const double h = 1e-6;
      for (int j = 0; j < 3; ++j) {
        Eigen::Vector3d dp = Eigen::Vector3d::Zero();
        dp[j] = h;
        Eigen::Vector2d up, um;
        ASSERT_TRUE(cam->project(p + dp, &up));
        ASSERT_TRUE(cam->project(p - dp, &um));
        Hn.col(j) = (up - um) / (2 * h);
      }
      EXPECT_LT((H - Hn).norm(), 1e-5 * std::max(1.0, Hn.norm()))
          << cam->modelName() << " at pixel " << px.transpose() << "\nH=\n" << H << "\nHn=\n" << Hn;
      ++checked;
    }
    EXPECT_GT(checked, 60) << cam->modelName();
  }
}

TEST(CameraModels, EquidistantJacobianOnTheAxisAndBeyondNinetyDegrees) {
  const EquidistantCamera cam(640, 480, 300, 300, 320, 240);  // θ_max = π without distortion
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(1e-14, 0, 2),
                                   Eigen::Vector3d(1.0, 0.5, -0.3)}) {
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> H, Hn;
    ASSERT_TRUE(cam.project(p, &uv, &H));
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      dp[j] = 1e-6;
      Eigen::Vector2d up, um;
      ASSERT_TRUE(cam.project(p + dp, &up));
      ASSERT_TRUE(cam.project(p - dp, &um));
      Hn.col(j) = (up - um) / 2e-6;
    }
    EXPECT_LT((H - Hn).norm(), 1e-5 * Hn.norm()) << p.transpose();
  }
  // θ = 100°: imaged at r = f θ, but not liftable to the plane z = 1.
  const double th = 100.0 * M_PI / 180.0;
  Eigen::Vector2d uv, xy;
  ASSERT_TRUE(cam.project(Eigen::Vector3d(std::sin(th), 0, std::cos(th)), &uv));
  EXPECT_NEAR(uv.x(), 320 + 300 * th, 1e-9);
  EXPECT_FALSE(cam.liftToUnitPlane(uv, &xy));
  EXPECT_NEAR(cam.unprojectToBearing(uv).z(), std::cos(th), 1e-9);
}

TEST(CameraModels, ProjectOfLiftRoundTripsToMicroPixels) {
  for (const auto& cam : allModels()) {
    double worst = 0.0;
    int lifted = 0;
    for (const Eigen::Vector2d& px : gridPixels(*cam, 31)) {
      Eigen::Vector2d xy, uv;
      const bool in_front = cam->unprojectToBearing(px).z() > 1e-9;
      EXPECT_EQ(cam->liftToUnitPlane(px, &xy), in_front) << cam->modelName() << " " << px.transpose();
      if (in_front) {
        ++lifted;
        ASSERT_TRUE(cam->project(Eigen::Vector3d(xy.x(), xy.y(), 1.0) * 5.0, &uv));
        worst = std::max(worst, (uv - px).norm());
      }
      const Eigen::Vector3d b = cam->unprojectToBearing(px);
      ASSERT_FALSE(b.isZero()) << cam->modelName() << " " << px.transpose();
      EXPECT_NEAR(b.norm(), 1.0, 1e-12);
      ASSERT_TRUE(cam->project(0.8 * b, &uv));
      worst = std::max(worst, (uv - px).norm());
    }
    // The TUM-VI fisheye sees beyond 90° in its corners; the other two lift every pixel.
    if (cam->modelName() == "equidistant")
      EXPECT_GT(lifted, 31 * 31 / 2) << cam->modelName();
    else
      EXPECT_EQ(lifted, 31 * 31) << cam->modelName() << ": every pixel of the image lifts";
    EXPECT_LT(worst, 1e-6) << cam->modelName();
  }
}

TEST(CameraModels, PointsOutsideTheDomainAreNotImaged) {
  Eigen::Vector2d uv;
  EXPECT_FALSE(euroc().project(Eigen::Vector3d(0.1, 0.1, -1.0), &uv));
  EXPECT_FALSE(euroc().project(Eigen::Vector3d(0.1, 0.1, 0.0), &uv));
  // A fisheye images rays beyond 90° (θ < θ_max): straight behind it lands far off the image.
  EXPECT_FALSE(fisheye().project(Eigen::Vector3d(0.0, 0.01, -1.0), &uv) && fisheye().isInImage(uv));
  const EquidistantCamera folding(640, 480, 300, 300, 320, 240, -0.2);  // θ_d' = 0 at θ = 1/√0.6
  EXPECT_NEAR(folding.maxTheta(), 1.0 / std::sqrt(0.6), 1e-9);
  EXPECT_FALSE(folding.project(Eigen::Vector3d(std::tan(1.0 / std::sqrt(0.6) + 0.01), 0, 1), &uv));
  // MEI with xi > 1: the visible part of the sphere is s_z > -1/xi.
  const MeiCamera mei(752, 480, 1.5, 700, 700, 376, 240);
  const double lim = -1.0 / 1.5;
  EXPECT_TRUE(mei.project(Eigen::Vector3d(std::sqrt(1 - std::pow(lim + 0.05, 2)), 0, lim + 0.05), &uv));
  EXPECT_FALSE(mei.project(Eigen::Vector3d(std::sqrt(1 - std::pow(lim - 0.05, 2)), 0, lim - 0.05), &uv));
  // A pinhole whose radial distortion folds back (k1 < 0, k2 = 0): r > 1/√(3|k1|) is rejected.
  const PinholeRadTanCamera folded(640, 480, 300, 300, 320, 240, -0.3);
  const double r_max = 1.0 / std::sqrt(0.9);
  EXPECT_TRUE(folded.project(Eigen::Vector3d(0.99 * r_max, 0, 1), &uv));
  EXPECT_FALSE(folded.project(Eigen::Vector3d(1.01 * r_max, 0, 1), &uv));
  EXPECT_TRUE(euroc().isInImage(Eigen::Vector2d(0, 479)));
  EXPECT_FALSE(euroc().isInImage(Eigen::Vector2d(751.5, 10)));
}

// --- YAML formats -------------------------------------------------------------------------

namespace {
fs::path writeTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("imgiv_vision_test_" + name);
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST(CameraModelLoader, ReadsImgivConfig) {
  const std::string text = R"(imu:
  rate_hz: 200
cam0:
  model: mei
  width: 752
  height: 480
  intrinsics: [1338.18, 1340.12, 378.79, 217.69]
  distortion: [-0.066, 0.856, -0.00064, 0.0015]
  xi: 1.85
  T_imu_cam: [0, -1, 0, 0.1,  1, 0, 0, -0.2,  0, 0, 1, 0.3,  0, 0, 0, 1]
  rate_hz: 20
  sigma_px: 1.0
)";
  const auto cam = loadCameraModel(writeTemp("config.yaml", text).string());
  EXPECT_EQ(cam->modelName(), "mei");
  EXPECT_EQ(cam->width(), 752);
  EXPECT_EQ(cam->height(), 480);
  const std::vector<double> expect = {1338.18, 1340.12, 378.79, 217.69, -0.066, 0.856, -0.00064, 0.0015, 1.85};
  ASSERT_EQ(cam->parameters().size(), expect.size());
  for (size_t i = 0; i < expect.size(); ++i) EXPECT_DOUBLE_EQ(cam->parameters()[i], expect[i]);
  ASSERT_TRUE(cam->hasExtrinsic());
  Eigen::Matrix3d R;
  R << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_LT((cam->R_imu_cam() - R).norm(), 1e-15);
  EXPECT_LT((cam->t_imu_cam() - Eigen::Vector3d(0.1, -0.2, 0.3)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(cam->rateHz(), 20.0);
  EXPECT_DOUBLE_EQ(cam->sigmaPx(), 1.0);

  for (const std::string model : {"pinhole-radtan", "equidistant"}) {
    const YAML::Node node = YAML::Load("cam0: {model: " + model +
                                       ", width: 640, height: 480, intrinsics: [400, 401, 320, 240],"
                                       " distortion: [0.01, 0.002, 0.0003, 0.0004]}");
    const auto c = loadCameraModel(node);
    EXPECT_EQ(c->modelName(), model);
    EXPECT_DOUBLE_EQ(c->parameters()[7], 0.0004);
    EXPECT_FALSE(c->hasExtrinsic());
  }
}

TEST(CameraModelLoader, ReportsTheMissingField) {
  const YAML::Node node = YAML::Load("cam0: {model: mei, width: 752, height: 480, intrinsics: [1, 1, 1, 1]}");
  try {
    loadCameraModel(node);
    FAIL() << "a MEI camera without xi must not load";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'xi'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadCameraModel(YAML::Load("cam0: {model: cylinder, width: 1, height: 1, intrinsics: [1,1,1,1]}")),
               std::runtime_error);
  EXPECT_THROW(loadCameraModel(YAML::Load("foo: 1")), std::runtime_error);
  EXPECT_THROW(loadCameraModel(std::string("/nonexistent/config.yaml")), std::runtime_error);
}

TEST(CameraModelLoader, ReadsEurocSensorYaml) {
  const fs::path path = fs::path(dataDir()) / "vision/euroc-v1_01-micro/cam0/sensor.yaml";
  if (!fs::exists(path)) GTEST_SKIP() << "EuRoC excerpt not found at " << path;
  const auto cam = loadCameraModel(path.string());
  EXPECT_EQ(cam->modelName(), "pinhole-radtan");
  EXPECT_EQ(cam->width(), 752);
  EXPECT_EQ(cam->height(), 480);
  const std::vector<double> expect = {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907,
                                      0.00019359, 1.76187114e-05};
  for (size_t i = 0; i < expect.size(); ++i) EXPECT_DOUBLE_EQ(cam->parameters()[i], expect[i]);
  ASSERT_TRUE(cam->hasExtrinsic());
  EXPECT_NEAR(cam->R_imu_cam()(0, 1), -0.999880929698, 1e-9);
  EXPECT_NEAR(cam->R_imu_cam()(2, 0), -0.0257744366974, 1e-9);
  EXPECT_LT((cam->t_imu_cam() - Eigen::Vector3d(-0.0216401454975, -0.064676986768, 0.00981073058949)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(cam->rateHz(), 20.0);
}

TEST(CameraModelLoader, ReadsKalibrCamchain) {
  // T_cam_imu maps IMU to camera; the model stores its inverse.
  const YAML::Node node = YAML::Load(R"(cam0:
  camera_model: pinhole
  intrinsics: [190.97, 190.97, 254.93, 256.89]
  distortion_model: equidistant
  distortion_coeffs: [0.0034, 0.0007, -0.0020, 0.0002]
  resolution: [512, 512]
  T_cam_imu:
  - [0, 1, 0, 0.5]
  - [-1, 0, 0, 0.0]
  - [0, 0, 1, 0.0]
  - [0, 0, 0, 1]
)");
  const auto cam = loadCameraModel(node);
  EXPECT_EQ(cam->modelName(), "equidistant");
  // R_imu_cam = R_cam_imuᵀ and t_imu_cam = -R_cam_imuᵀ t_cam_imu, by hand:
  // R_cam_imuᵀ = [0 -1 0; 1 0 0; 0 0 1], times (0.5, 0, 0) = (0, 0.5, 0), negated.
  EXPECT_LT((cam->t_imu_cam() - Eigen::Vector3d(0, -0.5, 0)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(cam->R_imu_cam()(0, 1), -1.0);
}

TEST(CameraModelLoader, ReadsVinsCamodocalMei) {
  const fs::path path = fs::path(dataDir()) / "gvins-sensors/left_camera.yaml";
  if (!fs::exists(path)) GTEST_SKIP() << "GVINS calibration not found at " << path;
  const auto cam = loadCameraModel(path.string());
  EXPECT_EQ(cam->modelName(), "mei");
  const std::vector<double> expect = {1338.1845333957547, 1340.1190112672946, 378.7909740462579,
                                      217.69105287172025, -0.06597811223735722, 0.8559479340704287,
                                      -0.0006445829733139821, 0.0015137487236065916, 1.8476540167437447};
  for (size_t i = 0; i < expect.size(); ++i) EXPECT_DOUBLE_EQ(cam->parameters()[i], expect[i]);
  ASSERT_TRUE(cam->hasExtrinsic());
  EXPECT_NEAR(cam->R_imu_cam()(0, 1), -0.0043227774403168, 1e-9);
  EXPECT_NEAR(cam->R_imu_cam()(1, 2), -0.0027180205355500, 1e-9);
  EXPECT_LT((cam->t_imu_cam() - Eigen::Vector3d(-0.0759472920952561, -0.0039320527565750, -0.0016395029500217)).norm(), 1e-15);
}

TEST(CameraModelLoader, ReadsOpenCvStyleYamlWithDirectiveAndTags) {
  const std::string text = R"(%YAML:1.0
---
model_type: PINHOLE
camera_name: cam0
image_width: 752
image_height: 480
distortion_parameters:
   k1: -2.917e-01
   k2: 8.228e-02
   p1: 5.333e-05
   p2: -1.578e-04
projection_parameters:
   fx: 4.616e+02
   fy: 4.603e+02
   cx: 3.630e+02
   cy: 2.481e+02
body_T_cam0: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 0.3, 0, 0, 0, 1]
)";
  const auto cam = loadCameraModel(writeTemp("vins_pinhole.yaml", text).string());
  EXPECT_EQ(cam->modelName(), "pinhole-radtan");
  EXPECT_DOUBLE_EQ(cam->parameters()[0], 461.6);
  EXPECT_DOUBLE_EQ(cam->parameters()[7], -1.578e-04);
  EXPECT_LT((cam->t_imu_cam() - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-15);
}

TEST(CameraModelLoader, ReadsKalibrOmniAndCamodocalKannalaBrandt) {
  const auto omni = loadCameraModel(YAML::Load(R"(camera_model: omni
intrinsics: [1.8, 1300.0, 1301.0, 376.0, 240.0]
distortion_model: radtan
distortion_coefficients: [-0.06, 0.85, -0.0006, 0.0015]
resolution: [752, 480]
)"));
  EXPECT_EQ(omni->modelName(), "mei");
  const std::vector<double> p = omni->parameters();  // gamma1 gamma2 u0 v0 k1 k2 p1 p2 xi
  EXPECT_DOUBLE_EQ(p[0], 1300.0);
  EXPECT_DOUBLE_EQ(p[3], 240.0);
  EXPECT_DOUBLE_EQ(p[5], 0.85);
  EXPECT_DOUBLE_EQ(p[8], 1.8);
  // camodocal's KANNALA_BRANDT names the polynomial k2..k5 and the focal lengths mu, mv.
  const auto kb = loadCameraModel(YAML::Load(R"(model_type: KANNALA_BRANDT
image_width: 640
image_height: 480
projection_parameters:
  k2: 0.01
  k3: -0.002
  k4: 0.0003
  k5: -0.00004
  mu: 300.5
  mv: 301.5
  u0: 320.25
  v0: 240.75
)"));
  EXPECT_EQ(kb->modelName(), "equidistant");
  const std::vector<double> q = kb->parameters();  // fx fy cx cy k1 k2 k3 k4
  const std::vector<double> expect = {300.5, 301.5, 320.25, 240.75, 0.01, -0.002, 0.0003, -0.00004};
  for (size_t i = 0; i < expect.size(); ++i) EXPECT_DOUBLE_EQ(q[i], expect[i]);
  EXPECT_FALSE(kb->hasExtrinsic());
}
