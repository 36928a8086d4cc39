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
#include <tuple>
#include <utility>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "imgiv/app/json_numbers.h"
#include "imgiv/core/geodesy.h"
#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/gnss/rinex_observation_reader.h"
#include "imgiv/gnss/spp.h"
#include "imgiv/sim/dataset_csv.h"
#include "dataset_inputs.h"
#include "integrity_evaluation.h"
#include "run_outputs.h"
#include "worst_directions_csv.h"
#include "yaw_unobservable_solution.h"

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

nlohmann::ordered_json budgetJson(const IntegritySummary& i) {
  nlohmann::ordered_json lines = nlohmann::ordered_json::array();
  for (const integrity::BudgetLine& l : i.budget.lines) {
    nlohmann::ordered_json x = {{"mode", l.mode}, {"prior", jsonNumber(l.prior)}, {"monitored", l.monitored},
                                {"risk", jsonNumber(l.risk)}};
    if (l.monitored) {
      x["p_hmi_given_h"] = jsonNumber(l.p_hmi_given_h);
      x["p_hmi_given_v"] = jsonNumber(l.p_hmi_given_v);
      x["p_md_h"] = jsonNumber(l.p_md_h);
      x["p_md_v"] = jsonNumber(l.p_md_v);
      x["k_h"] = jsonNumber(l.k_h);
      x["k_v"] = jsonNumber(l.k_v);
    } else {
      x["note"] = l.note;
    }
    lines.push_back(x);
  }
  return {{"num_satellites", i.num_satellites_max},
          {"num_satellites_min", i.num_satellites_min},
          {"modes", lines},
          {"p_thres", jsonNumber(i.budget.p_thres)},
          {"pairs_monitored", i.budget.pairs_monitored},
          {"pair_count", i.budget.pair_count},
          {"pair_prior", jsonNumber(i.budget.pair_prior)},
          {"unmonitored_total", jsonNumber(i.budget.unmonitored_total)},
          {"total", jsonNumber(i.budget.total)},
          {"p_hmi", jsonNumber(i.budget.p_hmi)},
          {"closed", i.budget.total <= i.budget.p_hmi * (1 + 1e-12)},
          {"epoch_total_max", jsonNumber(i.risk_total_max)}};
}

nlohmann::ordered_json integrityJson(const IntegritySummary& i) {
  nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
  for (const auto& [why, n] : i.unavailable_reasons) reasons[why] = n;
  nlohmann::ordered_json j = {
      {"integrity_epochs", i.integrity_epochs}, {"evaluated_epochs", i.evaluated_epochs},
      {"available_epochs", i.available_epochs}, {"availability", jsonNumber(i.availability)},
      {"availability_evaluated", jsonNumber(i.availability_evaluated)}, {"unavailable", reasons},
      {"between_keyframes", i.between_keyframes}, {"hpeb_mean", jsonNumber(i.hpeb_mean)},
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
  if (i.separation) {
    const SeparationSummary& ss = i.separation_bound;
    j["solution_separation"] = {{"epochs", ss.epochs},
                                {"available_epochs", ss.available_epochs},
                                {"availability", jsonNumber(ss.availability)},
                                {"hpl_mean", jsonNumber(ss.hpl_mean)},
                                {"vpl_mean", jsonNumber(ss.vpl_mean)},
                                {"alarms", ss.alarms},
                                {"misleading", ss.misleading},
                                {"misleading_available", ss.misleading_available},
                                {"hazardous", ss.hazardous},
                                {"sub_solutions_mean", jsonNumber(ss.modes_mean)}};
  }
  nlohmann::ordered_json modes = nlohmann::ordered_json::object();
  for (const auto& [m, v] : i.mode_hpeb_mean) modes[m] = jsonNumber(v);
  j["mode_hpeb_mean"] = modes;
  j["risk"] = {{"unit", i.risk.unit},
               {"error_correlation_s", jsonNumber(i.risk.error_correlation_s)},
               {"samples_per_hour", jsonNumber(i.risk.samples_per_hour)},
               {"priors_converted", i.risk.priors_converted},
               {"p_hmi_per_epoch", jsonNumber(i.risk.p_hmi_per_epoch)},
               {"p_hmi_per_hour", jsonNumber(i.risk.p_hmi_per_hour)}};
  j["risk_budget"] = budgetJson(i);
  nlohmann::ordered_json faults = nlohmann::ordered_json::array();
  for (const FaultDetectionReport& d : i.faults) faults.push_back(faultJson(d));
  j["faults"] = faults;
  return j;
}

nlohmann::ordered_json originJson(const RunSummary& s) {
  const geodesy::Geodetic g = geodesy::ecefToGeodetic(s.enu_origin_ecef);
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  return {{"source", s.enu_origin_source},
          {"ecef_m", {jsonNumber(s.enu_origin_ecef.x()), jsonNumber(s.enu_origin_ecef.y()), jsonNumber(s.enu_origin_ecef.z())}},
          {"lat_deg", jsonNumber(g.latitude_rad * kDeg)},
          {"lon_deg", jsonNumber(g.longitude_rad * kDeg)},
          {"h_m", jsonNumber(g.height_m)}};
}

}  // namespace

