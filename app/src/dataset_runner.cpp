#include "imgiv/app/dataset_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <stdexcept>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "imgiv/app/json_numbers.h"
#include "imgiv/core/geodesy.h"
#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/gnss/rinex_observation_reader.h"
#include "imgiv/gnss/spp.h"
#include "imgiv/sim/dataset_csv.h"
#include "integrity_evaluation.h"
#include "imgiv/vision/camera_model.h"
#include "imgiv/vision/features_csv.h"
#include "imgiv/vision/track_dataset.h"

namespace imgiv::app {
namespace fs = std::filesystem;
using estimator::EpochResult;
using estimator::EpochStatus;
using estimator::Estimator;
using estimator::EstimatorOptions;
using estimator::FeatureObservation;
using estimator::GnssMeasurementBuilder;
using estimator::GnssNoiseOptions;
using estimator::IntegrityReport;

namespace {

constexpr double kC = 299792458.0;

struct TruthRow {
  double t;
  Eigen::Vector3d p;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

ErrorStats stats(const std::vector<double>& h, const std::vector<double>& v) {
  ErrorStats s;
  s.epochs = static_cast<int>(h.size());
  if (h.empty()) return s;
  auto fill = [](const std::vector<double>& x, double& mean, double& rms, double& p95, double& mx) {
    double a = 0, b = 0;
    for (double e : x) { a += std::fabs(e); b += e * e; mx = std::max(mx, std::fabs(e)); }
    mean = a / static_cast<double>(x.size());
    rms = std::sqrt(b / static_cast<double>(x.size()));
    std::vector<double> ab(x.size());
    std::transform(x.begin(), x.end(), ab.begin(), [](double e) { return std::fabs(e); });
    p95 = percentile(ab, 0.95);
  };
  fill(h, s.h_mean, s.h_rms, s.h_p95, s.h_max);
  fill(v, s.v_mean, s.v_rms, s.v_p95, s.v_max);
  return s;
}

nlohmann::ordered_json statsJson(const ErrorStats& s) {
  return {{"epochs", s.epochs},
          {"horizontal", {{"mean", jsonNumber(s.h_mean)}, {"rms", jsonNumber(s.h_rms)}, {"p95", jsonNumber(s.h_p95)},
                          {"max", jsonNumber(s.h_max)}}},
          {"vertical", {{"mean", jsonNumber(s.v_mean)}, {"rms", jsonNumber(s.v_rms)}, {"p95", jsonNumber(s.v_p95)},
                        {"max", jsonNumber(s.v_max)}}}};
}

nlohmann::ordered_json faultJson(const FaultDetectionReport& d) {
  return {{"sensor", d.fault.sensor},          {"observable", d.fault.observable},
          {"start_gps_s", jsonNumber(d.fault.start_s)}, {"end_gps_s", jsonNumber(d.fault.end_s)},
          {"detected", d.detected},            {"latency_s", jsonNumber(d.latency_s)},
          {"right_satellite", d.right_satellite}, {"excluded", d.excluded}};
}

nlohmann::ordered_json integrityJson(const IntegritySummary& i) {
  nlohmann::ordered_json j = {
      {"evaluated_epochs", i.evaluated_epochs}, {"available_epochs", i.available_epochs},
      {"availability", jsonNumber(i.availability)}, {"hpeb_mean", jsonNumber(i.hpeb_mean)},
      {"vpeb_mean", jsonNumber(i.vpeb_mean)},   {"hpe_mean", jsonNumber(i.hpe_mean)},
      {"misleading", i.misleading},             {"misleading_available", i.misleading_available},
      {"hazardous", i.hazardous},               {"unconverged_epochs", i.unconverged_epochs},
      {"pending_step_h_max", jsonNumber(i.pending_step_h_max)}, {"detections", i.detections},
      {"exclusions", i.excluded},               {"fault_free_epochs", i.fault_free_epochs},
      {"false_alarms", i.false_alarms},         {"expected_false_alarms", jsonNumber(i.expected_false_alarms)}};
  if (i.paper_alongside)
    j["paper_variant"] = {{"epochs", i.paper_epochs},
                          {"available_epochs", i.available_paper_epochs},
                          {"availability", jsonNumber(i.availability_paper)},
                          {"hpeb_mean", jsonNumber(i.hpeb_paper_mean)},
                          {"vpeb_mean", jsonNumber(i.vpeb_paper_mean)},
                          {"misleading", i.misleading_paper},
                          {"misleading_available", i.misleading_paper_available},
                          {"hazardous", i.hazardous_paper}};
  nlohmann::ordered_json modes = nlohmann::ordered_json::object();
  for (const auto& [m, v] : i.mode_hpeb_mean) modes[m] = jsonNumber(v);
  j["mode_hpeb_mean"] = modes;
  nlohmann::ordered_json faults = nlohmann::ordered_json::array();
  for (const FaultDetectionReport& d : i.faults) faults.push_back(faultJson(d));
  j["faults"] = faults;
  return j;
}

}  // namespace

std::string toJson(const RunSummary& s) {
  nlohmann::ordered_json j = {
      {"gnss_epochs", s.gnss_epochs},
      {"output_epochs", s.output_epochs},
      {"evaluated_epochs", s.evaluated_epochs},
      {"status", {{"ok", s.ok}, {"degraded", s.degraded}, {"not_initialized", s.not_initialized}, {"failed", s.failed}}},
      {"has_truth", s.has_truth},
      {"init_time_s", jsonNumber(s.init_time_s)},
      {"vision",
       {{"source", s.vision_source}, {"skipped_frames", s.skipped_frames}, {"landmarks_dropped", s.landmarks_dropped}}},
      {"smoother", statsJson(s.smoother)},
      {"spp", statsJson(s.spp)},
      {"smoother_where_spp", statsJson(s.smoother_where_spp)},
      {"nees_mean_3d", jsonNumber(s.nees_mean)},
      {"fraction_beyond_3sigma",
       {{"e", jsonNumber(s.frac_e_3sigma)}, {"n", jsonNumber(s.frac_n_3sigma)}, {"u", jsonNumber(s.frac_u_3sigma)}}},
      {"solve_time_s",
       {{"p50", jsonNumber(s.solve_p50_s)}, {"p99", jsonNumber(s.solve_p99_s)}, {"max", jsonNumber(s.solve_max_s)}}},
      {"marginalizations", s.marginalizations},
      {"measurements_dropped_at_marginalization", s.measurements_dropped_at_marginalization},
      {"keyframes", s.keyframes}};
  if (s.integrity_enabled) j["integrity"] = integrityJson(s.integrity);
  j["wall_time_s"] = jsonNumber(s.wall_time_s);
  return jsonText(j);
}

RunSummary runDataset(const RunOptions& ro) {
  const auto wall0 = std::chrono::steady_clock::now();
  const fs::path dir(ro.dataset);
  EstimatorOptions eo = ro.estimator;
  GnssNoiseOptions go = ro.gnss;
  std::optional<Eigen::Vector3d> origin;
  double yaw_w_to_enu = 0.0;
  std::string obs_path = (dir / "gnss/obs.rnx").string(), nav_path = (dir / "gnss/nav.rnx").string();
  std::string imu_path = (dir / "imu.csv").string();
  const fs::path config = dir / "config.yaml";
  if (fs::exists(config)) {
    YAML::Node y;
    try {
      y = YAML::LoadFile(config.string());
    } catch (const std::exception& e) {
      throw std::runtime_error(config.string() + ": " + e.what());
    }
    if (ro.read_config_noise && y["imu"]) {
      const YAML::Node imu = y["imu"];
      eo.imu.accel_noise_density = imu["accelerometer_noise_density"].as<double>(eo.imu.accel_noise_density);
      eo.imu.accel_random_walk = imu["accelerometer_random_walk"].as<double>(eo.imu.accel_random_walk);
      eo.imu.gyro_noise_density = imu["gyroscope_noise_density"].as<double>(eo.imu.gyro_noise_density);
      eo.imu.gyro_random_walk = imu["gyroscope_random_walk"].as<double>(eo.imu.gyro_random_walk);
      eo.gravity_magnitude = imu["gravity_magnitude"].as<double>(eo.gravity_magnitude);
    }
    if (y["gnss"]) {
      const YAML::Node g = y["gnss"];
      if (g["observations"]) obs_path = (dir / g["observations"].as<std::string>()).string();
      if (g["navigation"]) nav_path = (dir / g["navigation"].as<std::string>()).string();
      if (ro.read_config_noise) {
        go.elevation_mask_deg = g["elevation_mask_deg"].as<double>(go.elevation_mask_deg);
        go.code_sigma_a_m = g["pseudorange_sigma_a_m"].as<double>(go.code_sigma_a_m);
        go.code_sigma_b_m = g["pseudorange_sigma_b_m"].as<double>(go.code_sigma_b_m);
        go.multipath_sigma_m = g["multipath_sigma_m"].as<double>(go.multipath_sigma_m);
        go.tropo_zenith_sigma_m = g["troposphere_zenith_residual_m"].as<double>(go.tropo_zenith_sigma_m);
        go.iono_relative_sigma = g["ionosphere_relative_residual"].as<double>(go.iono_relative_sigma);
        go.multipath_tau_s = g["multipath_correlation_s"].as<double>(go.multipath_tau_s);
        go.iono_tau_s = g["ionosphere_correlation_s"].as<double>(go.iono_tau_s);
        go.tropo_tau_s = g["troposphere_correlation_s"].as<double>(go.tropo_tau_s);
        go.doppler_sigma_a_mps = g["doppler_sigma_a_mps"].as<double>(go.doppler_sigma_a_mps);
        go.doppler_sigma_b_mps = g["doppler_sigma_b_mps"].as<double>(go.doppler_sigma_b_mps);
        eo.clock_q_bias_m2_per_s = g["receiver_clock_q_bias_s2_per_s"].as<double>(eo.clock_q_bias_m2_per_s / (kC * kC)) * kC * kC;
        eo.clock_q_drift_m2_per_s3 = g["receiver_clock_q_drift_s2_per_s3"].as<double>(eo.clock_q_drift_m2_per_s3 / (kC * kC)) * kC * kC;
      }
    }
    // The w frame's origin: the output ENU frame of the evaluation (not a state of the truth).
    if (y["truth"] && y["truth"]["origin_ecef_m"]) {
      const auto o = y["truth"]["origin_ecef_m"].as<std::vector<double>>();
      if (o.size() == 3) origin = Eigen::Vector3d(o[0], o[1], o[2]);
      yaw_w_to_enu = y["truth"]["yaw_w_to_enu_rad"].as<double>(0.0);
    }
  }
  eo.enu_origin_ecef = origin;
  RunSummary sum;
  if (eo.gnss_error_states) {
    // The correlated errors are states: the pseudorange σ is the white part alone.
    go.correlated_inflation = 0.0;
    go.atmosphere_inflation = 0.0;
  }

  // Camera: the model lifts the distorted pixels of features.csv to the unit plane. Without a
  // features file, the vision front end tracks the images (cam0/data.csv) in memory.
  std::shared_ptr<const vision::CameraModel> camera;
  std::vector<std::pair<double, std::vector<FeatureObservation>>> frames;
  const fs::path features_path = dir / "cam0/features.csv";
  std::vector<vision::FeatureObservation> feature_rows;
  if (ro.use_vision && fs::exists(config)) {
    const YAML::Node y = YAML::LoadFile(config.string());
    if (y["cam0"] && fs::exists(features_path)) {
      camera = vision::loadCameraModel(y["cam0"]);
      feature_rows = vision::readFeaturesCsv(features_path.string());
      sum.vision_source = "features";
    } else if (y["cam0"] && vision::datasetHasImages(dir.string())) {
      vision::TrackDatasetResult tracked =
          vision::trackDatasetImages(dir.string(), vision::datasetTrackOptions(dir.string()));
      camera = tracked.camera;
      feature_rows = std::move(tracked.features);
      sum.vision_source = "images";
      sum.skipped_frames = static_cast<int>(tracked.skipped.size());
    }
  }
  if (camera) {
    const std::vector<double> k = camera->parameters();
    eo.camera.enabled = true;
    eo.camera.T_imu_cam = Pose3(Rot3(Eigen::Matrix3d(camera->R_imu_cam())), camera->t_imu_cam());
    // Focal lengths: the first two intrinsics (fx, fy; MEI's gamma1, gamma2).
    eo.camera.fx = k.at(0);
    eo.camera.fy = k.at(1);
    if (camera->sigmaPx() > 0.0) eo.camera.sigma_px = camera->sigmaPx();
    for (const auto& r : feature_rows) {
      const double tf = static_cast<double>(r.t_ns) * 1e-9;
      if (frames.empty() || frames.back().first != tf) frames.emplace_back(tf, std::vector<FeatureObservation>{});
      Eigen::Vector2d xy, uv;
      Eigen::Matrix<double, 2, 3> H;
      if (!camera->liftToUnitPlane(Eigen::Vector2d(r.u, r.v), &xy)) continue;
      // The projection's Jacobian at the lifted point maps the pixel noise to the unit plane.
      if (!camera->project(xy.homogeneous(), &uv, &H)) continue;
      frames.back().second.push_back({static_cast<std::int64_t>(r.feature_id), xy, H.leftCols<2>()});
    }
  }

  // Inputs.
  const std::vector<sim::ImuCsvRow> imu_rows = sim::readImuCsv(imu_path);
  const gnss::NavigationData nav = gnss::readRinexNavigationFiles({nav_path});
  const gnss::ObservationData obs = gnss::readRinexObservation(obs_path);
  gnss::SppSolver spp(nav, obs.header);
  GnssMeasurementBuilder builder(nav, obs.header, go);
  Estimator est(eo);

  // Truth, for the evaluation only.
  std::vector<TruthRow> truth;
  const fs::path gt_path = dir / "groundtruth.csv";
  if (fs::exists(gt_path) && origin) {
    const std::vector<sim::GroundTruthRow> gt = sim::readGroundTruthCsv(gt_path.string());
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(yaw_w_to_enu, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    truth.reserve(gt.size());
    for (const sim::GroundTruthRow& row : gt) truth.push_back({static_cast<double>(row.t_ns) * 1e-9, Rz * row.p_w});
  }
  auto truthAt = [&](double t) -> std::optional<Eigen::Vector3d> {
    auto it = std::lower_bound(truth.begin(), truth.end(), t, [](const TruthRow& r, double x) { return r.t < x; });
    if (it == truth.end() || it == truth.begin()) {
      if (it != truth.end() && std::fabs(it->t - t) < 1e-6) return it->p;
      return std::nullopt;
    }
    const TruthRow& b = *it;
    const TruthRow& a = *(it - 1);
    const double s = (t - a.t) / (b.t - a.t);
    return Eigen::Vector3d((1 - s) * a.p + s * b.p);
  };

  std::ofstream epochs_csv, tum;
  if (!ro.out_dir.empty()) {
    fs::create_directories(ro.out_dir);
    epochs_csv.open(fs::path(ro.out_dir) / "epochs.csv");
    tum.open(fs::path(ro.out_dir) / "trajectory.tum");
    if (!epochs_csv || !tum) throw std::runtime_error(ro.out_dir + ": cannot write outputs");
    epochs_csv << "t_gps_s,status,reason,keyframe,sats,e,n,u,sigma_e,sigma_n,sigma_u,solve_ms,factors_imu,factors_pr,"
                  "factors_dopp,factors_vision,factors_clock,factors_prior,factors_marg,factors_excluded";
    if (eo.integrity.enabled) {
      epochs_csv << ",integrity_evaluated,integrity_reason,fault_detected,fault_remaining,excluded";
      for (const char* b : {"gnss", "imu", "vision"})
        epochs_csv << ",first_stat_" << b << ",stat_" << b << ",threshold_" << b << ",dof_" << b;
      for (const auto& m : integrity::allFaultModes()) epochs_csv << ",hpeb_" << m.name() << ",vpeb_" << m.name();
      epochs_csv << ",hpeb,vpeb,available";
      if (eo.integrity.paper_peb_alongside) epochs_csv << ",hpeb_paper,vpeb_paper,available_paper";
    }
    if (!truth.empty()) {
      epochs_csv << ",truth_e,truth_n,truth_u,err_e,err_n,err_u,hpe,vpe,nees,spp_hpe,spp_vpe";
      if (eo.integrity.enabled) epochs_csv << ",misleading,hazardous";
    }
    epochs_csv << "\n" << std::setprecision(10);
    tum << "# t_gps_s x_e y_n z_u qx qy qz qw (position only: identity orientation)\n" << std::setprecision(12);
  }

  sum.has_truth = !truth.empty();
  sum.integrity_enabled = eo.integrity.enabled;
  IntegrityAccumulator integrity_stats;
  std::vector<double> h_err, v_err, spp_h, spp_v, h_err_spp, v_err_spp, nees, solve;
  int beyond_e = 0, beyond_n = 0, beyond_u = 0;
  std::size_t imu_i = 0, frame_i = 0;
  const double t_first = imu_rows.empty() ? 0.0 : static_cast<double>(imu_rows.front().t_ns) * 1e-9;
  const Eigen::Vector3d origin_ecef = origin.value_or(Eigen::Vector3d::Zero());
  std::optional<Eigen::Vector3d> last_rx;
  for (std::size_t ei = 0; ei < obs.epochs.size(); ++ei) {
    const gnss::ObservationEpoch& epoch = obs.epochs[ei];
    if (epoch.flag > 1) continue;
    const double t = epoch.time.gpsSeconds();
    if (ro.max_duration_s > 0 && t - t_first > ro.max_duration_s) break;
    // Every IMU sample up to and including the first one at or after the epoch: the
    // pre-integration interpolates at t and needs a sample on both sides.
    while (imu_i < imu_rows.size() && (imu_i == 0 || static_cast<double>(imu_rows[imu_i - 1].t_ns) * 1e-9 < t)) {
      const sim::ImuCsvRow& r = imu_rows[imu_i];
      factors::ImuSample sample{static_cast<double>(r.t_ns) * 1e-9, r.accel, r.gyro};
      if (!ro.imu_filter || ro.imu_filter(sample)) est.addImu(sample);
      ++imu_i;
    }
    while (frame_i < frames.size() && frames[frame_i].first <= t + 0.01) {
      double tf = frames[frame_i].first;
      if (!ro.features_filter) {
        est.addFeatures(tf, frames[frame_i].second);
      } else {
        std::vector<FeatureObservation> f = frames[frame_i].second;
        if (ro.features_filter(tf, f)) est.addFeatures(tf, f);
      }
      ++frame_i;
    }
    const gnss::SppSolution sppsol = spp.solve(epoch);
    if (sppsol.valid) last_rx = sppsol.position_ecef;
    const bool outage = ro.outage_end_s > ro.outage_start_s && t - t_first >= ro.outage_start_s &&
                        t - t_first < ro.outage_end_s;
    // Before the first SPP fix there is no position for the elevation mask and the models: the
    // epoch reaches the estimator without measurements (it still gets its row).
    std::vector<factors::SatelliteMeasurement> meas;
    if (!outage && last_rx) meas = builder.build(epoch, *last_rx);
    // Observed satellites the builder had to leave out for want of an ephemeris: said in the
    // reason (they are never used, so the status and the integrity are unchanged).
    std::string no_ephemeris;
    if (!outage)
      for (const auto& so : epoch.satellites)
        if (!nav.select(so.sat, epoch.time)) no_ephemeris += (no_ephemeris.empty() ? "" : " ") + so.sat.toString();
    double t_in = t;
    if (ro.gnss_filter && !ro.gnss_filter(t_in, meas)) continue;
    ++sum.gnss_epochs;
    std::optional<EpochResult> res = est.addGnss(t_in, meas);
    if (ro.progress && ei % 100 == 0) ro.progress(static_cast<double>(ei) / static_cast<double>(obs.epochs.size()));
    if (!res) continue;
    if (!no_ephemeris.empty()) res->reason += "; no ephemeris for " + no_ephemeris + " (not used)";
    ++sum.output_epochs;
    if (res->keyframe) ++sum.keyframes;
    switch (res->status) {
      case EpochStatus::kOk: ++sum.ok; break;
      case EpochStatus::kDegraded: ++sum.degraded; break;
      case EpochStatus::kNotInitialized: ++sum.not_initialized; break;
      case EpochStatus::kFailed: ++sum.failed; break;
    }
    const bool solved = res->status == EpochStatus::kOk || res->status == EpochStatus::kDegraded;
    if (solved && res->keyframe) solve.push_back(res->solve_time_s);
    const Eigen::Vector3d sig = res->covariance_enu.diagonal().cwiseMax(0.0).cwiseSqrt();
    if (epochs_csv.is_open()) {
      epochs_csv << std::fixed << std::setprecision(3) << t << std::defaultfloat << std::setprecision(10) << ","
                 << toString(res->status) << ",\"" << res->reason << "\"," << res->keyframe << "," << res->satellites << ","
                 << res->position_enu.x() << "," << res->position_enu.y() << "," << res->position_enu.z() << ","
                 << sig.x() << "," << sig.y() << "," << sig.z() << "," << res->solve_time_s * 1e3 << ","
                 << res->factors.imu << "," << res->factors.pseudorange << "," << res->factors.doppler << ","
                 << res->factors.vision << "," << res->factors.clock << "," << res->factors.prior << ","
                 << res->factors.marginal << "," << res->factors.excluded;
      if (eo.integrity.enabled) writeIntegrityColumns(epochs_csv, res->integrity, eo.integrity.paper_peb_alongside);
      if (res->has_position)
        tum << std::fixed << std::setprecision(3) << t << std::defaultfloat << std::setprecision(10) << " "
            << res->position_enu.x() << " " << res->position_enu.y() << " " << res->position_enu.z()
            << " 0 0 0 1\n";
    }
    std::optional<Eigen::Vector3d> tr = truth.empty() ? std::nullopt : truthAt(t);
    if (tr && res->has_position) {
      const Eigen::Vector3d e = res->position_enu - *tr;
      const double hpe = e.head<2>().norm(), vpe = std::fabs(e.z());
      double q = std::numeric_limits<double>::quiet_NaN();
      double spp_hpe = q, spp_vpe = q;
      if (sppsol.valid) {
        const Eigen::Vector3d es = geodesy::ecefToEnu(sppsol.position_ecef, origin_ecef) - *tr;
        spp_hpe = es.head<2>().norm();
        spp_vpe = std::fabs(es.z());
      }
      if (solved) {
        q = e.dot(res->covariance_enu.ldlt().solve(e));
        h_err.push_back(hpe);
        v_err.push_back(e.z());
        nees.push_back(q);
        beyond_e += std::fabs(e.x()) > 3 * sig.x();
        beyond_n += std::fabs(e.y()) > 3 * sig.y();
        beyond_u += std::fabs(e.z()) > 3 * sig.z();
        if (sppsol.valid) {
          spp_h.push_back(spp_hpe);
          h_err_spp.push_back(hpe);
          v_err_spp.push_back(e.z());
          spp_v.push_back(geodesy::ecefToEnu(sppsol.position_ecef, origin_ecef).z() - tr->z());
        }
      }
      const IntegrityReport& ir = res->integrity;
      const bool misleading = ir.evaluated && hpe > ir.hpeb;
      const bool hazardous = ir.evaluated && hpe > eo.integrity.hal_m && eo.integrity.hal_m >= ir.hpeb;
      if (eo.integrity.enabled && solved) integrity_stats.add(t, *res, hpe, misleading, hazardous);
      if (epochs_csv.is_open()) {
        epochs_csv << "," << tr->x() << "," << tr->y() << "," << tr->z() << "," << e.x() << "," << e.y() << ","
                   << e.z() << "," << hpe << "," << vpe << "," << q << "," << spp_hpe << "," << spp_vpe;
        if (eo.integrity.enabled) epochs_csv << "," << misleading << "," << hazardous;
      }
    } else if (epochs_csv.is_open() && !truth.empty()) {
      epochs_csv << ",,,,,,,,,,," << (eo.integrity.enabled ? ",," : "");
    }
    if (eo.integrity.enabled && solved && !tr) integrity_stats.add(t, *res, -1.0, false, false);
    if (ro.on_epoch) ro.on_epoch(*res, tr ? &*tr : nullptr);
    if (epochs_csv.is_open()) epochs_csv << "\n";
  }
  sum.evaluated_epochs = static_cast<int>(h_err.size());
  sum.init_time_s = est.initialized() ? est.initializationTime() - est.firstSampleTime() : -1.0;
  sum.smoother = stats(h_err, v_err);
  sum.spp = stats(spp_h, spp_v);
  sum.smoother_where_spp = stats(h_err_spp, v_err_spp);
  if (!nees.empty()) {
    double a = 0;
    for (double x : nees) a += x;
    sum.nees_mean = a / static_cast<double>(nees.size());
    const double n = static_cast<double>(nees.size());
    sum.frac_e_3sigma = beyond_e / n;
    sum.frac_n_3sigma = beyond_n / n;
    sum.frac_u_3sigma = beyond_u / n;
  }
  sum.solve_p50_s = percentile(solve, 0.5);
  sum.solve_p99_s = percentile(solve, 0.99);
  sum.solve_max_s = solve.empty() ? 0.0 : *std::max_element(solve.begin(), solve.end());
  sum.marginalizations = est.marginalizations();
  sum.measurements_dropped_at_marginalization = est.measurementsDroppedAtMarginalization();
  sum.landmarks_dropped = est.landmarksDropped();
  if (eo.integrity.enabled) sum.integrity = integrity_stats.finish(readFaultWindows(dir / "faults.yaml"), eo.integrity);
  sum.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (!ro.out_dir.empty()) {
    std::ofstream js(fs::path(ro.out_dir) / "summary.json");
    js << toJson(sum);
  }
  return sum;
}

}  // namespace imgiv::app
