#include "imgiv/integrity/fused_analysis.h"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace imgiv::integrity {

FaultDirection unitRowFault(int row) { return {{row}, Eigen::VectorXd::Ones(1)}; }

FaultDirection constantBiasFault(const SparseLinearSystem& system, std::vector<int> rows) {
  FaultDirection f;
  f.values.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) f.values[static_cast<Eigen::Index>(i)] = 1.0 / system.rowInfo().at(rows[i]).sigma;
  f.rows = std::move(rows);
  return f;
}

Eigen::Vector3d maxSlope(const std::vector<FaultSlope>& slopes) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& s : slopes) m = m.cwiseMax(s.slope);
  return m;
}

FusedAnalysis::FusedAnalysis(const Marginals& marginals, const Eigen::MatrixXd& G) : marginals_(&marginals), G_(G) {
  const SparseLinearSystem& sys = marginals.system();
  if (G.rows() != 3 || G.cols() != sys.dimension())
    throw std::invalid_argument("FusedAnalysis: G must be 3 × " + std::to_string(sys.dimension()) + ", got " +
                                std::to_string(G.rows()) + " × " + std::to_string(G.cols()));
  const Eigen::MatrixXd HinvGt = marginals.solve(G.transpose());  // H⁻¹ Gᵀ, three solves
  P_ = G * HinvGt;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  K_.resize(3, sys.rows());  // K = (A H⁻¹ Gᵀ)ᵀ
  for (int q = 0; q < 3; ++q) K_.row(q) = sys.applyJacobian(HinvGt.col(q)).transpose();
  h_ = marginals.leverages();
  row_factor_.assign(static_cast<std::size_t>(sys.rows()), -1);
  for (int i = 0; i < static_cast<int>(sys.factorHandles().size()); ++i) {
    const LinearizedFactor& lin = sys.linearizedFactor(i);
    if (!lin.valid) continue;
    for (Eigen::Index j = 0; j < lin.b.size(); ++j) row_factor_[static_cast<std::size_t>(sys.factorRowOffset(i) + j)] = i;
  }
  r_ = (Eigen::VectorXd::Ones(sys.rows()) - h_).cwiseMax(0.0);
  e_ = postFitResiduals(sys.whitenedErrors());
}

bool FusedAnalysis::movesPosition(double effect, int q, const FaultDirection& fault) const {
  // |K_q u| ≤ ξ_q ‖P_A u‖ ≤ ξ_q ‖u‖ (Cauchy-Schwarz in the H⁻¹ metric): a fault moving the
  // position by less than 1e-8 of that is the round-off of a fault the states absorb entirely.
  return effect > 1e-8 * std::sqrt(P_(q, q)) * std::sqrt(fault.values.squaredNorm());
}

Eigen::VectorXd FusedAnalysis::postFitResiduals(const Eigen::VectorXd& y) const {
  const SparseLinearSystem& sys = system();
  const Eigen::VectorXd x = marginals_->factorization().solve(Eigen::VectorXd(sys.applyJacobianTranspose(y)));
  return y - sys.applyJacobian(x);
}

std::vector<int> FusedAnalysis::rowsOf(SensorBlock block, const RowFilter& filter) const {
  std::vector<int> rows;
  const auto& info = system().rowInfo();
  for (int i = 0; i < static_cast<int>(info.size()); ++i)
    if (info[i].block == block && (!filter || filter(i, info[i]))) rows.push_back(i);
  return rows;
}

std::vector<FaultSlope> FusedAnalysis::slopes(const std::vector<FaultDirection>& faults,
                                              const std::vector<int>& test_rows) const {
  const std::vector<FaultEffect> effects = faultEffects(faults, {test_rows});
  std::vector<FaultSlope> out;
  out.reserve(faults.size());
  for (std::size_t j = 0; j < faults.size(); ++j) out.push_back(slopeOf(effects[j], 0, faults[j]));
  return out;
}

