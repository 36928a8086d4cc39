#include "reference_window.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>

#include "imgiv/core/key.h"
#include "imgiv/factors/clock_factors.h"
#include "imgiv/factors/imu_factor.h"
#include "imgiv/factors/inverse_depth_factor.h"
#include "imgiv/factors/prior_factor.h"
#include "imgiv/factors/pseudorange_factor.h"
#include "imgiv/core/geodesy.h"
#include "imgiv/sim/simulator.h"
#include "imgiv/vision/camera_model.h"

namespace imgiv::bench {

using namespace imgiv::symbol_shorthand;
using factors::Vector1;
using factors::Vector4;
using factors::Vector6;
using Vector3 = Eigen::Vector3d;

namespace {

constexpr double kSpeedOfLight = 299792458.0;

// One simulation per tracker budget, long enough for 40 keyframes.
const sim::SimulationResult& simulation(int max_tracked_features, double duration_s) {
  static std::map<int, std::unique_ptr<sim::SimulationResult>> cache;
  auto& slot = cache[max_tracked_features];
  if (!slot || slot->options.duration_s + 1e-9 < duration_s) {
    sim::SimulationOptions opt;
    opt.duration_s = std::max(duration_s, 45.0);
    opt.seed = 1;
    opt.tracker.max_features = max_tracked_features;
    if (max_tracked_features > 150)
      opt.tracker.min_distance_px = 25.0 * std::sqrt(150.0 / max_tracked_features);
    slot = std::make_unique<sim::SimulationResult>(sim::runSimulation(opt));
  }
  return *slot;
}

std::int64_t toNs(const sim::SimulationResult& r, double t_s) {
  return r.t0_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
}

}  // namespace

int ReferenceWindow::unknowns() const {
  int n = 0;
  for (Key k : graph.keys()) n += initial.dim(k);
  return n;
}

std::string ReferenceWindow::describe() const {
  std::ostringstream s;
  s << spec.keyframes << " keyframes, " << landmarks.size() << " inverse depths";
  if (synthetic_features > 0) s << " (" << synthetic_features << " synthetic)";
  s << " in " << vision_factors << " observations (" << oldest_landmarks.size() << " anchored in the oldest keyframe), "
    << pseudorange_factors << " pseudoranges";
  if (synthetic_satellite_rows > 0) s << " (" << synthetic_satellite_rows << " of rotated copies)";
  if (correlated_factors > 0)
    s << " (" << correlated_factors << " with " << error_state_unknowns << " multipath/atmosphere states, "
      << error_state_factors << " Gauss-Markov links and stationary priors)";
  if (doppler_factors > 0) s << ", " << doppler_factors << " Dopplers";
  if (anchor_factors > 0) s << ", " << anchor_factors << " landmark anchor factors";
  if (marginal_prior_factors > 0) s << ", " << marginal_prior_factors << " marginalization prior";
  s << ", " << imu_factors << " IMU, " << clock_factors << " clock, " << prior_factors << " prior factors: "
    << unknowns() << " unknowns, " << rows() << " rows";
  return s.str();
}

void perturbKeyframeStates(const std::vector<std::uint64_t>& keyframes, const Values& from, std::mt19937_64& rng,
                           std::normal_distribution<double>& normal, Values& to) {
  auto randn3 = [&](double s) { return Vector3(s * normal(rng), s * normal(rng), s * normal(rng)); };
  // A common offset of the window plus small per-keyframe errors: the errors an estimator's
  // prediction leaves, large enough for Gauss-Newton to need several iterations.
  const Vector3 dp_common = randn3(0.3);
  const double dc_common = 3.0 * normal(rng);
  for (const std::uint64_t k : keyframes) {
    to.update(P(k), Vector3(from.at<Vector3>(P(k)) + dp_common + randn3(0.03)));
    const Vector3 dq = randn3(0.003);
    to.update(Q(k), from.at<Rot3>(Q(k)).retract(dq));
    to.update(V(k), Vector3(from.at<Vector3>(V(k)) + randn3(0.02)));
    Vector6 db;
    db << randn3(0.005), randn3(0.0005);
    to.update(B(k), Vector6(from.at<Vector6>(B(k)) + db));
    Vector4 dc = Vector4::Constant(dc_common);
    for (int s = 0; s < 4; ++s) dc[s] += 0.1 * normal(rng);
    to.update(C(k), Vector4(from.at<Vector4>(C(k)) + dc));
    to.update(D(k), Vector1(from.at<Vector1>(D(k))[0] + 0.05 * normal(rng)));
  }
  to.update(Y(0), Vector1(from.at<Vector1>(Y(0))[0] + 0.005 * normal(rng)));
}

ReferenceWindow buildReferenceWindow(const WindowSpec& spec) {
  if (spec.keyframes < 2) throw std::runtime_error("buildReferenceWindow: at least 2 keyframes");
  if (spec.doppler)
    throw std::runtime_error("buildReferenceWindow: Doppler needs satellite velocities, which the simulator's "
                             "per-observation truth does not hold");
  const double t_end = spec.t_start_s + (spec.keyframes - 1) * spec.dt_keyframe_s;
  const sim::SimulationResult& r = simulation(spec.max_tracked_features, t_end + 2.0);
  ReferenceWindow w;
  w.spec = spec;
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> normal(0.0, 1.0);

  const vision::CameraModel& cam = *r.rig.camera;
  const Eigen::Matrix3d R_bc = cam.R_imu_cam();
  const Vector3 t_bc = cam.t_imu_cam();
  const int K = spec.keyframes;
  std::vector<double> t_kf(K);
  std::vector<std::int64_t> t_kf_ns(K);
  for (int k = 0; k < K; ++k) {
    t_kf[k] = spec.t_start_s + k * spec.dt_keyframe_s;
    t_kf_ns[k] = toNs(r, t_kf[k]);
  }

  // --- truth states ---
  std::vector<sim::TrajectoryState> states(K);
  for (int k = 0; k < K; ++k) {
    const sim::TrajectoryState st = r.trajectory->evaluate(t_kf[k]);
    states[k] = st;
    auto it = std::lower_bound(r.imu.truth.begin(), r.imu.truth.end(), t_kf_ns[k],
                               [](const sim::ImuTruthSample& s, std::int64_t t) { return s.t_ns < t; });
    if (it == r.imu.truth.end()) throw std::runtime_error("buildReferenceWindow: keyframe past the IMU data");
    Vector6 b;
    b << it->b_a, it->b_g;
    w.truth.insert(P(k), st.p_w);
    w.truth.insert(Q(k), Rot3(Eigen::Matrix3d(st.R_wb)));
    w.truth.insert(V(k), st.v_w);
    w.truth.insert(B(k), b);
    w.kinds[P(k)] = w.kinds[V(k)] = VariableKind::kVector3;
    w.kinds[Q(k)] = VariableKind::kRot3;
    w.kinds[B(k)] = VariableKind::kVector6;
    w.kinds[C(k)] = VariableKind::kVector4;
    w.kinds[D(k)] = VariableKind::kVector1;
  }
  // Receiver clocks at the keyframe epochs (GNSS at 10 Hz, tags on the keyframe times).
  std::vector<const sim::GnssEpochSim*> epochs(K, nullptr);
  for (const auto& e : r.gnss.epochs)
    for (int k = 0; k < K; ++k)
      if (std::abs(e.t_s - t_kf[k]) < 1e-6) epochs[k] = &e;
  for (int k = 0; k < K; ++k) {
    if (!epochs[k]) throw std::runtime_error("buildReferenceWindow: no GNSS epoch at keyframe " + std::to_string(k));
    Vector4 c;
    for (int s = 0; s < 4; ++s) c[s] = kSpeedOfLight * (epochs[k]->clock_bias_s + r.gnss.isb_s[s]);
    w.truth.insert(C(k), c);
    w.truth.insert(D(k), Vector1(kSpeedOfLight * epochs[k]->clock_drift_sps));
  }
  w.truth.insert(Y(0), Vector1(0.0));
  w.kinds[Y(0)] = VariableKind::kVector1;

  // --- initial values: the truth perturbed ---
  std::vector<std::uint64_t> keyframes(K);
  for (int k = 0; k < K; ++k) keyframes[k] = static_cast<std::uint64_t>(k);
  w.initial = w.truth;
  perturbKeyframeStates(keyframes, w.truth, rng, normal, w.initial);

  // --- priors on the first keyframe and the yaw offset ---
  w.graph.emplace<factors::PriorFactor<Vector3>>(P(0), w.truth.at<Vector3>(P(0)), NoiseModel::Isotropic(3, 1.0));
  w.graph.emplace<factors::PriorFactor<Rot3>>(Q(0), w.truth.at<Rot3>(Q(0)), NoiseModel::Isotropic(3, 0.05));
  w.graph.emplace<factors::PriorFactor<Vector3>>(V(0), w.truth.at<Vector3>(V(0)), NoiseModel::Isotropic(3, 0.1));
  {
    Eigen::VectorXd s(6);
    s << 0.05, 0.05, 0.05, 0.005, 0.005, 0.005;
    w.graph.emplace<factors::PriorFactor<Vector6>>(B(0), w.truth.at<Vector6>(B(0)), NoiseModel::Diagonal(s));
  }
  w.graph.emplace<factors::PriorFactor<Vector4>>(C(0), w.truth.at<Vector4>(C(0)), NoiseModel::Isotropic(4, 10.0));
  w.graph.emplace<factors::PriorFactor<Vector1>>(D(0), w.truth.at<Vector1>(D(0)), NoiseModel::Isotropic(1, 1.0));
  w.graph.emplace<factors::PriorFactor<Vector1>>(Y(0), Vector1(0.0), NoiseModel::Isotropic(1, 0.1));
  w.prior_factors = 7;

  // --- IMU ---
  auto params = std::make_shared<factors::ImuParams>(factors::ImuParams::withGravity(r.gravity_mps2));
  params->accel_noise_density = r.rig.imu_noise_config.accelerometer_noise_density;
  params->gyro_noise_density = r.rig.imu_noise_config.gyroscope_noise_density;
  params->accel_random_walk = r.rig.imu_noise_config.accelerometer_random_walk;
  params->gyro_random_walk = r.rig.imu_noise_config.gyroscope_random_walk;
  std::vector<factors::ImuSample> stream;
  stream.reserve(r.imu.samples.size());
  for (const auto& s : r.imu.samples)
    stream.push_back({static_cast<double>(s.t_ns - r.t0_ns) * 1e-9, s.accel, s.gyro});
  for (int k = 0; k + 1 < K; ++k) {
    factors::ImuPreintegration pim(params, w.initial.at<Vector6>(B(k)));
    pim.addSamplesBetween(stream, t_kf[k], t_kf[k + 1]);
    w.graph.emplace<factors::ImuFactor>(P(k), Q(k), V(k), B(k), P(k + 1), Q(k + 1), V(k + 1), B(k + 1),
                                        std::move(pim), k);
    ++w.imu_factors;
  }

  // --- clocks (the simulator's two-state model, in metres) ---
  const sim::GnssNoiseModel gnoise = r.options.gnss_noise.value_or(sim::GnssNoiseModel{});
  const double q_b = gnoise.clock_q_bias * kSpeedOfLight * kSpeedOfLight;
  const double q_d = gnoise.clock_q_drift * kSpeedOfLight * kSpeedOfLight;
  for (int k = 0; k + 1 < K; ++k) {
    const double dt = t_kf[k + 1] - t_kf[k];
    w.graph.emplace<factors::ClockBiasFactor>(C(k), C(k + 1), D(k), dt,
                                              factors::ClockBiasFactor::noiseFromDensities(q_b, q_d, dt), k);
    w.graph.emplace<factors::ClockDriftFactor>(D(k), D(k + 1), factors::ClockDriftFactor::noiseFromDensity(q_d, dt), k);
    w.clock_factors += 2;
  }

  // --- GNSS ---
  const factors::EcefAnchor anchor(geodesy::geodeticToEcef(r.origin));
  const Vector3 up_e = anchor.rotationEnuToEcef().col(2);
  double sum_sq = 0;
  int n_real = 0;
  for (int k = 0; k < K; ++k) {
    const sim::GnssEpochSim& e = *epochs[k];
    std::vector<int> order;
    for (int i = 0; i < static_cast<int>(e.epoch.satellites.size()); ++i)
      if (static_cast<int>(e.epoch.satellites[i].sat.system) < 4) order.push_back(i);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return e.truth[a].elevation_rad > e.truth[b].elevation_rad; });
    if (order.empty()) throw std::runtime_error("buildReferenceWindow: no satellite at keyframe " + std::to_string(k));
    const auto keys = factors::GnssStateKeys::single(P(k), C(k), Y(0));
    for (int j = 0; j < spec.satellites; ++j) {
      const int copy = j / static_cast<int>(order.size());
      const int i = order[j % order.size()];
      const auto& so = e.epoch.satellites[i];
      const sim::GnssObservationTruth& tr = e.truth[i];
      factors::SatelliteMeasurement m;
      m.sat_id = so.sat.toIndex() + 100000 * copy;
      m.system = static_cast<int>(so.sat.system);
      m.t_gps_s = t_kf[k];
      m.sat_pos_ecef_m = tr.sat_position_ecef;
      m.sat_clock_bias_m = tr.satellite_clock_m;
      m.tgd_m = tr.group_delay_m;
      m.iono_m = tr.iono_model_m;
      m.tropo_m = tr.tropo_model_m;
      const double sin_el = std::max(std::sin(tr.elevation_rad), 0.1);
      // White noise, multipath and the ionosphere's residual (a share of the modelled delay).
      const double iono_residual = gnoise.iono_relative_residual * tr.iono_model_m;
      m.sigma_pseudorange_m = std::sqrt(gnoise.code_sigma_a_m * gnoise.code_sigma_a_m +
                                        (gnoise.code_sigma_b_m * gnoise.code_sigma_b_m +
                                         gnoise.multipath_sigma_m * gnoise.multipath_sigma_m) /
                                            (sin_el * sin_el) +
                                        iono_residual * iono_residual);
      if (copy == 0) {
        const auto* v = so.find(std::string("C") + sim::gnssSignalCode(so.sat.system));
        if (!v) throw std::runtime_error("buildReferenceWindow: satellite without a pseudorange");
        m.pseudorange_m = v->value;
        auto f = std::make_shared<factors::PseudorangeFactor>(keys, m, anchor);
        const Eigen::VectorXd ew = f->whitenedError(w.truth);
        sum_sq += ew[0] * ew[0] * m.sigma_pseudorange_m * m.sigma_pseudorange_m;
        ++n_real;
        w.graph.add(f);
      } else {
        // A rotated copy: the satellite turned about the local vertical through the antenna.
        const Vector3 p_rx = e.antenna_ecef;
        const Eigen::Matrix3d R = Eigen::AngleAxisd(0.6 * copy + 0.37 * (j % 7), up_e).toRotationMatrix();
        m.sat_pos_ecef_m = p_rx + R * (tr.sat_position_ecef - p_rx);
        m.pseudorange_m = 0.0;
        const double h = factors::PseudorangeFactor(keys, m, anchor).whitenedError(w.truth)[0] * m.sigma_pseudorange_m;
        m.pseudorange_m = h + m.sigma_pseudorange_m * normal(rng);
        w.graph.emplace<factors::PseudorangeFactor>(keys, m, anchor);
        ++w.synthetic_satellite_rows;
      }
      ++w.pseudorange_factors;
    }
  }
  w.truth_pseudorange_rms_m = n_real > 0 ? std::sqrt(sum_sq / n_real) : 0.0;

  // --- vision ---
  std::map<std::int64_t, int> frame_of;
  for (int k = 0; k < K; ++k) frame_of[t_kf_ns[k]] = k;
  struct Sighting {
    int k;
    Eigen::Vector2d xy;
  };
  std::map<std::int64_t, std::vector<Sighting>> tracks;
  std::map<std::int64_t, int> landmark_of;
  std::map<std::int64_t, Vector3> synthetic_points;
  for (const auto& o : r.features) {
    auto it = frame_of.find(o.t_ns);
    if (it == frame_of.end()) continue;
    Eigen::Vector2d xy;
    if (!cam.liftToUnitPlane(o.uv, &xy)) continue;
    tracks[o.feature_id].push_back({it->second, xy});
    landmark_of[o.feature_id] = o.landmark_id;
  }
  // The anchor camera's depth of a feature's landmark (the truth of 1/λ).
  auto anchorDepth = [&](std::int64_t id) {
    const sim::TrajectoryState& st = states[tracks[id].front().k];
    const Eigen::Matrix3d R_wc = st.R_wb * R_bc;
    const Vector3 p_wc = st.p_w + st.R_wb * t_bc;
    return (R_wc.transpose() * (r.scene.landmarks().at(landmark_of[id]).p_w - p_wc)).z();
  };
  // Features of landmarks farther than max_depth_m have too little parallax in a few seconds
  // for undamped Gauss-Newton (their λ can step through zero); an estimator would hold them
  // back too.
  std::vector<std::int64_t> three;
  for (const auto& [id, s] : tracks) {
    const double z = anchorDepth(id);
    if (!(z > 0.5 && z < spec.max_depth_m)) continue;
    if (s.size() >= 3) three.push_back(id);
  }
  // Longest tracks first (ties in random order), as a window keeps its best-tracked features.
  std::shuffle(three.begin(), three.end(), rng);
  std::stable_sort(three.begin(), three.end(),
                   [&](std::int64_t a, std::int64_t b) { return tracks[a].size() > tracks[b].size(); });
  std::vector<std::int64_t> chosen(three.begin(), three.begin() + std::min<std::size_t>(three.size(), spec.features));
  std::sort(chosen.begin(), chosen.end());
  // Too few simulated tracks (a large feature count): synthetic features fill the rest, on
  // points placed in front of a random anchor keyframe (bearing within the field of view,
  // depth 4–30 m) and seen, with the simulator's pixel noise on the unit plane, in the next
  // 2–7 keyframes where they project in front of the camera and inside the field of view
  // (at least 3 sightings and 3° of parallax: with less, undamped Gauss-Newton can step an
  // inverse depth through zero).
  const int synthetic = spec.features - static_cast<int>(chosen.size());
  const std::int64_t kSyntheticId = std::int64_t{1} << 40;
  for (int i = 0; i < synthetic; ++i) {
    const double sigma_unit = (cam.sigmaPx() > 0 ? cam.sigmaPx() : 1.0) / cam.parameters().at(0);
    std::uniform_int_distribution<int> anchor_kf(0, K - 3);
    std::uniform_real_distribution<double> bearing(-0.5, 0.5), depth(4.0, 30.0);
    std::uniform_int_distribution<int> length(2, 7);
    for (int attempt = 0; attempt < 100; ++attempt) {
      const int a = anchor_kf(rng);
      const sim::TrajectoryState& st = states[a];
      const Eigen::Matrix3d R_wc = st.R_wb * R_bc;
      const Vector3 p_wc = st.p_w + st.R_wb * t_bc;
      const Vector3 p_c(bearing(rng), bearing(rng), 1.0);
      const Vector3 p_w = p_wc + R_wc * (p_c * depth(rng));
      std::vector<Sighting> seen;
      const int last = std::min(K - 1, a + length(rng));
      for (int k = a; k <= last; ++k) {
        const Eigen::Matrix3d R_wck = states[k].R_wb * R_bc;
        const Vector3 q = R_wck.transpose() * (p_w - (states[k].p_w + states[k].R_wb * t_bc));
        if (q.z() < 0.5 || std::abs(q.x() / q.z()) > 0.7 || std::abs(q.y() / q.z()) > 0.5) break;
        seen.push_back({k, Eigen::Vector2d(q.x() / q.z() + sigma_unit * normal(rng),
                                           q.y() / q.z() + sigma_unit * normal(rng))});
      }
      if (seen.size() < 3) continue;
      // At least 3° of parallax between the first and the last sighting.
      const int k_last = seen.back().k;
      const Vector3 ray_a = p_w - p_wc, ray_b = p_w - (states[k_last].p_w + states[k_last].R_wb * t_bc);
      if (ray_a.normalized().dot(ray_b.normalized()) > std::cos(3.0 * M_PI / 180.0)) continue;
      const std::int64_t id = kSyntheticId + i;
      tracks[id] = seen;
      synthetic_points[id] = p_w;
      chosen.push_back(id);
      break;
    }
  }
  if (chosen.size() < static_cast<std::size_t>(spec.features))
    throw std::runtime_error("buildReferenceWindow: only " + std::to_string(chosen.size()) + " features, " +
                             std::to_string(spec.features) + " asked for");
  w.synthetic_features = synthetic;
  factors::InverseDepthFactor::Options vopt;
  const std::vector<double> intr = cam.parameters();
  vopt.fx = intr.at(0);
  vopt.fy = intr.at(1);
  // The factor's 2 rows also carry the anchor's pixel noise (ū_i is a measurement), and
  // undistortion magnifies the noise (×1.28 RMS on the unit plane for the EuRoC camera):
  // σ_px · √2 · 1.28 ≈ 1.8 σ_px makes the vision χ² match its degrees of freedom.
  vopt.sigma_px = 1.8 * (cam.sigmaPx() > 0 ? cam.sigmaPx() : 1.0);
  const Pose3 T_bc(Rot3(R_bc), t_bc);
  w.T_bc = T_bc;
  for (std::size_t l = 0; l < chosen.size(); ++l) {
    const auto& s = tracks[chosen[l]];
    const int a = s.front().k;
    const Key lk = L(l);
    const sim::TrajectoryState& st = states[a];
    const Eigen::Matrix3d R_wc = st.R_wb * R_bc;
    const Vector3 p_wc = st.p_w + st.R_wb * t_bc;
    const auto synthetic_point = synthetic_points.find(chosen[l]);
    const Vector3 p_l = synthetic_point != synthetic_points.end() ? synthetic_point->second
                                                                  : r.scene.landmarks().at(landmark_of[chosen[l]]).p_w;
    const Vector3 p_c = R_wc.transpose() * (p_l - p_wc);
    const double lambda = 1.0 / p_c.z();
    w.truth.insert(lk, Vector1(lambda));
    w.initial.insert(lk, Vector1(lambda * std::exp(0.05 * normal(rng))));
    w.kinds[lk] = VariableKind::kVector1;
    w.landmarks.push_back(lk);
    w.ordering.groups[lk] = 0;
    if (a == 0) w.oldest_landmarks.push_back(lk);
    for (std::size_t j = 1; j < s.size(); ++j) {
      w.graph.emplace<factors::InverseDepthFactor>(P(a), Q(a), P(s[j].k), Q(s[j].k), lk, s.front().xy, s[j].xy, T_bc,
                                                   vopt, chosen[l]);
      ++w.vision_factors;
    }
  }

  for (int k = 0; k < K; ++k)
    for (Key key : {P(k), Q(k), V(k), B(k), C(k), D(k)}) {
      w.ordering.groups[key] = (k == K - 1) ? 2 : 1;
      if (k == K - 1) w.newest.push_back(key);
      if (k == 0) w.oldest.push_back(key);
    }
  w.ordering.groups[Y(0)] = 1;
  w.newest_position = P(K - 1);
  return w;
}

}  // namespace imgiv::bench
