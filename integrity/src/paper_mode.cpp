#include "imgiv/integrity/paper_mode.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

namespace imgiv::integrity {

PaperModeResult paperMode(const SparseLinearSystem& system, const std::vector<PaperSensorModel>& sensors,
                          PaperSlope slope) {
  PaperModeResult out;
  const int n = system.dimension();
  for (const PaperSensorModel& s : sensors) {
    const int m = static_cast<int>(s.rows.size()), c = static_cast<int>(s.columns.size());
    if (s.G.rows() != 3 || s.G.cols() != c)
      throw std::invalid_argument("paperMode: G of block " + std::string(toString(s.block)) + " must be 3 × " +
                                  std::to_string(c));
    if (!s.row_weight_scale.empty() && s.row_weight_scale.size() != s.rows.size())
      throw std::invalid_argument("paperMode: row_weight_scale of block " + std::string(toString(s.block)) + " has " +
                                  std::to_string(s.row_weight_scale.size()) + " entries for " + std::to_string(m) +
                                  " rows");
    // A_s: the block's rows on its columns, one column of A at a time.
    Eigen::MatrixXd As(m, c);
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < c; ++j) {
      unit[s.columns[j]] = 1.0;
      const Eigen::VectorXd col = system.applyJacobian(unit);
      unit[s.columns[j]] = 0.0;
      for (int i = 0; i < m; ++i) As(i, j) = col[s.rows[i]];
    }
    for (int i = 0; i < static_cast<int>(s.row_weight_scale.size()); ++i) As.row(i) *= s.row_weight_scale[i];
    const Eigen::MatrixXd N = As.transpose() * As;
    const Eigen::LLT<Eigen::MatrixXd> llt(N);
    if (llt.info() != Eigen::Success || m < c)
      throw std::runtime_error("paperMode: block " + std::string(toString(s.block)) +
                               " alone does not determine its states (A_sᵀA_s singular)");
    const Eigen::MatrixXd C = llt.solve(Eigen::MatrixXd::Identity(c, c));  // (27), (28)
    const Eigen::MatrixXd B = C * As.transpose();                          // (23)
    PaperSensorResult r;
    r.block = s.block;
    r.covariance = s.G * C * s.G.transpose();
    const Eigen::MatrixXd GB = s.G * B;
    const Eigen::MatrixXd S = Eigen::MatrixXd::Identity(m, m) - As * B;
    for (int i = 0; i < m; ++i) {
      FaultSlope f;
      f.position_effect = GB.col(i);
      const double tau = slope == PaperSlope::kMeasurementWeight ? 1.0 : S(i, i);  // whitened τ_mm
      f.noncentrality = tau;
      for (int q = 0; q < 3; ++q) {
        const double effect = std::abs(GB(q, i));
        f.slope[q] = tau > 1e-12 ? effect / std::sqrt(tau)
                                     : (effect > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
      }
      r.slopes.push_back(f);
    }
    r.max_slope = maxSlope(r.slopes);
    out.covariance += r.covariance;  // (29)
    out.sensors.push_back(std::move(r));
  }
  return out;
}

}  // namespace imgiv::integrity