FaultSlope FusedAnalysis::slopeOf(const FaultEffect& effect, std::size_t test, const FaultDirection& fault) const {
  FaultSlope s;
  s.position_effect = effect.position_effect;
  const double d = effect.noncentrality.at(test);
  s.noncentrality = d;
  const bool seen = d > 1e-12 * fault.values.squaredNorm();
  for (int q = 0; q < 3; ++q) {
    const double e = std::abs(s.position_effect[q]);
    if (seen) s.slope[q] = e / std::sqrt(d);
    else s.slope[q] = movesPosition(e, q, fault) ? std::numeric_limits<double>::infinity() : 0.0;
  }
  return s;
}

std::vector<FaultEffect> FusedAnalysis::faultEffects(const std::vector<FaultDirection>& faults,
                                                     const std::vector<std::vector<int>>& tests) const {
  const SparseLinearSystem& sys = system();
  const int n = sys.dimension(), m = sys.rows();
  constexpr int kChunk = 64;
  if (tests.size() > 8) throw std::invalid_argument("FusedAnalysis::faultEffects: at most 8 tests");
  const std::size_t nt = tests.size();
  std::vector<FaultEffect> out(faults.size());
  // The factors holding test rows, and the tests each row is in: S̃u is needed on those only.
  std::vector<std::uint8_t> test_mask(static_cast<std::size_t>(m), 0);
  std::vector<int> test_factors;
  for (std::size_t t = 0; t < nt; ++t)
    for (int r : tests[t]) {
      if (r < 0 || r >= m)
        throw std::out_of_range("FusedAnalysis: test row " + std::to_string(r) + " of " + std::to_string(m));
      test_mask[static_cast<std::size_t>(r)] |= static_cast<std::uint8_t>(1u << t);
      if (row_factor_[static_cast<std::size_t>(r)] >= 0) test_factors.push_back(row_factor_[static_cast<std::size_t>(r)]);
    }
  std::sort(test_factors.begin(), test_factors.end());
  test_factors.erase(std::unique(test_factors.begin(), test_factors.end()), test_factors.end());
  Eigen::VectorXd u = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd yi;
  auto addSquare = [&](std::uint8_t mask, double e2, std::vector<double>& d) {
    for (std::size_t t = 0; t < nt; ++t)
      if (mask & (1u << t)) d[t] += e2;
  };
  for (std::size_t c0 = 0; c0 < faults.size(); c0 += kChunk) {
    const int k = static_cast<int>(std::min<std::size_t>(kChunk, faults.size() - c0));
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, k);  // Aᵀ u_j, from the fault rows' factors only
    for (int j = 0; j < k; ++j) {
      const FaultDirection& f = faults[c0 + j];
      if (f.values.size() != static_cast<Eigen::Index>(f.rows.size()))
        throw std::invalid_argument("FusedAnalysis: fault rows and values differ in size");
      for (std::size_t i = 0; i < f.rows.size(); ++i) {
        const int r = f.rows[i];
        if (r < 0 || r >= m)
          throw std::out_of_range("FusedAnalysis: fault row " + std::to_string(r) + " of " + std::to_string(m));
        const int fi = row_factor_[static_cast<std::size_t>(r)];
        if (fi < 0) continue;  // a row of an invalid factor: zero in A
        const LinearizedFactor& lin = sys.linearizedFactor(fi);
        const int lr = r - sys.factorRowOffset(fi);
        const double v = f.values[static_cast<Eigen::Index>(i)];
        const std::vector<int>& blocks = sys.factorBlocks(fi);
        for (std::size_t a = 0; a < blocks.size(); ++a)
          B.col(j).segment(sys.blockOffset(blocks[a]), sys.blockDim(blocks[a])) += v * lin.A[a].row(lr).transpose();
      }
    }
    const Eigen::MatrixXd X = marginals_->solve(B);  // H⁻¹ Aᵀ u_j
    for (int j = 0; j < k; ++j) {
      const FaultDirection& f = faults[c0 + j];
      FaultEffect& fe = out[c0 + j];
      fe.position_effect = G_ * X.col(j);  // K u = G H⁻¹ Aᵀ u
      fe.noncentrality.assign(nt, 0.0);
      for (std::size_t i = 0; i < f.rows.size(); ++i) u[f.rows[i]] += f.values[static_cast<Eigen::Index>(i)];
      // d_u,t = Σ_{i in test t} (S̃u)_i², S̃u = u − A H⁻¹ Aᵀ u.
      for (int fi : test_factors) {
        const LinearizedFactor& lin = sys.linearizedFactor(fi);
        const std::vector<int>& blocks = sys.factorBlocks(fi);
        yi.setZero(lin.b.size());
        for (std::size_t a = 0; a < blocks.size(); ++a)
          yi.noalias() += lin.A[a] * X.col(j).segment(sys.blockOffset(blocks[a]), sys.blockDim(blocks[a]));
        const int r0 = sys.factorRowOffset(fi);
        for (Eigen::Index lr = 0; lr < yi.size(); ++lr) {
          const int r = r0 + static_cast<int>(lr);
          const std::uint8_t mask = test_mask[static_cast<std::size_t>(r)];
          if (!mask) continue;
          const double e = u[r] - yi[lr];
          addSquare(mask, e * e, fe.noncentrality);
        }
      }
      // Fault rows of invalid factors (zero rows of A) that are test rows: S̃u = u there.
      for (int r : f.rows)
        if (row_factor_[static_cast<std::size_t>(r)] < 0) addSquare(test_mask[static_cast<std::size_t>(r)], u[r] * u[r], fe.noncentrality);
      for (int r : f.rows) u[r] = 0.0;
    }
  }
  return out;
}