std::string toJson(const RunSummary& s) {
  nlohmann::ordered_json j = {
      {"gnss_epochs", s.gnss_epochs},
      {"output_epochs", s.output_epochs},
      {"evaluated_epochs", s.evaluated_epochs},
      {"status", {{"ok", s.ok}, {"degraded", s.degraded}, {"not_initialized", s.not_initialized}, {"failed", s.failed}}},
      {"has_truth", s.has_truth},
      {"enu_origin", originJson(s)},
      {"init_time_s", jsonNumber(s.init_time_s)},
      {"vision",
       {{"source", s.vision_source},
        {"skipped_frames", s.skipped_frames},
        {"landmarks_dropped", s.landmarks_dropped},
        {"frames", s.camera_frames.frames},
        {"frames_taken", s.camera_frames.taken},
        {"frames_taken_compensated", s.camera_frames.taken_compensated},
        {"frames_not_taken", s.camera_frames.frames - s.camera_frames.taken},
        {"keyframes_without_frame", s.camera_frames.keyframes_without_frame},
        {"observations", s.camera_frames.observations},
        {"observations_without_velocity", s.camera_frames.observations_without_velocity},
        {"vision_factors_per_keyframe", jsonNumber(s.keyframes > 0 ? static_cast<double>(s.vision_factor_sum) /
                                                                          s.keyframes : 0.0)}}},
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
      {"imu_reintegrations", s.imu_reintegrations},
      {"keyframes", s.keyframes}};
  if (s.integrity_enabled) j["integrity"] = integrityJson(s.integrity);
  nlohmann::ordered_json held = {{"epochs", s.yaw_unobservable_epochs},
                                 {"yaw_held_epochs", s.yaw_held_epochs},
                                 {"errors", statsJson(s.yaw_unobservable)}};
  if (s.integrity_enabled) held["integrity"] = integrityJson(s.yaw_unobservable_integrity);
  j["yaw_unobservable"] = held;
  j["wall_time_s"] = jsonNumber(s.wall_time_s);
  return jsonText(j);
}

namespace {

// The estimate's errors against the truth over the solved epochs, and the SPP's beside them.
struct ErrorAccumulator {
  std::vector<double> h_err, v_err, spp_h, spp_v, h_err_spp, v_err_spp, nees;
  int beyond_e = 0, beyond_n = 0, beyond_u = 0;

