#include "imgiv/estimator/snapshot_solution.h"

#include <cmath>
#include <map>

#include <Eigen/Dense>

#include "imgiv/core/geodesy.h"
#include "imgiv/gnss/line_of_sight.h"
#include "imgiv/gnss/position_clock_step.h"

namespace imgiv::estimator {
namespace {
constexpr double kOmegaOverC = geodesy::kEarthRotationRate / geodesy::kSpeedOfLight;
}

SnapshotSolution solveSnapshot(const std::vector<factors::SatelliteMeasurement>& meas,
                               const Eigen::Vector3d& initial) {
  SnapshotSolution sol;
  std::map<int, int> cols;  // system -> column
  for (const auto& m : meas)
    if (m.system >= 0 && m.system < 4 && !cols.count(m.system))
      cols[m.system] = 3 + static_cast<int>(cols.size());
  const int nx = 3 + static_cast<int>(cols.size());
  const int n = static_cast<int>(meas.size());
  if (n < nx + 1) return sol;  // one redundant measurement at least
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nx);
  x.head<3>() = initial;
  Eigen::MatrixXd H;
  std::vector<gnss::LinearizedPseudorange> rows(n);
  bool converged = false;
  for (int iter = 0; iter < 12 && !converged; ++iter) {
    const Eigen::Vector3d p = x.head<3>();
    for (int i = 0; i < n; ++i) {
      const auto& m = meas[i];
      Eigen::Vector3d los;
      const double range = gnss::geometricRange(m.sat_pos_ecef_m, p, &los);  // Sagnac included
      const int col = cols.at(m.system);
      const double pred = range + x(col) - m.sat_clock_bias_m + m.tgd_m + m.iono_m + m.tropo_m;
      const double w = 1.0 / m.sigma_pseudorange_m;
      rows[i] = {los, col, w, (m.pseudorange_m - pred) * w};
    }
    const Eigen::VectorXd dx = gnss::positionClockStep(rows, nx, &H);
    x += dx;
    converged = dx.norm() < 1e-4;
  }
  if (!converged) return sol;
  sol.valid = true;
  sol.used = n;
  sol.position_ecef = x.head<3>();
  const Eigen::MatrixXd cov = (H.transpose() * H).inverse();
  sol.covariance_ecef = cov.topLeftCorner<3, 3>();
  for (const auto& [sys, col] : cols) sol.clocks_m(sys) = x(col);

  // Velocity and drift from the range rates, with the Doppler factor's model
  // (factors/doppler_factor.h: weighted, the Sagnac rate as the derivative of the range's
  // Sagnac term, and its partial in the Jacobian), so that the velocity that seeds the window
  // agrees with the factors that constrain it. SPP's velocity (gnss/spp.h) is RTKLIB resdop's,
  // unweighted and with resdop's sign of the Sagnac rate, for the comparison with rnx2rtkp;
  // the two are kept apart for that reason.
  std::vector<const factors::SatelliteMeasurement*> dop;
  for (const auto& m : meas)
    if (m.has_doppler) dop.push_back(&m);
  if (dop.size() < 5) return sol;
  const Eigen::Vector3d p = sol.position_ecef;
  Eigen::Vector4d y = Eigen::Vector4d::Zero();
  Eigen::MatrixXd G(dop.size(), 4);
  Eigen::VectorXd v(dop.size());
  for (int iter = 0; iter < 2; ++iter) {  // linear in (v, drift): two passes suffice
    for (std::size_t i = 0; i < dop.size(); ++i) {
      const auto& m = *dop[i];
      const Eigen::Vector3d u = (m.sat_pos_ecef_m - p).normalized();
      const Eigen::Vector3d vr = y.head<3>();
      const Eigen::Vector3d& ps = m.sat_pos_ecef_m;
      const Eigen::Vector3d& vs = m.sat_vel_ecef_mps;
      const double sagnac_rate =
          kOmegaOverC * (vs.x() * p.y() + ps.x() * vr.y() - vs.y() * p.x() - ps.y() * vr.x());
      const double pred = u.dot(vs - vr) + sagnac_rate + y(3) - m.sat_clock_drift_mps;
      const double w = 1.0 / m.sigma_range_rate_mps;
      v(i) = (m.range_rate_mps - pred) * w;
      G.block<1, 3>(i, 0) = (-u + kOmegaOverC * Eigen::Vector3d(-ps.y(), ps.x(), 0.0)).transpose() * w;
      G(i, 3) = w;
    }
    y += G.colPivHouseholderQr().solve(v);
  }
  sol.velocity_ecef = y.head<3>();
  sol.drift_mps = y(3);
  sol.velocity_valid = true;
  return sol;
}

}  // namespace imgiv::estimator
