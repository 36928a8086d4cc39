#include "imgiv/core/chi_square.h"
#include "imgiv/gnss/spp.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include "imgiv/gnss/ionosphere.h"
#include "imgiv/gnss/line_of_sight.h"
#include "imgiv/gnss/position_clock_step.h"
#include "imgiv/gnss/pseudorange_corrections.h"
#include "imgiv/gnss/signal.h"
#include "imgiv/gnss/troposphere.h"

namespace imgiv::gnss {

double uraVariance(GnssSystem system, double ura_m) {
  if (system == GnssSystem::kGlonass) return 25.0;
  if (system == GnssSystem::kGalileo) {
    if (ura_m < 0.0 || ura_m > 6.0) return 500.0 * 500.0;  // NAPA / no accuracy prediction
    return ura_m * ura_m;
  }
  // IS-GPS-200 20.3.3.3.1.3 URA index: the upper bound of the interval holding the value.
  static constexpr double kUra[] = {2.4, 3.4, 4.85, 6.85, 9.65, 13.65, 24.0, 48.0,
                                    96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};
  for (double u : kUra)
    if (u >= ura_m) return u * u;
  return 6144.0 * 6144.0;
}

namespace {
constexpr double kMinElevationForError = 5.0 * std::numbers::pi / 180.0;
constexpr double kMaxEphemerisVariance = 300.0 * 300.0;

int clockGroup(GnssSystem s) {
  return s == GnssSystem::kQzss ? static_cast<int>(GnssSystem::kGps) : static_cast<int>(s);
}
}  // namespace

struct SppSolver::Measurement {
  SatelliteId sat;
  std::string code;
  double pseudorange = 0;  // TGD removed
  double cn0 = 0;
  std::optional<double> doppler_hz;
  double frequency_hz = 0;
  SatelliteState state;
  double ura_var = 0;
  int group = 0;
  // Per iteration:
  double elevation = 0, azimuth = 0, variance = 0, residual = 0;
  Eigen::Vector3d los = Eigen::Vector3d::Zero();
  bool active = false;    // passed masks in the last linearization
  bool excluded = false;  // by RAIM
  double normalized = 0;
};

SppSolver::SppSolver(const NavigationData& nav, const ObservationHeader& header, SppOptions options)
    : nav_(nav), header_(header), options_(std::move(options)) {
  for (const auto& [system, types] : header_.obs_types) {
    if (!options_.systems.count(system)) continue;
    const std::string code = primaryPseudorangeCode(system, types);
    if (!code.empty()) codes_[system] = code;
  }
}

double SppSolver::lambdaFor(int dof) {
  auto it = lambda_cache_.find(dof);
  if (it != lambda_cache_.end()) return it->second;
  const double l = missedDetectionNonCentrality(chiSquareThreshold(options_.raim.p_fa, dof), dof,
                                                options_.raim.p_md);
  lambda_cache_[dof] = l;
  return l;
}

// Linearizes all non-excluded measurements at x, fills residuals, variances, masks.
// Gauss-Newton until |dx| < 1e-4 m. Returns false when too few satellites or divergence.
bool SppSolver::estimate(std::vector<Measurement>& meas, const GnssTime& t, Eigen::VectorXd& x,
                         std::map<int, int>& cols, std::string& status) const {
  const KlobucharCoefficients gps_iono = nav_.gps_klobuchar.value_or(KlobucharCoefficients{});
  for (int iter = 0; iter < options_.max_iterations; ++iter) {
    const Eigen::Vector3d p = x.head<3>();
    const geodesy::Geodetic g = geodesy::ecefToGeodetic(p);
    // Linearize.
    cols.clear();
    int n = 0;
    for (auto& m : meas) {
      m.active = false;
      if (m.excluded) continue;
      const double r = geometricRange(m.state.position_m, p, &m.los);
      const ElevationAzimuth azel = elevationAzimuth(p, m.state.position_m);
      m.elevation = azel.elevation;
      m.azimuth = azel.azimuth;
      if (azel.elevation < options_.elevation_mask_rad) continue;
      const KlobucharCoefficients* klobuchar = nullptr;
      if (options_.ionosphere)
        klobuchar = (options_.beidou_klobuchar && m.sat.system == GnssSystem::kBeidou && nav_.beidou_klobuchar)
                        ? &*nav_.beidou_klobuchar : &gps_iono;
      const AtmosphericDelays atm = atmosphericDelays(klobuchar, options_.troposphere, t, g, azel, m.frequency_hz);
      const double dion = atm.ionosphere_m, dtrp = atm.troposphere_m;
      const double s = kFrequencyL1 / m.frequency_hz;
      // As RTKLIB: the Klobuchar variance scaled by (f1/f)^2; fixed variances without a model.
      const double vion = options_.ionosphere ? klobucharVariance(dion / (s * s)) * s * s : 25.0;
      const double vtrp = options_.troposphere ? saastamoinenVariance(azel.elevation) : 9.0;
      const double fact = m.sat.system == GnssSystem::kGlonass ? options_.glonass_factor : 1.0;
      const double el_err = std::max(azel.elevation, kMinElevationForError);
      const double var_rx = fact * fact * (options_.sigma_a_m * options_.sigma_a_m +
                                           options_.sigma_b_m * options_.sigma_b_m / std::sin(el_err));
      m.variance = var_rx + m.ura_var + 0.3 * 0.3 + vion + vtrp;
      m.residual = m.pseudorange - (r - geodesy::kSpeedOfLight * m.state.clock_bias_s + dion + dtrp);
      m.active = true;
      if (!cols.count(m.group)) cols[m.group] = 3 + static_cast<int>(cols.size());
      ++n;
    }
    const int nx = 3 + static_cast<int>(cols.size());
    if (n < nx) {
      status = "lack of satellites (" + std::to_string(n) + " for " + std::to_string(nx) + " unknowns)";
      return false;
    }
    // The clocks by group are kept in x beyond the position as x(3 + group); xc holds them
    // in this linearization's column layout.
    Eigen::VectorXd xc = Eigen::VectorXd::Zero(nx);
    for (const auto& [grp, col] : cols) xc(col) = x.size() > 3 + grp ? x(3 + grp) : 0.0;
    // Residuals against the clock estimate.
    std::vector<LinearizedPseudorange> rows;
    rows.reserve(n);
    for (auto& m : meas) {
      if (!m.active) continue;
      const double w = 1.0 / std::sqrt(m.variance);
      const int col = cols[m.group];
      rows.push_back({m.los, col, w, m.residual * w - xc(col) / std::sqrt(m.variance)});
      m.residual -= xc(col);
    }
    const Eigen::VectorXd dx = positionClockStep(rows, nx);
    x.head<3>() += dx.head<3>();
    for (const auto& [grp, col] : cols) x(3 + grp) = xc(col) + dx(col);
    if (dx.norm() < 1e-4) return true;
  }
  status = "iteration divergent";
  return false;
}

void SppSolver::estimateVelocity(const std::vector<Measurement>& meas, SppSolution& sol) const {
  // Doppler: -lambda D = e.(v_s - v_r) + sagnac rate + c dt_r_dot - c dt_s_dot (RTKLIB resdop).
  std::vector<const Measurement*> used;
  for (const auto& m : meas)
    if (m.active && !m.excluded && m.doppler_hz && m.frequency_hz > 0) used.push_back(&m);
  if (used.size() < 4) return;
  const Eigen::Vector3d rr = sol.position_ecef;
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  for (int iter = 0; iter < 10; ++iter) {
    Eigen::MatrixXd H(used.size(), 4);
    Eigen::VectorXd v(used.size());
    for (std::size_t i = 0; i < used.size(); ++i) {
      const Measurement& m = *used[i];
      const double lam = geodesy::kSpeedOfLight / m.frequency_hz;
      const Eigen::Vector3d& rs = m.state.position_m;
      const Eigen::Vector3d& vs = m.state.velocity_mps;
      const Eigen::Vector3d vr = x.head<3>();
      const Eigen::Vector3d e = m.los;
      const double rate = e.dot(vs - vr) + geodesy::kEarthRotationRate / geodesy::kSpeedOfLight *
                                              (vs.y() * rr.x() + rs.y() * vr.x() - vs.x() * rr.y() - rs.x() * vr.y());
      v(i) = -lam * *m.doppler_hz - (rate + x(3) - geodesy::kSpeedOfLight * m.state.clock_drift_sps);
      H.block<1, 3>(i, 0) = -e.transpose();
      H(i, 3) = 1.0;
    }
    const Eigen::Vector4d dx = H.colPivHouseholderQr().solve(v);
    x += dx;
    if (dx.norm() < 1e-6) break;
  }
  sol.velocity_ecef = x.head<3>();
  sol.clock_drift_mps = x(3);
  sol.velocity_valid = true;
}

SppSolution SppSolver::solve(const ObservationEpoch& epoch) {
  SppSolution sol;
  sol.time = epoch.time;
  // Measurements with satellite states at the transmission time.
  std::vector<Measurement> meas;
  for (const auto& so : epoch.satellites) {
    if (!options_.systems.count(so.sat.system)) continue;
    auto cit = codes_.find(so.sat.system);
    if (cit == codes_.end()) continue;
    const ObservationValue* pr = so.find(cit->second);
    if (pr == nullptr || pr->value <= 0.0) continue;
    Measurement m;
    m.sat = so.sat;
    m.code = cit->second;
    m.group = clockGroup(so.sat.system);
    std::string s_code = cit->second, d_code = cit->second;
    s_code[0] = 'S';
    d_code[0] = 'D';
    if (const ObservationValue* s = so.find(s_code)) m.cn0 = s->value;
    if (const ObservationValue* d = so.find(d_code)) m.doppler_hz = d->value;
    if (options_.cn0_mask_dbhz > 0.0 && m.cn0 > 0.0 && m.cn0 < options_.cn0_mask_dbhz) continue;
    const std::optional<SatelliteAtTransmission> sat =
        satelliteAtTransmission(nav_, header_, so.sat, m.code, epoch.time, pr->value);
    if (!sat) continue;
    m.frequency_hz = sat->frequency_hz;
    m.state = sat->state;
    m.pseudorange = pr->value - sat->group_delay_m;
    m.ura_var = uraVariance(so.sat.system, m.state.ura_m);
    if (m.ura_var > kMaxEphemerisVariance) continue;
    meas.push_back(std::move(m));
  }

  Eigen::VectorXd x = Eigen::VectorXd::Zero(3 + kNumGnssSystems);
  if (last_position_) x.head<3>() = *last_position_;
  std::map<int, int> cols;
  std::string status;
  bool ok = estimate(meas, epoch.time, x, cols, status);

  auto buildWhitened = [&](Eigen::MatrixXd& G, Eigen::VectorXd& vw, std::vector<Measurement*>& rows) {
    const geodesy::Geodetic g = geodesy::ecefToGeodetic(x.head<3>());
    const Eigen::Matrix3d R = geodesy::rotationEcefToEnu(g);
    rows.clear();
    for (auto& m : meas)
      if (m.active) rows.push_back(&m);
    const int nx = 3 + static_cast<int>(cols.size());
    G.setZero(rows.size(), nx);
    vw.resize(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double w = 1.0 / std::sqrt(rows[i]->variance);
      G.block<1, 3>(i, 0) = -(R * rows[i]->los).transpose() * w;  // columns: east, north, up
      G(i, cols[rows[i]->group]) = w;
      vw(i) = rows[i]->residual * w;
    }
  };

  Eigen::MatrixXd G;
  Eigen::VectorXd vw;
  std::vector<Measurement*> rows;
  int exclusions = 0;
  bool fault_remaining = false;
  while (ok) {
    buildWhitened(G, vw, rows);
    const int dof = static_cast<int>(G.rows() - G.cols());
    sol.dof = dof;
    sol.integrity_available = dof >= 1;
    if (dof < 1) break;
    // The residuals in rows were computed before the last (tiny) update; re-solve the linear
    // system for the post-fit residual vector r = v - G dx.
    const Eigen::VectorXd dx = G.colPivHouseholderQr().solve(vw);
    const Eigen::VectorXd rw = vw - G * dx;
    sol.test_statistic = rw.squaredNorm();
    sol.threshold = chiSquareThreshold(options_.raim.p_fa, dof);
    const SlopeResult slopes = computeSlopes(G);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      rows[i]->residual = rw(i) * std::sqrt(rows[i]->variance);
      rows[i]->normalized = slopes.s_diag(i) > 1e-10 ? rw(i) / std::sqrt(slopes.s_diag(i)) : 0.0;
    }
    if (sol.test_statistic <= sol.threshold) { fault_remaining = false; break; }
    fault_remaining = true;
    if (!options_.raim.enabled || dof < 2 || exclusions >= options_.raim.max_exclusions) break;
    // Exclude the largest normalized residual |r_i| / sqrt(S_ii) (whitened).
    int worst = -1;
    double worst_val = 0.0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (slopes.s_diag(i) <= 1e-10) continue;
      const double nr = std::fabs(rw(i)) / std::sqrt(slopes.s_diag(i));
      if (nr > worst_val) { worst_val = nr; worst = static_cast<int>(i); }
    }
    if (worst < 0) break;
    rows[worst]->excluded = true;
    sol.excluded.push_back(rows[worst]->sat);
    ++exclusions;
    ok = estimate(meas, epoch.time, x, cols, status);
  }

  sol.position_ecef = x.head<3>();
  for (const auto& [grp, col] : cols) sol.clock_bias_m[static_cast<GnssSystem>(grp)] = x(3 + grp);
  if (ok && G.rows() > 0) {
    const Eigen::MatrixXd Q = (G.transpose() * G).inverse();
    sol.covariance_enu = Q.topLeftCorner<3, 3>();
    const Eigen::Matrix3d R = geodesy::rotationEcefToEnu(geodesy::ecefToGeodetic(sol.position_ecef));
    sol.covariance_ecef = R.transpose() * sol.covariance_enu * R;
    // DOPs from the unweighted geometry.
    Eigen::MatrixXd Gu = G;
    for (std::size_t i = 0; i < rows.size(); ++i) Gu.row(i) *= std::sqrt(rows[i]->variance);
    const Eigen::MatrixXd Qu = (Gu.transpose() * Gu).inverse();
    sol.gdop = std::sqrt(Qu.trace());
    sol.pdop = std::sqrt(Qu(0, 0) + Qu(1, 1) + Qu(2, 2));
    sol.hdop = std::sqrt(Qu(0, 0) + Qu(1, 1));
    sol.vdop = std::sqrt(Qu(2, 2));
    sol.num_used = static_cast<int>(rows.size());
    if (sol.integrity_available) {
      const SlopeResult slopes = computeSlopes(G);
      const double lambda = lambdaFor(sol.dof);
      const double k_ff = bilateralNormalQuantile(options_.raim.p_hmi);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(sol.covariance_enu.topLeftCorner<2, 2>());
      const double sigma_major = std::sqrt(std::max(0.0, es.eigenvalues()(1)));
      sol.hpl = std::max(slopes.slope_h.maxCoeff() * std::sqrt(lambda), k_ff * sigma_major);
      sol.vpl = std::max(slopes.slope_v.maxCoeff() * std::sqrt(lambda), k_ff * std::sqrt(sol.covariance_enu(2, 2)));
    }
    sol.valid = true;
    sol.status = "ok";
    if (sol.gdop > options_.max_gdop || !std::isfinite(sol.gdop)) {
      sol.valid = false;
      sol.status = "GDOP " + std::to_string(sol.gdop) + " above " + std::to_string(options_.max_gdop);
    } else if (fault_remaining && sol.integrity_available) {
      sol.valid = false;
      sol.status = "chi-square test failed after " + std::to_string(exclusions) + " exclusions";
    }
    estimateVelocity(meas, sol);
  } else {
    sol.status = status.empty() ? "no solution" : status;
  }
  for (const auto& m : meas) {
    SatelliteResidual r;
    r.sat = m.sat;
    r.code = m.code;
    r.elevation_rad = m.elevation;
    r.azimuth_rad = m.azimuth;
    r.cn0_dbhz = m.cn0;
    r.residual_m = m.residual;
    r.sigma_m = std::sqrt(m.variance);
    r.normalized = m.normalized;
    r.used = m.active && !m.excluded;
    r.excluded = m.excluded;
    sol.satellites.push_back(r);
  }
  if (sol.valid) last_position_ = sol.position_ecef;
  return sol;
}

}  // namespace imgiv::gnss