  void add(const Eigen::Vector3d& e, const Eigen::Vector3d& sig, double q, const std::optional<Eigen::Vector3d>& spp_e) {
    h_err.push_back(e.head<2>().norm());
    v_err.push_back(e.z());
    nees.push_back(q);
    beyond_e += std::fabs(e.x()) > 3 * sig.x();
    beyond_n += std::fabs(e.y()) > 3 * sig.y();
    beyond_u += std::fabs(e.z()) > 3 * sig.z();
    if (spp_e) {
      spp_h.push_back(spp_e->head<2>().norm());
      h_err_spp.push_back(e.head<2>().norm());
      v_err_spp.push_back(e.z());
      spp_v.push_back(spp_e->z());
    }
  }
  void fill(RunSummary& sum) const {
    sum.evaluated_epochs = static_cast<int>(h_err.size());
    sum.smoother = stats(h_err, v_err);
    sum.spp = stats(spp_h, spp_v);
    sum.smoother_where_spp = stats(h_err_spp, v_err_spp);
    if (nees.empty()) return;
    double a = 0;
    for (double x : nees) a += x;
    const double n = static_cast<double>(nees.size());
    sum.nees_mean = a / n;
    sum.frac_e_3sigma = beyond_e / n;
    sum.frac_n_3sigma = beyond_n / n;
    sum.frac_u_3sigma = beyond_u / n;
  }
};

// Each epoch against the truth: the errors and NEES of the solved epochs, the integrity
// accounting (misleading: HPE > HPEB; hazardous: HPE > AL ≥ HPEB), and the row's truth columns.
// The epochs before the yaw is aligned (`held`: the yaw-held window's and the SPP's) are accounted apart.
struct RunEvaluation {
  const estimator::IntegrityOptions& io;
  RunOutputs& outputs;
  ErrorAccumulator errors, held_errors;
  IntegrityAccumulator integrity, held_integrity;

  void addEpoch(double t, const EpochResult& r, bool solved, bool held, const Eigen::Vector3d& sig,
                const std::optional<Eigen::Vector3d>& tr, const std::optional<Eigen::Vector3d>& spp_enu) {
    IntegrityAccumulator& monitor = held ? held_integrity : integrity;
    if (tr && r.has_position) {
      const Eigen::Vector3d e = r.position_enu - *tr;
      const double hpe = e.head<2>().norm(), vpe = std::fabs(e.z());
      const double nan = std::numeric_limits<double>::quiet_NaN();
      double q = nan;
      std::optional<Eigen::Vector3d> spp_e;
      if (spp_enu) spp_e = *spp_enu - *tr;
      if (solved) {
        q = e.dot(r.covariance_enu.ldlt().solve(e));
        (held ? held_errors : errors).add(e, sig, q, spp_e);
      }
      const IntegrityReport& ir = r.integrity;
      const bool misleading = ir.evaluated && hpe > ir.hpeb;
      const bool hazardous = ir.evaluated && hpe > io.hal_m && io.hal_m >= ir.hpeb;
      if (io.enabled) monitor.add(t, r, hpe, misleading, hazardous);
      const TruthColumns columns{*tr, e, hpe, vpe, q, spp_e ? spp_e->head<2>().norm() : nan,
                                 spp_e ? std::fabs(spp_e->z()) : nan, misleading, hazardous};
      outputs.writeTruth(&columns);
    } else {
      outputs.writeTruth(nullptr);
    }
    if (io.enabled && !(tr && r.has_position)) monitor.add(t, r, -1.0, false, false);
  }
};

void countStatus(const EpochResult& r, RunSummary& sum) {
  ++sum.output_epochs;
  if (r.keyframe) {
    ++sum.keyframes;
    sum.vision_factor_sum += r.factors.vision;
  }
  switch (r.status) {
    case EpochStatus::kOk: ++sum.ok; break;
    case EpochStatus::kDegraded: ++sum.degraded; break;
    case EpochStatus::kNotInitialized: ++sum.not_initialized; break;
    case EpochStatus::kFailed: ++sum.failed; break;
  }
}

// The sensor streams of the dataset fed to the estimator in time order, epoch by epoch.
class SensorFeed {
 public:
  /// frame_lead_s: CameraOptions::max_frame_offset_s (a keyframe at t may take a frame that late).
  SensorFeed(const RunOptions& ro, const std::vector<sim::ImuCsvRow>& imu, const CameraFrames& camera, Estimator& est,
             double frame_lead_s)
      : ro_(ro), imu_(imu), frames_(camera.frames), est_(est), frame_lead_s_(frame_lead_s) {}

