#include "imgiv/estimator/estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>
#include <typeinfo>

#include <Eigen/Geometry>

#include "imgiv/core/geodesy.h"
#include "imgiv/core/linear_prior_factor.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/nonlinear_optimizer.h"
#include "imgiv/core/schur_marginalization.h"
#include "imgiv/core/so3_jacobians.h"
#include "imgiv/estimator/snapshot_solution.h"
#include "imgiv/factors/clock_factors.h"
#include "imgiv/factors/correlated_error_factors.h"
#include "imgiv/factors/doppler_factor.h"
#include "imgiv/factors/excluded_factor.h"
#include "imgiv/factors/imu_factor.h"
#include "imgiv/factors/imu_propagated_gnss_factors.h"
#include "imgiv/factors/inverse_depth_factor.h"
#include "imgiv/factors/prior_factor.h"
#include "imgiv/factors/pseudorange_factor.h"
#include "imgiv/estimator/gnss_error_states.h"
#include "local_frames.h"
#include "measurement_factors.h"

namespace imgiv::estimator {

using namespace imgiv::symbol_shorthand;
using factors::Vector1;
using factors::Vector4;
using factors::Vector6;

const char* toString(EpochStatus status) {
  switch (status) {
    case EpochStatus::kOk: return "ok";
    case EpochStatus::kDegraded: return "degraded";
    case EpochStatus::kNotInitialized: return "not_initialized";
    case EpochStatus::kFailed: return "failed";
  }
  return "unknown";
}

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// σ of the prior that fixes a yaw gauge (ψ once aligned, the heading in w while held) [rad].
constexpr double kGaugeSigmaRad = 1e-3;

GnssFactorOptions gnssFactorOptions(const EstimatorOptions& o) {
  GnssFactorOptions go;
  go.error_states = o.gnss_error_states;
  go.error_state_options = {o.atmosphere_block_keyframes, o.gnss_error_min_correlation};
  go.clock_q_bias_m2_per_s = o.clock_q_bias_m2_per_s;
  go.clock_q_drift_m2_per_s3 = o.clock_q_drift_m2_per_s3;
  return go;
}

// The window: a lag of window_size keyframes (every keyframe's states carry its time).
FixedLagSmootherParams smootherParams(const EstimatorOptions& o) {
  if (o.window_size < 2) throw std::invalid_argument("EstimatorOptions: window_size must be >= 2");
  FixedLagSmootherParams sp;
  sp.lag_keyframes = o.window_size;
  return sp;
}

InitializerOptions initializerOptions(const EstimatorOptions& o) {
  InitializerOptions io;
  io.min_standstill_s = o.min_standstill_s;
  io.yaw_init_speed_mps = o.yaw_init_speed_mps;
  io.gravity_magnitude = o.gravity_magnitude;
  io.hold_yaw = o.hold_yaw_before_alignment;
  io.enu_origin_ecef = o.enu_origin_ecef;
  return io;
}
}  // namespace

Estimator::Estimator(EstimatorOptions options)
    : opt_(std::move(options)),
      imu_(opt_.imu),
      first_imu_t_(kNaN),
      initializer_(initializerOptions(opt_)),
      init_time_s_(kNaN),
      smoother_(smootherParams(opt_)),
      vision_(opt_.camera),
      gnss_(gnssFactorOptions(opt_)),
      input_guard_({opt_.imu.max_sample_interval_s, opt_.clock_jump_threshold_m}) {
  if (opt_.keyframe_interval_s <= 0.0)
    throw std::invalid_argument("EstimatorOptions: keyframe_interval_s must be > 0");
}

Estimator::~Estimator() = default;

void Estimator::addImu(const factors::ImuSample& s) {
  if (!input_guard_.acceptImu(s, imu_.lastSample())) return;  // said in the next results
  if (!imu_.lastSample()) first_imu_t_ = s.t_s;
  if (!window_started_ || yaw_held_) initializer_.addImu(imu_.lastSample(), s);
  imu_.addSample(s);
}

