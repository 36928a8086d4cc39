#include "imgiv/sim/simulator.h"

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <ostream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/gnss/rinex_navigation_writer.h"
#include "imgiv/gnss/rinex_observation_writer.h"
#include "imgiv/sim/dataset_csv.h"
#include "imgiv/sim/gravity.h"
#include "imgiv/sim/image_renderer.h"
#include "imgiv/sim/synthetic_constellation.h"
#include "imgiv/vision/features_csv.h"

namespace imgiv::sim {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

void logLine(const SimulationOptions& o, const std::string& s) {
  if (!o.log) return;
  static const auto t_start = std::chrono::steady_clock::now();
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  char buf[32];
  std::snprintf(buf, sizeof buf, "[%7.2f s] ", t);
  *o.log << buf << s << "\n";
}

// The GPS satellites chosen for an automatic GNSS fault: tracked in every epoch of the window,
// highest minimum elevation first.
std::vector<std::string> chooseFaultSatellites(const GnssSimulation& g, const FaultSpec& f) {
  std::map<gnss::SatelliteId, std::pair<int, double>> stats;  // epochs seen, min elevation
  int epochs = 0;
  for (const auto& ep : g.epochs) {
    if (!f.activeAt(ep.t_s)) continue;
    ++epochs;
    for (const auto& tr : ep.truth) {
      if (gnss::systemLetter(tr.sat.system) != f.select_system) continue;
      auto& s = stats.try_emplace(tr.sat, 0, 10.0).first->second;
      ++s.first;
      s.second = std::min(s.second, tr.elevation_rad);
    }
  }
  std::vector<std::pair<double, gnss::SatelliteId>> ranked;
  for (const auto& [sat, s] : stats)
    if (s.first == epochs) ranked.push_back({-s.second, sat});
  std::sort(ranked.begin(), ranked.end());
  std::vector<std::string> out;
  for (int k = 0; k < f.select_count && k < static_cast<int>(ranked.size()); ++k)
    out.push_back(ranked[k].second.toString());
  return out;
}

// The feature ids chosen for an automatic vision fault: the f.feature_count tracks with the most
// observations inside the window (ties to the lower id).
std::vector<std::int64_t> chooseFaultFeatures(const std::vector<FeatureObservation>& features, const FaultSpec& f,
                                              std::int64_t t0_ns) {
  std::map<std::int64_t, int> seen;
  for (const auto& o : features)
    if (f.activeAt(static_cast<double>(o.t_ns - t0_ns) * 1e-9)) ++seen[o.feature_id];
  std::vector<std::pair<int, std::int64_t>> ranked;
  for (const auto& [id, n] : seen) ranked.push_back({-n, id});
  std::sort(ranked.begin(), ranked.end());
  std::vector<std::int64_t> out;
  for (int k = 0; k < f.feature_count && k < static_cast<int>(ranked.size()); ++k) out.push_back(ranked[k].second);
  return out;
}

std::string fmtDouble(double v, const char* f = "%.10g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

void simulateCamera(SimulationResult* result) {
  SimulationResult& r = *result;
  const SimulationOptions& opt = r.options;
  FeatureTrackerParams tp = opt.tracker;
  tp.sigma_px = r.rig.camera->sigmaPx();
  FeatureTrackSimulator tracker(r.scene, *r.rig.camera, tp, opt.seed);
  const auto step_ns = static_cast<std::int64_t>(std::llround(1e9 / r.rig.camera_rate_hz));
  const Eigen::Matrix3d R_bc = r.rig.camera->R_imu_cam();
  const Eigen::Vector3d t_bc = r.rig.camera->t_imu_cam();
  const auto offset_ns = static_cast<std::int64_t>(std::llround(opt.camera_offset_s * 1e9));
  for (std::int64_t k = 0;; ++k) {
    const double t = static_cast<double>(k * step_ns + offset_ns) * 1e-9;
    if (t > opt.duration_s + 1e-9) break;
    const TrajectoryState st = r.trajectory->evaluate(t);
    const std::int64_t t_ns = r.t0_ns + k * step_ns + offset_ns;
    r.camera_frames_ns.push_back(t_ns);
    tracker.step(t_ns, st.R_wb * R_bc, st.p_w + st.R_wb * t_bc, &r.features);
  }
  for (auto& f : r.faults.faults) {
    if (f.sensor != FaultSensor::kVision) continue;
    if (f.feature_count > 0 && f.feature_ids.empty()) f.feature_ids = chooseFaultFeatures(r.features, f, r.t0_ns);
    for (auto& o : r.features) {
      const double v = f.valueAt(static_cast<double>(o.t_ns - r.t0_ns) * 1e-9);
      if (v == 0.0 || !f.appliesToFeature(o.feature_id, opt.seed)) continue;
      if (f.axes[0]) o.uv.x() += v;
      if (f.axes[1]) o.uv.y() += v;
      ++f.affected_measurements;
    }
  }
  // With images, the tracks follow only the landmarks the frames show (sim/image_renderer).
  if (opt.images)
    logLine(opt, "camera: " + std::to_string(restrictFeaturesToDrawn(&r)) +
                     " observations of landmarks hidden in the rendered frames dropped");
  logLine(opt, "camera: " + std::to_string(r.camera_frames_ns.size()) + " frames, " +
                   std::to_string(r.features.size()) + " observations, " +
                   std::to_string(tracker.featuresBorn()) + " tracks");
}

SimulationResult runSimulation(const SimulationOptions& opt) {
  if (opt.scenario != "sports-field")
    throw std::invalid_argument("unknown scenario '" + opt.scenario + "' (sports-field)");
  if (!(opt.duration_s > 0.0)) throw std::invalid_argument("--duration must be positive");
  if (!(opt.camera_offset_s >= 0.0 && opt.camera_offset_s < 1.0))
    throw std::invalid_argument("--camera-offset must be in [0, 1) s");
  SimulationResult r;
  r.options = opt;
  r.rig = makeRig(opt.rig);
  if (opt.camera_sigma_px) r.rig.camera->setSigmaPx(*opt.camera_sigma_px);
  if (opt.imu_noise) r.rig.imu_noise_true = *opt.imu_noise;
  r.origin = {opt.origin_lat_deg * kDeg, opt.origin_lon_deg * kDeg, opt.origin_h_m};
  r.gravity_mps2 = normalGravity(r.origin.latitude_rad, r.origin.height_m);

  gnss::NavigationData nav;
  gnss::GnssTime start = opt.start;
  if (!opt.nav_file.empty()) {
    nav = gnss::readRinexNavigation(opt.nav_file);
    // Start on a whole minute after the first GPS (else any) reference time, so that every
    // system has ephemerides around it.
    std::optional<gnss::GnssTime> first;
    for (const auto& [sat, list] : nav.kepler())
      for (const auto& e : list)
        if (!first || e.toe < *first) first = e.toe;
    if (!first) throw std::invalid_argument(opt.nav_file + ": no Keplerian ephemeris to place the scenario in time");
    start = (*first + 60.0).rounded(60.0);
    logLine(opt, "scenario start from " + opt.nav_file + ": " + start.toString());
  }
  r.options.start = start;
  r.t0_ns = start.nanoseconds();

  SportsFieldGeometry geometry;
  SportsFieldMotion motion;
  motion.duration_s = opt.duration_s;
  r.trajectory = std::make_unique<SportsFieldTrajectory>(geometry, motion, r.rig.camera->R_imu_cam(), opt.seed);
  r.scene = Scene::sportsField(geometry, opt.seed);

  logLine(opt, "start " + start.toString());
  r.faults = loadFaults(opt.faults);
  clipFaultsToDuration(&r.faults, opt.duration_s, opt.log);

  // IMU, then its faults.
  r.imu = simulateImu(*r.trajectory, r.rig.imu_rate_hz, r.gravity_mps2, r.rig.imu_noise_true, r.t0_ns, opt.seed);
  for (auto& f : r.faults.faults) {
    if (f.sensor != FaultSensor::kImu) continue;
    for (auto& s : r.imu.samples) {
      const double t = static_cast<double>(s.t_ns - r.t0_ns) * 1e-9;
      if (f.valueAt(t) == 0.0) continue;
      const std::array<double, 3> da = f.imuOffsetAt(t, false), dw = f.imuOffsetAt(t, true);
      for (int a = 0; a < 3; ++a) {
        s.accel[a] += da[static_cast<std::size_t>(a)];
        s.gyro[a] += dw[static_cast<std::size_t>(a)];
      }
      ++f.affected_measurements;
    }
  }
  logLine(opt, "imu: " + std::to_string(r.imu.samples.size()) + " samples");

  // Camera.
  if (opt.simulate_camera) simulateCamera(&r);

  // GNSS.
  r.gnss_fault_satellites.assign(r.faults.faults.size(), "");
  if (opt.simulate_gnss) {
    if (opt.nav_file.empty()) nav = makeSyntheticConstellation(start, opt.duration_s, opt.seed);
    GnssSimulationInput in;
    in.trajectory = r.trajectory.get();
    in.scene = &r.scene;
    in.nav = &nav;
    in.start = start;
    in.origin = r.origin;
    in.lever_arm_b = opt.gnss_lever_arm_b;
    in.noise = opt.gnss_noise.value_or(GnssNoiseModel{});
    in.seed = opt.seed;
    r.gnss = simulateGnss(in);
    for (std::size_t i = 0; i < r.faults.faults.size(); ++i) {
      FaultSpec& f = r.faults.faults[i];
      if (f.sensor != FaultSensor::kGnss) continue;
      if (f.observable == "outage") {
        f.affected_measurements = applyGnssOutage(&r.gnss, f.start_s, f.end_s);
        continue;
      }
      if (f.satellites.empty()) f.satellites = chooseFaultSatellites(r.gnss, f);
      if (f.satellites.empty()) {
        r.faults.warnings.push_back("gnss fault " + fmtDouble(f.start_s) + "-" + fmtDouble(f.end_s) +
                                    " s: no satellite of the system tracked throughout the window; nothing injected");
        if (opt.log) *opt.log << "warning: " << r.faults.warnings.back() << "\n";
      }
      std::vector<gnss::SatelliteId> ids;
      for (const auto& s : f.satellites) {
        auto id = gnss::SatelliteId::parse(s);
        if (!id) throw std::invalid_argument("fault satellite '" + s + "' is not a RINEX satellite id");
        ids.push_back(*id);
      }
      // A profile offsets both observables of its satellites; the others one each.
      for (const bool doppler : {false, true}) {
        if (f.observable != "profile" && (f.observable == "doppler") != doppler) continue;
        f.affected_measurements += applyGnssFault(&r.gnss, doppler, [&](const gnss::SatelliteId& sat, double t) {
          if (std::find(ids.begin(), ids.end(), sat) == ids.end()) return 0.0;
          return f.gnssOffsetAt(t, doppler);
        });
      }
    }
    std::size_t n_obs = 0;
    for (const auto& e : r.gnss.epochs) n_obs += e.epoch.satellites.size();
    logLine(opt, "gnss: " + std::to_string(r.gnss.epochs.size()) + " epochs, " + std::to_string(n_obs) +
                     " satellite observations (" + std::to_string(r.gnss.blocked_observations) +
                     " more blocked by the scene)");
  }
  r.nav = std::move(nav);
  return r;
}

std::string datasetConfigYaml(const SimulationResult& r) {
  const auto& opt = r.options;
  YAML::Emitter y;
  y.SetDoublePrecision(15);
  y << YAML::Comment("imgiv dataset configuration (docs/dataset-format.md); written by `imgiv simulate`");
  y << YAML::BeginMap;
  y << YAML::Key << "dataset" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "generator" << YAML::Value << "imgiv simulate";
  y << YAML::Key << "scenario" << YAML::Value << opt.scenario;
  y << YAML::Key << "seed" << YAML::Value << opt.seed;
  y << YAML::Key << "rig" << YAML::Value << r.rig.name;
  y << YAML::Key << "duration_s" << YAML::Value << opt.duration_s;
  y << YAML::Key << "start_t_ns" << YAML::Value << r.t0_ns;
  y << YAML::Key << "start_gps_week" << YAML::Value << opt.start.week();
  y << YAML::Key << "start_gps_tow_s" << YAML::Value << opt.start.tow();
  y << YAML::Key << "start_gpst" << YAML::Value << opt.start.toString();
  y << YAML::Key << "faults" << YAML::Value << opt.faults;
  y << YAML::Key << "images" << YAML::Value << opt.images;
  y << YAML::EndMap;

  const vision::CameraModel& cam = *r.rig.camera;
  const std::vector<double> par = cam.parameters();
  y << YAML::Key << "cam0" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "model" << YAML::Value << cam.modelName();
  y << YAML::Key << "width" << YAML::Value << cam.width();
  y << YAML::Key << "height" << YAML::Value << cam.height();
  y << YAML::Key << "intrinsics" << YAML::Value << YAML::Flow << std::vector<double>(par.begin(), par.begin() + 4);
  y << YAML::Key << "distortion" << YAML::Value << YAML::Flow << std::vector<double>(par.begin() + 4, par.begin() + 8);
  if (cam.modelName() == "mei") y << YAML::Key << "xi" << YAML::Value << par[8];
  const Eigen::Matrix4d T = cam.T_imu_cam();
  std::vector<double> t16;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) t16.push_back(T(i, j));
  y << YAML::Key << "T_imu_cam" << YAML::Value << YAML::Flow << t16;
  y << YAML::Key << "rate_hz" << YAML::Value << r.rig.camera_rate_hz;
  y << YAML::Key << "sigma_px" << YAML::Value << cam.sigmaPx();
  y << YAML::Key << "max_features" << YAML::Value << opt.tracker.max_features;
  y << YAML::Key << "features" << YAML::Value << "cam0/features.csv";
  if (opt.images) y << YAML::Key << "images" << YAML::Value << "cam0/data.csv";
  y << YAML::EndMap;

  const ImuNoiseModel& in = r.rig.imu_noise_config;
  y << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "rate_hz" << YAML::Value << r.rig.imu_rate_hz;
  y << YAML::Key << "accelerometer_noise_density" << YAML::Value << in.accelerometer_noise_density;
  y << YAML::Key << "accelerometer_random_walk" << YAML::Value << in.accelerometer_random_walk;
  y << YAML::Key << "gyroscope_noise_density" << YAML::Value << in.gyroscope_noise_density;
  y << YAML::Key << "gyroscope_random_walk" << YAML::Value << in.gyroscope_random_walk;
  y << YAML::Key << "gravity_magnitude" << YAML::Value << r.gravity_mps2;
  y << YAML::Key << "T_imu_body" << YAML::Value << YAML::Flow
    << std::vector<double>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  y << YAML::EndMap;

  const GnssNoiseModel gn = opt.gnss_noise.value_or(GnssNoiseModel{});
  y << YAML::Key << "gnss" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "enabled" << YAML::Value << opt.simulate_gnss;
  y << YAML::Key << "rate_hz" << YAML::Value << gn.rate_hz;
  y << YAML::Key << "systems" << YAML::Value << YAML::Flow << std::vector<std::string>{"G", "R", "E", "C"};
  y << YAML::Key << "signals" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "G" << YAML::Value
    << "1C" << YAML::Key << "R" << YAML::Value << "1C" << YAML::Key << "E" << YAML::Value << "1C" << YAML::Key
    << "C" << YAML::Value << "2I" << YAML::EndMap;
  y << YAML::Key << "observations" << YAML::Value << "gnss/obs.rnx";
  y << YAML::Key << "navigation" << YAML::Value << "gnss/nav.rnx";
  y << YAML::Key << "ephemerides" << YAML::Value << (opt.nav_file.empty() ? "synthetic" : opt.nav_file);
  y << YAML::Key << "elevation_mask_deg" << YAML::Value << gn.elevation_mask_deg;
  y << YAML::Key << "antenna_lever_arm_imu" << YAML::Value << YAML::Flow
    << std::vector<double>{opt.gnss_lever_arm_b.x(), opt.gnss_lever_arm_b.y(), opt.gnss_lever_arm_b.z()};
  y << YAML::Key << "pseudorange_sigma_a_m" << YAML::Value << gn.code_sigma_a_m;
  y << YAML::Key << "pseudorange_sigma_b_m" << YAML::Value << gn.code_sigma_b_m;
  y << YAML::Key << "multipath_sigma_m" << YAML::Value << gn.multipath_sigma_m;
  y << YAML::Key << "multipath_correlation_s" << YAML::Value << gn.multipath_correlation_s;
  y << YAML::Key << "doppler_sigma_a_mps" << YAML::Value << gn.doppler_sigma_a_mps;
  y << YAML::Key << "doppler_sigma_b_mps" << YAML::Value << gn.doppler_sigma_b_mps;
  y << YAML::Key << "troposphere_model" << YAML::Value << (gn.use_troposphere ? "saastamoinen" : "none");
  y << YAML::Key << "troposphere_zenith_residual_m" << YAML::Value << gn.tropo_zenith_residual_m;
  y << YAML::Key << "troposphere_correlation_s" << YAML::Value << gn.tropo_correlation_s;
  y << YAML::Key << "ionosphere_model" << YAML::Value << (gn.use_ionosphere ? "klobuchar" : "none");
  y << YAML::Key << "ionosphere_relative_residual" << YAML::Value << gn.iono_relative_residual;
  y << YAML::Key << "ionosphere_correlation_s" << YAML::Value << gn.iono_correlation_s;
  y << YAML::Key << "receiver_clock_q_bias_s2_per_s" << YAML::Value << gn.clock_q_bias;
  y << YAML::Key << "receiver_clock_q_drift_s2_per_s3" << YAML::Value << gn.clock_q_drift;
  y << YAML::EndMap;

  const Eigen::Vector3d o_ecef = geodesy::geodeticToEcef(r.origin);
  const ImuNoiseModel& tn = r.rig.imu_noise_true;
  y << YAML::Key << "truth" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "groundtruth" << YAML::Value << "groundtruth.csv";
  y << YAML::Key << "frame" << YAML::Value << "w";
  y << YAML::Key << "frame_description" << YAML::Value
    << "w = local ENU tangent frame (x east, y north, z up) at the origin below; p, v of the IMU in w; "
       "q = q_wb (IMU body to w), Hamilton, w first; biases in the body frame";
  y << YAML::Key << "origin_latitude_deg" << YAML::Value << opt.origin_lat_deg;
  y << YAML::Key << "origin_longitude_deg" << YAML::Value << opt.origin_lon_deg;
  y << YAML::Key << "origin_height_m" << YAML::Value << opt.origin_h_m;
  y << YAML::Key << "origin_ecef_m" << YAML::Value << YAML::Flow
    << std::vector<double>{o_ecef.x(), o_ecef.y(), o_ecef.z()};
  y << YAML::Key << "yaw_w_to_enu_rad" << YAML::Value << 0.0;
  y << YAML::Key << "gravity_model" << YAML::Value
    << "WGS-84 Somigliana normal gravity at the origin latitude, free-air -3.086e-6/s^2 * h; g_w = (0,0,-g); "
       "w treated as non-rotating (no Earth rate in the gyros)";
  y << YAML::Key << "imu_accelerometer_noise_density" << YAML::Value << tn.accelerometer_noise_density;
  y << YAML::Key << "imu_accelerometer_random_walk" << YAML::Value << tn.accelerometer_random_walk;
  y << YAML::Key << "imu_gyroscope_noise_density" << YAML::Value << tn.gyroscope_noise_density;
  y << YAML::Key << "imu_gyroscope_random_walk" << YAML::Value << tn.gyroscope_random_walk;
  if (opt.simulate_gnss && !r.gnss.epochs.empty()) {
    y << YAML::Key << "receiver_clock" << YAML::Value << "gnss/receiver_clock.csv";
    y << YAML::Key << "inter_system_bias_s" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "R"
      << YAML::Value << r.gnss.isb_s[1] << YAML::Key << "E" << YAML::Value << r.gnss.isb_s[2] << YAML::Key << "C"
      << YAML::Value << r.gnss.isb_s[3] << YAML::EndMap;
  }
  y << YAML::Key << "landmarks" << YAML::Value << "cam0/landmarks.csv";
  y << YAML::EndMap;
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

std::string faultsYaml(const SimulationResult& r) {
  YAML::Emitter y;
  y.SetDoublePrecision(15);
  y << YAML::Comment("faults injected by `imgiv simulate` (docs/dataset-format.md)");
  y << YAML::BeginMap;
  y << YAML::Key << "mode" << YAML::Value << r.faults.mode;
  y << YAML::Key << "start_t_ns" << YAML::Value << r.t0_ns;
  y << YAML::Key << "duration_s" << YAML::Value << r.options.duration_s;
  auto emit = [&](const FaultSpec& f) {
    y << YAML::BeginMap;
    y << YAML::Key << "sensor" << YAML::Value << toString(f.sensor);
    if (f.sensor == FaultSensor::kImu) {
      y << YAML::Key << "component" << YAML::Value << f.component;
      if (f.component == "vector") {
        y << YAML::Key << "vector" << YAML::Value << YAML::Flow << std::vector<double>(f.imu_vector.begin(), f.imu_vector.end());
        y << YAML::Key << "unit" << YAML::Value << "magnitude x vector: m/s^2 (accelerometer x y z), rad/s (gyroscope x y z)";
      } else {
        std::vector<std::string> axes;
        for (int a = 0; a < 3; ++a)
          if (f.axes[a]) axes.push_back(std::string(1, "xyz"[a]));
        y << YAML::Key << "axes" << YAML::Value << YAML::Flow << axes;
        y << YAML::Key << "unit" << YAML::Value << (f.component == "gyroscope" ? "rad/s" : "m/s^2");
      }
    } else if (f.sensor == FaultSensor::kGnss) {
      y << YAML::Key << "observable" << YAML::Value << f.observable;
      y << YAML::Key << "satellites" << YAML::Value << YAML::Flow << f.satellites;
      if (f.select_count > 0)
        y << YAML::Key << "selected" << YAML::Value
          << ("automatically: " + std::to_string(f.select_count) + " of system " + std::string(1, f.select_system) +
              ", tracked throughout the window, highest minimum elevation");
      if (f.observable == "profile") {
        y << YAML::Key << "profile" << YAML::Value << YAML::BeginSeq;
        for (const GnssProfileEntry& e : f.profile)
          y << YAML::Flow << std::vector<double>{e.t_s, e.pseudorange_m, e.doppler_mps};
        y << YAML::EndSeq;
      }
      y << YAML::Key << "unit" << YAML::Value
        << (f.observable == "doppler" ? "m/s"
            : f.observable == "outage" ? "none"
            : f.observable == "profile" ? "magnitude x profile: m (pseudorange), m/s (Doppler); profile times s from start"
                                        : "m");
    } else {
      std::vector<std::string> axes;
      for (int a = 0; a < 2; ++a)
        if (f.axes[a]) axes.push_back(std::string(1, "uv"[a]));
      y << YAML::Key << "axes" << YAML::Value << YAML::Flow << axes;
      if (!f.feature_ids.empty()) y << YAML::Key << "feature_ids" << YAML::Value << YAML::Flow << f.feature_ids;
      else y << YAML::Key << "feature_fraction" << YAML::Value << f.feature_fraction;
      y << YAML::Key << "unit" << YAML::Value << "px";
    }
    y << YAML::Key << "shape" << YAML::Value << toString(f.shape);
    y << YAML::Key << "magnitude" << YAML::Value << f.magnitude;
    y << YAML::Key << "start" << YAML::Value << f.start_s;
    y << YAML::Key << "end" << YAML::Value << f.end_s;
    const gnss::GnssTime a = r.options.start + f.start_s, b = r.options.start + f.end_s;
    y << YAML::Key << "start_gps_s" << YAML::Value << fmtDouble(a.gpsSeconds(), "%.3f");
    y << YAML::Key << "end_gps_s" << YAML::Value << fmtDouble(b.gpsSeconds(), "%.3f");
    y << YAML::Key << "start_t_ns" << YAML::Value << r.t0_ns + static_cast<std::int64_t>(std::llround(f.start_s * 1e9));
    y << YAML::Key << "end_t_ns" << YAML::Value << r.t0_ns + static_cast<std::int64_t>(std::llround(f.end_s * 1e9));
    y << YAML::Key << "start_gpst" << YAML::Value << a.toString();
    y << YAML::Key << "affected_measurements" << YAML::Value << f.affected_measurements;
    y << YAML::EndMap;
  };
  y << YAML::Key << "faults" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : r.faults.faults) emit(f);
  y << YAML::EndSeq;
  if (!r.faults.dropped.empty()) {
    y << YAML::Key << "dropped" << YAML::Value << YAML::BeginSeq;
    for (const auto& f : r.faults.dropped) emit(f);
    y << YAML::EndSeq;
  }
  if (!r.faults.warnings.empty()) y << YAML::Key << "warnings" << YAML::Value << r.faults.warnings;
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

void writeDataset(const SimulationResult& r, const std::string& out_dir) {
  writeDataset(r, out_dir, datasetConfigYaml(r));
}

void writeDataset(const SimulationResult& r, const std::string& out_dir, const std::string& config_yaml) {
  namespace fs = std::filesystem;
  fs::create_directories(fs::path(out_dir) / "cam0");
  fs::create_directories(fs::path(out_dir) / "gnss");
  auto path = [&](const char* rel) { return (fs::path(out_dir) / rel).string(); };
  auto writeText = [](const std::string& p, const std::string& text) {
    std::ofstream o(p, std::ios::binary);
    o << text;
    if (!o) throw std::runtime_error(p + ": write failed");
  };
  writeText(path("config.yaml"), config_yaml);
  writeText(path("faults.yaml"), faultsYaml(r));

  std::vector<ImuCsvRow> imu;
  imu.reserve(r.imu.samples.size());
  for (const auto& s : r.imu.samples) imu.push_back({s.t_ns, s.gyro, s.accel});
  writeImuCsv(path("imu.csv"), imu);
  std::vector<GroundTruthRow> gt;
  gt.reserve(r.imu.truth.size());
  for (const auto& t : r.imu.truth) gt.push_back({t.t_ns, t.state.p_w, t.state.q_wb(), t.state.v_w, t.b_g, t.b_a});
  writeGroundTruthCsv(path("groundtruth.csv"), gt);
  logLine(r.options, "wrote imu.csv, groundtruth.csv");

  std::vector<LandmarkCsvRow> lm;
  for (const auto& l : r.scene.landmarks()) lm.push_back({l.id, l.p_w, static_cast<int>(l.kind)});
  writeLandmarksCsv(path("cam0/landmarks.csv"), lm);
  if (r.options.simulate_camera) {
    vision::FeaturesCsvWriter w(path("cam0/features.csv"));
    for (const auto& o : r.features)
      w.write(vision::FeatureObservation{o.t_ns, static_cast<std::uint64_t>(o.feature_id), o.uv.x(), o.uv.y()});
    w.close();
    // Which landmark each track follows (truth, for depth and association checks).
    std::FILE* fl = std::fopen(path("cam0/feature_landmarks.csv").c_str(), "wb");
    if (!fl) throw std::runtime_error(path("cam0/feature_landmarks.csv") + ": cannot open for writing");
    std::fputs("#feature_id,landmark_id\n", fl);
    std::vector<int> landmark_of;
    for (const auto& o : r.features) {
      if (static_cast<std::size_t>(o.feature_id) >= landmark_of.size()) landmark_of.resize(o.feature_id + 1, -1);
      landmark_of[o.feature_id] = o.landmark_id;
    }
    for (std::size_t id = 0; id < landmark_of.size(); ++id)
      if (landmark_of[id] >= 0) std::fprintf(fl, "%zu,%d\n", id, landmark_of[id]);
    if (std::fclose(fl) != 0) throw std::runtime_error(path("cam0/feature_landmarks.csv") + ": write failed");
    logLine(r.options, "wrote cam0/features.csv, cam0/feature_landmarks.csv");
    if (r.options.images) {
      renderImages(r, out_dir);
      logLine(r.options, "wrote cam0/data/");
    }
  }

  if (r.options.simulate_gnss) {
    gnss::RinexObservationWriter ow(path("gnss/obs.rnx"));
    ow.writeHeader(r.gnss.header);
    for (const auto& e : r.gnss.epochs) ow.writeEpoch(e.epoch);
    ow.flush();
    gnss::writeRinexNavigationFile(path("gnss/nav.rnx"), r.nav, "imgiv simulate");
    std::FILE* f = std::fopen(path("gnss/receiver_clock.csv").c_str(), "wb");
    if (!f) throw std::runtime_error(path("gnss/receiver_clock.csv") + ": cannot open for writing");
    std::fputs("#t_ns (epoch tag),clock_bias_s (GPS),clock_drift_sps,isb_R_s,isb_E_s,isb_C_s\n", f);
    for (const auto& e : r.gnss.epochs)
      std::fprintf(f, "%" PRId64 ",%.15e,%.15e,%.15e,%.15e,%.15e\n", e.epoch.time.nanoseconds(), e.clock_bias_s,
                   e.clock_drift_sps, r.gnss.isb_s[1], r.gnss.isb_s[2], r.gnss.isb_s[3]);
    std::fclose(f);
    logLine(r.options, "wrote gnss/");
  }
}

}  // namespace imgiv::sim