  /// Every IMU sample up to and including the first one at or after t (the pre-integration
  /// interpolates at t and needs a sample on both sides), and the frames up to t + frame_lead_s.
  void feedUntil(double t) {
    while (imu_i_ < imu_.size() && (imu_i_ == 0 || static_cast<double>(imu_[imu_i_ - 1].t_ns) * 1e-9 < t)) {
      const sim::ImuCsvRow& r = imu_[imu_i_];
      factors::ImuSample sample{static_cast<double>(r.t_ns) * 1e-9, r.accel, r.gyro};
      if (!ro_.imu_filter || ro_.imu_filter(sample)) est_.addImu(sample);
      ++imu_i_;
    }
    while (frame_i_ < frames_.size() && frames_[frame_i_].first <= t + frame_lead_s_) {
      double tf = frames_[frame_i_].first;
      if (!ro_.features_filter) {
        est_.addFeatures(tf, frames_[frame_i_].second);
      } else {
        std::vector<FeatureObservation> f = frames_[frame_i_].second;
        if (ro_.features_filter(tf, f)) est_.addFeatures(tf, f);
      }
      ++frame_i_;
    }
  }

 private:
  const RunOptions& ro_;
  const std::vector<sim::ImuCsvRow>& imu_;
  const std::vector<std::pair<double, std::vector<FeatureObservation>>>& frames_;
  Estimator& est_;
  double frame_lead_s_;
  std::size_t imu_i_ = 0, frame_i_ = 0;
};

// Observed satellites the builder has to leave out for want of an ephemeris, for the reason.
std::string satellitesWithoutEphemeris(const gnss::ObservationEpoch& epoch, const gnss::NavigationData& nav) {
  std::string out;
  for (const auto& so : epoch.satellites) {
    if (nav.select(so.sat, epoch.time)) continue;
    if (!out.empty()) out += ' ';
    out += so.sat.toString();
  }
  return out;
}

// The output ENU origin (RunSummary::enu_origin_ecef): fixed before the run so that every
// output, before and after the window starts, is in one frame.
std::pair<Eigen::Vector3d, std::string> outputOrigin(const DatasetConfig& cfg, const gnss::ObservationData& obs,
                                                     const gnss::NavigationData& nav) {
  if (cfg.origin) return {*cfg.origin, "config"};
  gnss::SppSolver spp(nav, obs.header);
  for (const gnss::ObservationEpoch& e : obs.epochs) {
    if (e.flag > 1) continue;
    const gnss::SppSolution fix = spp.solve(e);
    if (fix.valid) return {fix.position_ecef, "first SPP fix"};
  }
  return {obs.header.approx_position_m, "RINEX header"};
}

// An epoch's SPP (the models' approximate position, kept in last_rx) and its measurements: none
// in a simulated outage, and none before the first SPP fix, when there is no position for the
// elevation mask and the models (the epoch still reaches the estimator and gets its row). The
// satellites without an ephemeris are said in the reason (they are never used, so the status
// and the integrity are unchanged).
struct EpochInputs {
  gnss::SppSolution spp;
  std::vector<factors::SatelliteMeasurement> measurements;
  std::string no_ephemeris;
};

EpochInputs epochInputs(const gnss::ObservationEpoch& epoch, bool outage, gnss::SppSolver& spp,
                        const GnssMeasurementBuilder& builder, const gnss::NavigationData& nav,
                        std::optional<Eigen::Vector3d>& last_rx) {
  EpochInputs in;
  in.spp = spp.solve(epoch);
  if (in.spp.valid) last_rx = in.spp.position_ecef;
  if (!outage && last_rx) in.measurements = builder.build(epoch, *last_rx);
  if (!outage) in.no_ephemeris = satellitesWithoutEphemeris(epoch, nav);
  return in;
}

// The run's figures after its last epoch, and summary.json in the output folder.
void finishSummary(const RunOptions& ro, const fs::path& dir, const Estimator& est,
                   const estimator::IntegrityOptions& io, RunEvaluation& evaluation, std::vector<double>& solve,
                   double wall_time_s, RunSummary& sum) {
  evaluation.errors.fill(sum);
  sum.init_time_s = est.initialized() ? est.initializationTime() - est.firstSampleTime() : -1.0;
  sum.solve_p50_s = percentile(solve, 0.5);
  sum.solve_p99_s = percentile(solve, 0.99);
  sum.solve_max_s = solve.empty() ? 0.0 : *std::max_element(solve.begin(), solve.end());
  sum.marginalizations = est.marginalizations();
  sum.measurements_dropped_at_marginalization = est.measurementsDroppedAtMarginalization();
  sum.landmarks_dropped = est.landmarksDropped();
  sum.imu_reintegrations = est.imuReintegrations();
  sum.camera_frames = est.cameraFrameStats();
  sum.yaw_unobservable = stats(evaluation.held_errors.h_err, evaluation.held_errors.v_err);
  if (io.enabled) {
    const std::vector<FaultWindow> faults = readFaultWindows(dir / "faults.yaml");
    sum.integrity = evaluation.integrity.finish(faults, io);
    sum.yaw_unobservable_integrity = evaluation.held_integrity.finish(faults, io);
  }
  sum.wall_time_s = wall_time_s;
  if (!ro.out_dir.empty()) {
    std::ofstream js(fs::path(ro.out_dir) / "summary.json");
    js << toJson(sum);
  }
}

}  // namespace