void Estimator::addFeatures(double t, const std::vector<FeatureObservation>& features) {
  ++frames_;
  if (!opt_.camera.enabled) return;
  if (!input_guard_.acceptFrame(t, features)) return;  // dropped, and said in the next results
  // Frames older than the last keyframe can no longer be a keyframe's frame.
  vision_.addFrame(t, features, window_.empty() ? t - 1.0 : window_.back().t - opt_.camera.max_frame_offset_s);
}

bool Estimator::isKeyframeEpoch(double t) const {
  const double elapsed = t - window_.back().t;
  if (elapsed >= opt_.keyframe_interval_s - 1e-6) return true;
  if (!opt_.camera.enabled || opt_.keyframe_parallax_px <= 0.0 || elapsed < opt_.min_keyframe_interval_s - 1e-6)
    return false;
  return vision_.parallaxReached(t, opt_.keyframe_parallax_px, opt_.keyframe_min_tracked);
}

std::optional<EpochResult> Estimator::processGnss(double t, const std::vector<factors::SatelliteMeasurement>& meas) {
  if (!window_started_ || yaw_held_) {
    if (std::optional<EpochResult> r = initializeAt(t, meas)) return r;
  }
  if (!isKeyframeEpoch(t)) {
    EpochResult r = predictBetweenKeyframes(t, static_cast<int>(meas.size()));
    const bool attach = opt_.gnss_between_keyframes && r.status != EpochStatus::kFailed && !meas.empty() &&
                        t - last_gnss_in_window_t_ >= opt_.gnss_between_interval_s - 1e-6;
    if (attach && !attachBetweenKeyframes(t, meas))
      r.reason += " (GNSS not attached: IMU does not cover the epoch)";
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Keyframe& last = window_.back();
  const std::uint64_t i = last.index, k = next_index_++;
  const double dt = t - last.t;
  std::optional<factors::ImuPreintegration> pim;
  try {
    pim = imu_.preintegrate(i, last.t, values(), t);
  } catch (const std::invalid_argument& e) {
    EpochResult r;
    r.t_s = t;
    r.status = EpochStatus::kFailed;
    r.reason = std::string("IMU does not cover the keyframe interval: ") + e.what();
    --next_index_;
    return r;
  }
  // Between the last solve and this one, and before the oldest keyframe's factor is linearized
  // into the marginalization prior (whose factors keep their pre-integration: first estimates).
  if (opt_.reintegrate_imu) imu_reintegrations_ += imu_.reintegrateMoved(graph(), values());
  WindowUpdate update = newUpdate();
  imu_.addKeyframe(i, k, t, std::move(*pim), update);
  const Vector1 d_i = values().at<Vector1>(D(i));
  const Vector4 c_k = values().at<Vector4>(C(i)) + Vector4::Constant(d_i(0) * dt);
  update.insert(C(k), c_k, t);
  update.insert(D(k), d_i, t);
  gnss_.addClockLinks(i, k, dt, update);
  gnss_.addEpoch(k, t, meas, *anchor_, c_k, update);
  if (!meas.empty()) drift_unmeasured_ = false;  // two keyframes' clocks give the drift
  last_gnss_in_window_t_ = t;
  if (opt_.camera.enabled) vision_.addKeyframe(k, t, update);
  window_.push_back({k, t, static_cast<int>(meas.size())});
  if (static_cast<int>(window_.size()) > opt_.window_size) leaveOldest(update);
  update.apply(false);
  imu_.trim(t - 1.0);
  return solveAndReport(t, static_cast<int>(meas.size()), t0);
}

bool Estimator::attachBetweenKeyframes(double t, const std::vector<factors::SatelliteMeasurement>& meas) {
  const Keyframe& last = window_.back();
  std::shared_ptr<const factors::ImuPreintegration> pim;
  try {
    pim = std::make_shared<factors::ImuPreintegration>(imu_.preintegrate(last.index, last.t, values(), t));
  } catch (const std::invalid_argument&) {
    return false;
  }
  WindowUpdate update = newUpdate();
  gnss_.addBetweenEpoch(last.index, last.t, t, meas, *anchor_, std::move(pim), update);
  update.apply(false);
  last_gnss_in_window_t_ = t;
  return true;
}

std::optional<EpochResult> Estimator::initializeAt(double t, const std::vector<factors::SatelliteMeasurement>& meas) {
  const bool imu_covers = imu_.lastSample() && imu_.lastSample()->t_s >= t - 0.05;
  if (!window_started_ && !imu_covers) return notInitializedResult(t, "no IMU data up to the epoch");
  EpochResult r;
  const std::optional<Alignment> alignment = imu_covers ? initializer_.tryAlign(t, meas, r) : std::nullopt;
  if (!alignment) {
    if (window_started_) return std::nullopt;
    return r;
  }
  if (window_started_) {
    if (alignment->yaw_held) return std::nullopt;
    forgetWindow();
  }
  startWindow(t, meas, *alignment);
  return solveAndReport(t, static_cast<int>(meas.size()), std::chrono::steady_clock::now());
}

void Estimator::forgetWindow() {
  // The smoother (not assignable: its optimizer holds the factorizations) made anew in place.
  std::destroy_at(&smoother_);
  std::construct_at(&smoother_, smootherParams(opt_));
  window_.clear();
  next_index_ = 0;
  factor_keyframe_.clear();
  vision_.forgetWindow();
  gnss_ = GnssFactorBuilder(gnssFactorOptions(opt_));
  imu_.forgetKeyframes();
  anchor_.reset();
  last_kf_cov_valid_ = false;
  last_kf_result_ = EpochResult();
  unresolved_fault_blocks_.clear();
  last_gnss_in_window_t_ = -std::numeric_limits<double>::infinity();
  window_started_ = false;
  yaw_held_ = false;
  drift_unmeasured_ = false;
}

void Estimator::startWindow(double t, const std::vector<factors::SatelliteMeasurement>& meas,
                            const Alignment& alignment) {
  const SnapshotSolution& snap = alignment.snapshot;
  imu_.setGravity(alignment.gravity_w);
  anchor_ = std::make_unique<factors::EcefAnchor>(snap.position_ecef);
  origin_ = opt_.enu_origin_ecef.value_or(snap.position_ecef);
  R_out_ = ecefToEnu(origin_) * anchor_->rotationEnuToEcef();
  const std::uint64_t k = next_index_++;
  const Rot3 R0 = alignment.R_wb;
  Vector6 b0;
  b0 << Eigen::Vector3d::Zero(), alignment.gyro_bias;
  Vector1 d0;
  d0 << snap.drift_mps;
  Vector1 y0 = Vector1::Zero();
  WindowUpdate update = newUpdate();
  update.insert(P(k), Eigen::Vector3d::Zero().eval(), t);
  update.insert(Q(k), R0, t);
  update.insert(V(k), alignment.v_w, t);
  update.insert(B(k), b0, t);
  update.insert(C(k), Vector4(snap.clocks_m), t);
  update.insert(D(k), d0, t);
  update.insert(Y(0), y0);  // no timestamp: never behind the lag
  using factors::PriorFactor;
  update.add(std::make_shared<PriorFactor<Eigen::Vector3d>>(
      P(k), Eigen::Vector3d::Zero(), NoiseModel::Isotropic(3, opt_.prior_position_m)));
  update.add(std::make_shared<PriorFactor<Eigen::Vector3d>>(
      V(k), alignment.v_w, NoiseModel::Isotropic(3, opt_.prior_velocity_mps)));
  // Attitude: roll/pitch from the standstill, heading from the Doppler alignment; the prior is
  // stated in w (δθ_w) and applied in the body tangent of PriorFactor<Rot3> (δθ_b = R_wbᵀ δθ_w).
  // Yaw held: the heading in w is the gauge, and ψ carries the yaw's uncertainty (estimator.h).
  yaw_held_ = alignment.yaw_held;
  const double heading_sigma = yaw_held_ ? kGaugeSigmaRad : opt_.prior_heading_rad;
  const double psi_sigma = yaw_held_ ? opt_.prior_held_yaw_rad : kGaugeSigmaRad;
  const Eigen::Vector3d s_w(opt_.prior_roll_pitch_rad, opt_.prior_roll_pitch_rad, heading_sigma);
  const Eigen::Matrix3d cov_w = s_w.array().square().matrix().asDiagonal();
  update.add(std::make_shared<PriorFactor<Rot3>>(
      Q(k), R0, NoiseModel::Gaussian(R0.matrix().transpose() * cov_w * R0.matrix())));
  Vector6 sb;
  sb << Eigen::Vector3d::Constant(opt_.prior_accel_bias_mps2), Eigen::Vector3d::Constant(opt_.prior_gyro_bias_radps);
  update.add(std::make_shared<PriorFactor<Vector6>>(B(k), b0, NoiseModel::Diagonal(sb)));
  update.add(std::make_shared<PriorFactor<Vector4>>(C(k), Vector4(snap.clocks_m), NoiseModel::Isotropic(4, 30.0)));
  drift_unmeasured_ = !snap.velocity_valid;
  const double drift_sigma = drift_unmeasured_ ? opt_.prior_drift_without_doppler_mps : opt_.prior_drift_mps;
  update.add(std::make_shared<PriorFactor<Vector1>>(D(k), d0, NoiseModel::Isotropic(1, drift_sigma)));
  // ψ is a gauge once the heading is in the state: held at 0 (w parallel to ENU at the anchor).
  update.add(std::make_shared<PriorFactor<Vector1>>(Y(0), y0, NoiseModel::Isotropic(1, psi_sigma)));
  gnss_.addEpoch(k, t, meas, *anchor_, Vector4(snap.clocks_m), update);
  last_gnss_in_window_t_ = t;
  if (opt_.camera.enabled) vision_.addKeyframe(k, t, update);
  update.apply(false);
  window_.push_back({k, t, static_cast<int>(meas.size())});
  window_started_ = true;
  init_time_s_ = t;
  imu_.trim(t - 1.0);
}

void Estimator::leaveOldest(WindowUpdate& update) {
  const std::uint64_t k = window_.front().index;
  std::vector<Key> keys{P(k), Q(k), V(k), B(k), C(k), D(k)};  // behind the lag in this update
  // The GNSS error states used only by keyframes up to k, but each chain's newest while it
  // still correlates with what comes (gnss_error_states.h).
  for (Key key : gnss_.leavingStates(window_[1].index, window_.back().t)) {
    update.marginalize(key);
    keys.push_back(key);
  }
  vision_.dropAnchoredIn(k, update);
  if (!unresolved_fault_blocks_.empty()) {
    // A fault detected and not excluded is still in these measurements: marginalized, it would
    // stay in the prior after its rows leave the window (with detection only, an IMU step left
    // the window 7 m off, every test passing, for the rest of a 1500 s run). Removed in the
    // update that marginalizes (before it does), the prior keeps only the other blocks'
    // information.
    for (FactorHandle h : factorsTouching(graph(), keys)) {
      const Factor* f = graph().at(h).get();
      if (update.removing(h) || !unresolved_fault_blocks_.count(f->block()) || !isSensorMeasurement(f)) continue;
      update.remove(h);
      ++measurements_dropped_at_marginalization_;
    }
  }
  window_.pop_front();
  ++marginalizations_;
}

OptimizerResult Estimator::optimizeWindow() {
  WindowUpdate update = newUpdate();
  vision_.dropInvalid(update);
  OptimizerResult res = update.apply(true).optimizer;
  // A landmark driven to the boundary of its factors' domain makes LM reject steps, which
  // leaves λ above the undamped range: only then is the pass over the landmarks repeated.
  if (res.final_lambda > smoother_.params().optimizer.undamped_lambda && vision_.dropInvalid(update) > 0)
    res = update.apply(true).optimizer;
  return res;
}

EpochResult Estimator::predictBetweenKeyframes(double t, int satellites) {
  const auto t0 = std::chrono::steady_clock::now();
  EpochResult r;
  r.t_s = t;
  r.satellites = satellites;
  r.keyframe = false;
  const Keyframe& last = window_.back();
  const std::uint64_t i = last.index;
  if (last_kf_result_.status == EpochStatus::kFailed) {
    r.status = EpochStatus::kFailed;
    r.reason = "between keyframes: the last keyframe failed";
    return r;
  }
  const Vector6 bias = values().at<Vector6>(B(i));
  std::optional<factors::ImuPreintegration> preintegrated;
  try {
    preintegrated = imu_.preintegrate(i, last.t, values(), t);
  } catch (const std::invalid_argument& e) {
    r.status = EpochStatus::kFailed;
    r.reason = std::string("between keyframes: IMU does not cover the prediction: ") + e.what();
    return r;
  }
  const factors::ImuPreintegration& pim = *preintegrated;
  const Eigen::Vector3d p_i = values().at<Eigen::Vector3d>(P(i)), v_i = values().at<Eigen::Vector3d>(V(i));
  const Rot3 R_i = values().at<Rot3>(Q(i));
  Eigen::Vector3d p_j, v_j;
  Rot3 R_j;
  pim.predict(p_i, R_i, v_i, bias, &p_j, &R_j, &v_j);
  const double psi = values().at<Vector1>(Y(0))(0);
  const Eigen::Matrix3d M = R_out_ * rz(psi);
  r.has_position = true;
  r.position_ecef = anchor_->toEcef(p_j, psi);
  r.position_enu = ecefToEnu(origin_) * (r.position_ecef - origin_);
  r.velocity_enu = M * v_j;
  r.has_attitude = true;
  r.R_enu_body = M * R_j.matrix();
  if (last_kf_cov_valid_) {
    // p_j = p_i + v_i Δt + ½ g Δt² + R_i Δα(b): ∂/∂p_i = I, ∂/∂θ_i = −R_i [Δα]×, ∂/∂v_i = Δt I,
    // ∂/∂ψ through the ENU rotation, ∂/∂b = R_i ∂Δα/∂b (the bias estimate's uncertainty);
    // plus the pre-integration noise of Δα, R_i Σ_α R_iᵀ.
    const double dt = pim.deltaT();
    Eigen::Matrix<double, 3, 16> J = Eigen::Matrix<double, 3, 16>::Zero();
    J.block<3, 3>(0, 0) = M;
    J.block<3, 3>(0, 3) = -M * R_i.matrix() * skew(pim.deltaAlpha());
    J.block<3, 3>(0, 6) = M * dt;
    J.col(9) = M * Eigen::Vector3d(-p_j.y(), p_j.x(), 0.0);
    const Eigen::Matrix3d Ra = M * R_i.matrix();
    J.block<3, 3>(0, 10) = Ra * pim.dAlphaDba();
    J.block<3, 3>(0, 13) = Ra * pim.dAlphaDbg();
    r.covariance_enu = J * last_kf_cov_ * J.transpose() + Ra * pim.covariance().block<3, 3>(0, 0) * Ra.transpose();
  }
  r.status = last_kf_result_.status;
  r.reason = last_kf_result_.status == EpochStatus::kOk ? "ok (between keyframes: IMU prediction)"
                                                        : last_kf_result_.reason + " (between keyframes)";
  r.factors = last_kf_result_.factors;
  r.integrity.reason = "between keyframes: not evaluated";
  r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void Estimator::reportState(std::uint64_t k, EpochResult& r, const Marginals* marginals) {
  const Eigen::Vector3d p_w = values().at<Eigen::Vector3d>(P(k));
  const double psi = values().at<Vector1>(Y(0))(0);
  r.has_position = true;
  r.position_ecef = anchor_->toEcef(p_w, psi);
  r.position_enu = ecefToEnu(origin_) * (r.position_ecef - origin_);
  r.velocity_enu = R_out_ * rz(psi) * values().at<Eigen::Vector3d>(V(k));
  r.has_attitude = true;
  r.R_enu_body = R_out_ * rz(psi) * values().at<Rot3>(Q(k)).matrix();
  if (marginals) {
    const Eigen::MatrixXd G = positionMap(marginals->system(), k);
    const int op = marginals->system().blockOffset(marginals->system().blockIndex(P(k)));
    const int oy = marginals->system().blockOffset(marginals->system().blockIndex(Y(0)));
    const Eigen::MatrixXd S = marginals->jointMarginalCovariance({P(k), Q(k), V(k), Y(0), B(k)});
    Eigen::Matrix<double, 3, 16> J = Eigen::Matrix<double, 3, 16>::Zero();
    J.leftCols<3>() = G.block(0, op, 3, 3);
    J.col(9) = G.col(oy);
    r.covariance_enu = J * S * J.transpose();
    last_kf_cov_ = S;
    last_kf_cov_valid_ = true;
  }
}

Eigen::MatrixXd Estimator::positionMap(const SparseLinearSystem& system, std::uint64_t k) const {
  // ENU position of keyframe k: R_out R_z(ψ) p_w (anchor_->toEcef); d/dp = R_out R_z(ψ),
  // d/dψ = R_out R_z(ψ) [−p_y, p_x, 0]ᵀ.
  const Eigen::Vector3d p_w = values().at<Eigen::Vector3d>(P(k));
  const Eigen::Matrix3d M = R_out_ * rz(values().at<Vector1>(Y(0))(0));
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(3, system.dimension());
  G.block(0, system.blockOffset(system.blockIndex(P(k))), 3, 3) = M;
  G.col(system.blockOffset(system.blockIndex(Y(0)))) = M * Eigen::Vector3d(-p_w.y(), p_w.x(), 0.0);
  return G;
}

OptimizerParams Estimator::optimizerParams() const {
  OptimizerParams params;
  params.method = OptimizerParams::Method::kLevenbergMarquardt;
  params.max_iterations = opt_.max_iterations;
  params.time_budget_s = opt_.time_budget_s;
  params.relative_cost_tolerance = opt_.relative_cost_tolerance;
  // The window's problem is nearly linear from the warm start (ρ ≈ 1): begin as Gauss-Newton.
  // With Marquardt's λ = 1e-4 · diag(H) the directions where position, clocks and the
  // atmosphere states are almost collinear converged linearly (5-12 iterations, 0.1 s budget).
  params.initial_lambda = 1e-9;
  // While λ stays that small the steps are undamped Gauss-Newton ones: the first reuses the rank
  // check's factorization, and a solve that stops on the model's decrease leaves the undamped
  // factorization at the solution for the covariance (two numeric factorizations a keyframe).
  params.undamped_lambda = 1e-6;
  // The newest keyframe's P Q V B and the yaw eliminated last: their joint covariance
  // (reportState) is then the tail of the Takahashi recursion instead of all of it.
  if (!window_.empty()) {
    const std::uint64_t k = window_.back().index;
    for (Key key : {P(k), Q(k), V(k), Y(0), B(k)}) params.ordering.groups[key] = 1;
  }
  return params;
}

FactorCounts Estimator::countFactors() const {
  FactorCounts c;
  // By exact type (the estimator creates these classes, none of them derived further): one
  // typeid a factor instead of a chain of up to nine dynamic_casts (3 % of a keyframe).
  for (const auto& f : graph().slots()) {
    if (!f) continue;
    const Factor* p = f.get();
    const std::type_info& t = typeid(*p);
    if (t == typeid(factors::ImuFactor)) ++c.imu;
    else if (t == typeid(factors::PseudorangeFactor) || t == typeid(factors::CorrelatedPseudorangeFactor) ||
             t == typeid(factors::ImuPropagatedPseudorangeFactor))
      ++c.pseudorange;
    else if (t == typeid(factors::GaussMarkovFactor) || t == typeid(factors::StationaryPriorFactor)) ++c.gnss_error;
    else if (t == typeid(factors::DopplerFactor) || t == typeid(factors::ImuPropagatedDopplerFactor)) ++c.doppler;
    else if (t == typeid(factors::ClockBiasFactor) || t == typeid(factors::ClockDriftFactor)) ++c.clock;
    else if (t == typeid(LinearPriorFactor)) ++c.marginal;
    else if (t == typeid(factors::ExcludedFactor)) ++c.excluded;
    else if (p->block() == SensorBlock::kVision) ++c.vision;
    else ++c.prior;
  }
  return c;
}

EpochResult Estimator::solveAndReport(double t, int satellites, std::chrono::steady_clock::time_point t0) {
  EpochResult r;
  r.t_s = t;
  r.satellites = satellites;
  const std::uint64_t k = window_.back().index;
  // The newest keyframe's states last in the elimination (optimizerParams).
  smoother_.setOptimizerParams(optimizerParams());
  try {
    const OptimizerResult res = optimizeWindow();
    r.iterations = res.iterations;
    if (!opt_.integrity.enabled) {
      // Covariance from the smoother's last system, linearized at the solution: one build and
      // one symbolic analysis a keyframe instead of two.
      std::optional<Marginals> marginals;
      if (opt_.compute_covariance) marginals.emplace(smoother_.marginals());
      reportState(k, r, marginals ? &*marginals : nullptr);
    }  // else the integrity step reports the state from its own Marginals
    r.keyframe = true;
    if (res.termination == OptimizerResult::Termination::kDiverged ||
        res.termination == OptimizerResult::Termination::kLambdaTooLarge) {
      r.status = EpochStatus::kFailed;
      r.reason = "optimizer: " + toString(res.termination);
    } else if (satellites < opt_.min_satellites) {
      r.status = EpochStatus::kDegraded;
      r.reason = "few satellites (" + std::to_string(satellites) + ")";
    } else if (res.termination == OptimizerResult::Termination::kTimeBudget) {
      r.status = EpochStatus::kDegraded;
      r.reason = "time budget reached";
    } else {
      r.status = EpochStatus::kOk;
      r.reason = "ok";
    }
    if (opt_.integrity.enabled) {
      if (r.status == EpochStatus::kFailed) {
        r.integrity.reason = "estimate failed";
      } else {
        evaluateIntegrity(k, r);
      }
    }
    if (yaw_held_ && r.status != EpochStatus::kFailed) {
      // The bound stays (InputGuard::finishEpoch): the covariance carries ψ's σ.
      std::string held = kYawHeldReason;
      if (last_kf_cov_valid_)
        held += " (sigma " + std::to_string(std::lround(std::sqrt(last_kf_cov_(9, 9)) * 180.0 / M_PI)) + " deg)";
      r.reason = r.status == EpochStatus::kOk ? held : held + "; " + r.reason;
      r.status = EpochStatus::kDegraded;
    }
  } catch (const std::exception& e) {
    r.status = EpochStatus::kFailed;
    r.reason = std::string("solve: ") + e.what();
  }
  r.factors = countFactors();
  r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  last_kf_result_ = r;
  return r;
}

}  // namespace imgiv::estimator