std::vector<FaultSlope> FusedAnalysis::rowSlopes(const std::vector<int>& rows, const std::vector<int>& test_rows) const {
  std::vector<FaultDirection> faults;
  faults.reserve(rows.size());
  for (int r : rows) faults.push_back(unitRowFault(r));
  return slopes(faults, test_rows);
}

std::vector<FaultSlope> FusedAnalysis::rowSlopeBounds(const std::vector<int>& rows) const {
  std::vector<FaultSlope> out(rows.size());
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const int m = rows[j];
    FaultSlope& s = out[j];
    s.position_effect = K_.col(m);
    s.noncentrality = r_[m] * r_[m];
    for (int q = 0; q < 3; ++q) {
      const double effect = std::abs(K_(q, m));
      if (r_[m] > 1e-6) s.slope[q] = effect / r_[m];
      else s.slope[q] = effect > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
    }
  }
  return out;
}

Eigen::Vector3d FusedAnalysis::maxRowSlope(const std::vector<int>& rows, const std::vector<int>& test_rows,
                                           int* exact_rows) const {
  std::vector<char> is_test(static_cast<std::size_t>(system().rows()), 0);
  for (int r : test_rows) is_test[r] = 1;
  // The bound d_m ≥ S̃_mm² holds only for test rows; others get an infinite bound.
  const auto bounds = rowSlopeBounds(rows);
  std::vector<int> order(rows.size());
  for (std::size_t j = 0; j < rows.size(); ++j) order[j] = static_cast<int>(j);
  auto key = [&](int j) { return is_test[rows[j]] ? bounds[j].slope.maxCoeff() : std::numeric_limits<double>::infinity(); };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return key(a) > key(b); });
  // Suffix maxima of the bounds per axis, in that order.
  const std::size_t n = order.size();
  std::vector<Eigen::Vector3d> suffix(n + 1, Eigen::Vector3d::Zero());
  for (std::size_t i = n; i-- > 0;) {
    const int j = order[i];
    const Eigen::Vector3d b = is_test[rows[j]] ? bounds[j].slope : Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    suffix[i] = suffix[i + 1].cwiseMax(b);
  }
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  constexpr std::size_t kChunk = 64;
  std::size_t i = 0;
  int computed = 0;
  while (i < n && (suffix[i].array() > best.array()).any()) {
    const std::size_t k = std::min(kChunk, n - i);
    std::vector<int> chunk(k);
    for (std::size_t t = 0; t < k; ++t) chunk[t] = rows[order[i + t]];
    best = best.cwiseMax(maxSlope(rowSlopes(chunk, test_rows)));
    computed += static_cast<int>(k);
    i += k;
  }
  if (exact_rows) *exact_rows = computed;
  return best;
}

}  // namespace imgiv::integrity