RunSummary runDataset(const RunOptions& ro) {
  const auto wall0 = std::chrono::steady_clock::now();
  const fs::path dir(ro.dataset);
  DatasetConfig cfg = readDatasetConfig(ro);
  EstimatorOptions& eo = cfg.estimator;
  if (eo.gnss_error_states) {
    // The correlated errors are states: the pseudorange σ is the white part alone.
    cfg.gnss.correlated_inflation = 0.0;
    cfg.gnss.atmosphere_inflation = 0.0;
  }
  RunSummary sum;
  const CameraFrames camera = loadCameraFrames(dir, cfg.cam0, ro.use_vision, eo.camera);
  sum.vision_source = camera.source;
  sum.skipped_frames = camera.skipped_frames;

  const std::vector<sim::ImuCsvRow> imu_rows = sim::readImuCsv(cfg.imu_path);
  const gnss::NavigationData nav = gnss::readRinexNavigationFiles(cfg.nav_paths);
  const gnss::ObservationData obs = gnss::readRinexObservation(cfg.obs_path);
  std::tie(sum.enu_origin_ecef, sum.enu_origin_source) = outputOrigin(cfg, obs, nav);
  eo.enu_origin_ecef = sum.enu_origin_ecef;
  gnss::SppSolver spp(nav, obs.header);
  // The answer while the yaw is unobservable, with the run's integrity numbers (its own
  // solver: the one above stays the baseline and the models' approximate position).
  gnss::SppSolver spp_held(nav, obs.header, yawUnobservableSppOptions(eo.integrity));
  GnssMeasurementBuilder builder(nav, obs.header, cfg.gnss);
  Estimator est(eo);
  const Truth truth(dir, cfg.origin, cfg.yaw_w_to_enu);  // for the evaluation only
  RunOutputs outputs(ro.out_dir, eo.integrity, !truth.empty(), sum.enu_origin_ecef);
  WorstDirectionsCsv worst_directions(ro.out_dir, ro.worst_directions && eo.integrity.enabled);

  sum.has_truth = !truth.empty();
  sum.integrity_enabled = eo.integrity.enabled;
  RunEvaluation evaluation{eo.integrity, outputs, {}, {}, {}, {}};
  std::vector<double> solve;
  SensorFeed feed(ro, imu_rows, camera, est, std::max(0.01, eo.camera.max_frame_offset_s));
  const double t_first = imu_rows.empty() ? 0.0 : static_cast<double>(imu_rows.front().t_ns) * 1e-9;
  // A replay's recording may go on after its IMU (--duration): the run ends with the IMU.
  const double t_last_imu = imu_rows.empty() ? 0.0 : static_cast<double>(imu_rows.back().t_ns) * 1e-9;
  const Eigen::Vector3d& origin_ecef = sum.enu_origin_ecef;
  std::optional<Eigen::Vector3d> last_rx;
  for (std::size_t ei = 0; ei < obs.epochs.size(); ++ei) {
    const gnss::ObservationEpoch& epoch = obs.epochs[ei];
    if (epoch.flag > 1) continue;
    const double t = epoch.time.gpsSeconds();
    if (ro.max_duration_s > 0 && t - t_first > ro.max_duration_s) break;
    if (!imu_rows.empty() && t > t_last_imu + 1e-6) break;
    feed.feedUntil(t);
    const bool outage = ro.outage_end_s > ro.outage_start_s && t - t_first >= ro.outage_start_s &&
                        t - t_first < ro.outage_end_s;
    EpochInputs in = epochInputs(epoch, outage, spp, builder, nav, last_rx);
    std::vector<factors::SatelliteMeasurement>& meas = in.measurements;
    double t_in = t;
    if (ro.gnss_filter && !ro.gnss_filter(t_in, meas)) continue;
    ++sum.gnss_epochs;
    const bool started = est.initialized();
    std::optional<EpochResult> res = est.addGnss(t_in, meas);
    if (ro.progress && ei % 100 == 0) ro.progress(static_cast<double>(ei) / static_cast<double>(obs.epochs.size()));
    if (!res) {
      if (started && eo.integrity.enabled) evaluation.integrity.addSkipped(t, "no estimator output");
      continue;
    }
    bool held = answeredBeforeYawAlignment(*res);  // the yaw-held window's
    sum.yaw_held_epochs += held;
    if (waitsForYaw(*res)) {
      const gnss::SppSolution held_fix = spp_held.solve(epoch);
      held = answerWithSpp(held_fix, origin_ecef, eo.integrity, *res);
    }
    sum.yaw_unobservable_epochs += held;
    if (!in.no_ephemeris.empty()) res->reason += "; no ephemeris for " + in.no_ephemeris + " (not used)";
    countStatus(*res, sum);
    const bool solved = res->status == EpochStatus::kOk || res->status == EpochStatus::kDegraded;
    if (solved && res->keyframe) solve.push_back(res->solve_time_s);
    const Eigen::Vector3d sig = res->covariance_enu.diagonal().cwiseMax(0.0).cwiseSqrt();
    outputs.writeEpoch(t, *res, sig);
    worst_directions.write(t, *res);
    const std::optional<Eigen::Vector3d> tr = truth.empty() ? std::nullopt : truth.at(t);
    std::optional<Eigen::Vector3d> spp_enu;
    if (in.spp.valid) spp_enu = geodesy::ecefToEnu(in.spp.position_ecef, origin_ecef);
    evaluation.addEpoch(t, *res, solved, held, sig, tr, spp_enu);
    if (ro.on_epoch) ro.on_epoch(*res, tr ? &*tr : nullptr);
    if (ro.on_window) ro.on_window(est, *res);
    outputs.endRow();
  }
  finishSummary(ro, dir, est, eo.integrity, evaluation, solve,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(), sum);
  return sum;
}

}  // namespace imgiv::app
