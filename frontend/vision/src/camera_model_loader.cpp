// loadCameraModel: the three YAML formats a camera arrives in (see camera_model.h).
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <yaml-cpp/yaml.h>

#include "imgiv/vision/camera_model.h"
#include "imgiv/vision/equidistant_camera.h"
#include "imgiv/vision/mei_camera.h"
#include "imgiv/vision/pinhole_radtan_camera.h"

namespace imgiv::vision {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::runtime_error(where + ": " + what);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

double readScalar(const YAML::Node& node, const std::string& key, const std::string& where) {
  const YAML::Node v = node[key];
  if (!v) fail(where, "missing field '" + key + "'");
  try {
    return v.as<double>();
  } catch (const YAML::Exception&) {
    fail(where, "field '" + key + "' is not a number (line " + std::to_string(v.Mark().line + 1) +
                    ")");
  }
}

double readScalarOr(const YAML::Node& node, const std::string& key, double fallback,
                    const std::string& where) {
  return node[key] ? readScalar(node, key, where) : fallback;
}

// A flat list of numbers; accepts a sequence, a nested sequence (rows) or an OpenCV matrix
// map {rows, cols, data}.
std::vector<double> readNumbers(const YAML::Node& v, const std::string& key,
                                const std::string& where) {
  std::vector<double> out;
  if (v.IsMap()) {
    if (!v["data"]) fail(where, "field '" + key + "' is a map without 'data'");
    return readNumbers(v["data"], key, where);
  }
  if (!v.IsSequence())
    fail(where, "field '" + key + "' is not a list (line " + std::to_string(v.Mark().line + 1) + ")");
  for (const YAML::Node& e : v) {
    if (e.IsSequence()) {
      for (const YAML::Node& x : e) out.push_back(x.as<double>());
    } else {
      try {
        out.push_back(e.as<double>());
      } catch (const YAML::Exception&) {
        fail(where, "field '" + key + "' holds a non-number (line " +
                        std::to_string(e.Mark().line + 1) + ")");
      }
    }
  }
  return out;
}

std::vector<double> readVector(const YAML::Node& node, const std::string& key, size_t n,
                               const std::string& where) {
  const YAML::Node v = node[key];
  if (!v) fail(where, "missing field '" + key + "'");
  std::vector<double> out = readNumbers(v, key, where);
  if (out.size() != n)
    fail(where, "field '" + key + "' must hold " + std::to_string(n) + " numbers, has " +
                    std::to_string(out.size()));
  return out;
}

// A positive int (image sizes). Beyond INT_MAX (or inf) the cast would be undefined.
int positiveInt(double x, const std::string& key, const std::string& where) {
  if (!(x == std::floor(x) && x > 0 && x <= std::numeric_limits<int>::max()))
    fail(where, "field '" + key + "' must be a positive integer");
  return static_cast<int>(x);
}

int readInt(const YAML::Node& node, const std::string& key, const std::string& where) {
  return positiveInt(readScalar(node, key, where), key, where);
}

Eigen::Matrix3d checkedRotation(const Eigen::Matrix3d& R, const std::string& where,
                                const std::string& key) {
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0.0)
    fail(where, "'" + key + "' is not a rotation matrix");
  // Remove the rounding of the printed digits: nearest rotation by SVD.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

Eigen::Matrix4d readTransform(const YAML::Node& node, const std::string& key,
                              const std::string& where) {
  const std::vector<double> d = readVector(node, key, 16, where);
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = d[4 * r + c];
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    fail(where, "'" + key + "' last row must be 0 0 0 1");
  T.topLeftCorner<3, 3>() = checkedRotation(T.topLeftCorner<3, 3>(), where, key);
  return T;
}

void setTransform(CameraModel& cam, const Eigen::Matrix4d& T_imu_cam) {
  cam.setExtrinsic(T_imu_cam.topLeftCorner<3, 3>(), T_imu_cam.topRightCorner<3, 1>());
}

std::vector<double> distortionOrZeros(const YAML::Node& node, const std::string& key,
                                      const std::string& where) {
  if (!node[key] || node[key].IsNull()) return {0.0, 0.0, 0.0, 0.0};
  std::vector<double> d = readNumbers(node[key], key, where);
  if (d.empty()) return {0.0, 0.0, 0.0, 0.0};
  if (d.size() != 4)
    fail(where, "field '" + key + "' must hold 4 numbers, has " + std::to_string(d.size()));
  return d;
}

// (a) imgiv config.yaml, the cam0 node.
std::unique_ptr<CameraModel> fromImgiv(const YAML::Node& n, const std::string& where) {
  const std::string model = lower(n["model"].as<std::string>());
  const int w = readInt(n, "width", where), h = readInt(n, "height", where);
  const std::vector<double> k = readVector(n, "intrinsics", 4, where);
  const std::vector<double> d = distortionOrZeros(n, "distortion", where);
  std::unique_ptr<CameraModel> cam;
  if (model == "pinhole-radtan" || model == "pinhole" || model == "radtan") {
    cam = std::make_unique<PinholeRadTanCamera>(w, h, k[0], k[1], k[2], k[3], d[0], d[1], d[2], d[3]);
  } else if (model == "equidistant" || model == "pinhole-equidistant" || model == "fisheye" ||
             model == "kannala-brandt") {
    cam = std::make_unique<EquidistantCamera>(w, h, k[0], k[1], k[2], k[3], d[0], d[1], d[2], d[3]);
  } else if (model == "mei" || model == "omni" || model == "unified") {
    const double xi = readScalar(n, "xi", where);
    cam = std::make_unique<MeiCamera>(w, h, xi, k[0], k[1], k[2], k[3], d[0], d[1], d[2], d[3]);
  } else {
    fail(where, "unknown camera model '" + model + "' (pinhole-radtan, equidistant or mei)");
  }
  if (n["T_imu_cam"]) setTransform(*cam, readTransform(n, "T_imu_cam", where));
  cam->setRateHz(readScalarOr(n, "rate_hz", 0.0, where));
  cam->setSigmaPx(readScalarOr(n, "sigma_px", 0.0, where));
  return cam;
}

// (b) Kalibr: EuRoC sensor.yaml (T_BS camera -> body) or a camchain entry (T_cam_imu).
std::unique_ptr<CameraModel> fromKalibr(const YAML::Node& n, const std::string& where) {
  const std::string model = lower(n["camera_model"].as<std::string>());
  const std::vector<double> res = readVector(n, "resolution", 2, where);
  const int w = positiveInt(res[0], "resolution", where), h = positiveInt(res[1], "resolution", where);
  std::string dist_model = n["distortion_model"] ? lower(n["distortion_model"].as<std::string>())
                                                 : std::string("none");
  const std::string dist_key = n["distortion_coefficients"] ? "distortion_coefficients"
                                                            : "distortion_coeffs";
  std::vector<double> d = {0.0, 0.0, 0.0, 0.0};
  if (dist_model != "none") d = readVector(n, dist_key, 4, where);
  const bool radtan = dist_model == "radial-tangential" || dist_model == "radtan" ||
                      dist_model == "plumb_bob" || dist_model == "none";
  const bool equi = dist_model == "equidistant" || dist_model == "equi" || dist_model == "fisheye";
  if (!radtan && !equi) fail(where, "unsupported distortion_model '" + dist_model + "'");
  std::unique_ptr<CameraModel> cam;
  if (model == "pinhole") {
    const std::vector<double> k = readVector(n, "intrinsics", 4, where);
    if (radtan)
      cam = std::make_unique<PinholeRadTanCamera>(w, h, k[0], k[1], k[2], k[3], d[0], d[1], d[2], d[3]);
    else
      cam = std::make_unique<EquidistantCamera>(w, h, k[0], k[1], k[2], k[3], d[0], d[1], d[2], d[3]);
  } else if (model == "omni") {
    if (!radtan) fail(where, "camera_model omni needs radial-tangential distortion");
    const std::vector<double> k = readVector(n, "intrinsics", 5, where);  // xi fu fv cu cv
    cam = std::make_unique<MeiCamera>(w, h, k[0], k[1], k[2], k[3], k[4], d[0], d[1], d[2], d[3]);
  } else {
    fail(where, "unsupported camera_model '" + model + "' (pinhole or omni)");
  }
  if (n["T_BS"]) {
    setTransform(*cam, readTransform(n, "T_BS", where));
  } else if (n["T_cam_imu"]) {
    const Eigen::Matrix4d T_cam_imu = readTransform(n, "T_cam_imu", where);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = T_cam_imu.topLeftCorner<3, 3>().transpose();
    T.topRightCorner<3, 1>() = -T.topLeftCorner<3, 3>() * T_cam_imu.topRightCorner<3, 1>();
    setTransform(*cam, T);
  }
  cam->setRateHz(readScalarOr(n, "rate_hz", 0.0, where));
  return cam;
}

// (c) camodocal / VINS camera YAML.
std::unique_ptr<CameraModel> fromCamodocal(const YAML::Node& n, const std::string& where) {
  const std::string type = lower(n["model_type"].as<std::string>());
  const int w = readInt(n, "image_width", where), h = readInt(n, "image_height", where);
  auto section = [&](const std::string& key) {
    const YAML::Node s = n[key];
    if (!s || !s.IsMap()) fail(where, "missing section '" + key + "'");
    return s;
  };
  std::unique_ptr<CameraModel> cam;
  if (type == "mei") {
    const YAML::Node mp = section("mirror_parameters"), dp = section("distortion_parameters"),
                     pp = section("projection_parameters");
    cam = std::make_unique<MeiCamera>(
        w, h, readScalar(mp, "xi", where), readScalar(pp, "gamma1", where),
        readScalar(pp, "gamma2", where), readScalar(pp, "u0", where), readScalar(pp, "v0", where),
        readScalar(dp, "k1", where), readScalar(dp, "k2", where), readScalar(dp, "p1", where),
        readScalar(dp, "p2", where));
  } else if (type == "pinhole") {
    const YAML::Node dp = section("distortion_parameters"), pp = section("projection_parameters");
    cam = std::make_unique<PinholeRadTanCamera>(
        w, h, readScalar(pp, "fx", where), readScalar(pp, "fy", where), readScalar(pp, "cx", where),
        readScalar(pp, "cy", where), readScalar(dp, "k1", where), readScalar(dp, "k2", where),
        readScalar(dp, "p1", where), readScalar(dp, "p2", where));
  } else if (type == "kannala_brandt") {
    const YAML::Node pp = section("projection_parameters");
    cam = std::make_unique<EquidistantCamera>(
        w, h, readScalar(pp, "mu", where), readScalar(pp, "mv", where), readScalar(pp, "u0", where),
        readScalar(pp, "v0", where), readScalar(pp, "k2", where), readScalar(pp, "k3", where),
        readScalar(pp, "k4", where), readScalar(pp, "k5", where));
  } else {
    fail(where, "unsupported model_type '" + type + "' (MEI, PINHOLE or KANNALA_BRANDT)");
  }
  if (n["extrinsicRotation"] && n["extrinsicTranslation"]) {
    const std::vector<double> r = readVector(n, "extrinsicRotation", 9, where);
    const std::vector<double> t = readVector(n, "extrinsicTranslation", 3, where);
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R(i, j) = r[3 * i + j];
    cam->setExtrinsic(checkedRotation(R, where, "extrinsicRotation"), Eigen::Vector3d(t[0], t[1], t[2]));
  } else if (n["body_T_cam0"]) {
    setTransform(*cam, readTransform(n, "body_T_cam0", where));
  }
  return cam;
}

std::unique_ptr<CameraModel> fromNode(const YAML::Node& node, const std::string& where) {
  if (!node.IsMap()) fail(where, "not a YAML map");
  try {
    if (node["cam0"] && node["cam0"].IsMap()) {
      const YAML::Node c = node["cam0"];
      if (c["model"]) return fromImgiv(c, where + " [cam0]");
      if (c["camera_model"]) return fromKalibr(c, where + " [cam0]");
      fail(where, "'cam0' has neither 'model' nor 'camera_model'");
    }
    if (node["model"]) return fromImgiv(node, where);
    if (node["model_type"]) return fromCamodocal(node, where);
    if (node["camera_model"]) return fromKalibr(node, where);
  } catch (const YAML::Exception& e) {
    fail(where, std::string("malformed camera description: ") + e.what());
  }
  fail(where, "no camera found (expected 'cam0', 'model_type' or 'camera_model')");
}

}  // namespace

std::unique_ptr<CameraModel> loadCameraModel(const YAML::Node& node) {
  return fromNode(node, "camera YAML");
}

std::unique_ptr<CameraModel> loadCameraModel(const std::string& yaml_path) {
  std::ifstream in(yaml_path);
  if (!in) throw std::runtime_error(yaml_path + ": cannot open camera file");
  // OpenCV's FileStorage writes a "%YAML:1.0" directive that yaml-cpp rejects and tags matrices
  // "!!opencv-matrix"; drop both, the rest is plain YAML.
  std::ostringstream text;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '%') continue;
    for (size_t pos; (pos = line.find("!!opencv-matrix")) != std::string::npos;)
      line.erase(pos, std::string("!!opencv-matrix").size());
    text << line << '\n';
  }
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(yaml_path + ": YAML parse error at line " +
                             std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return fromNode(root, yaml_path);
}

}  // namespace imgiv::vision
