#include "imgiv/integrity/fused_analysis.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "imgiv/core/cache_aligned.h"

namespace imgiv::integrity {

namespace {

// d += y ∘ y over the k faults of a chunk, with Eigen's packets for the chunk widths used
// (16: maxRowSlope; 32: effectsInto's own), the same products and sums per fault as the plain
// loop, which GCC leaves scalar.
template <int K>
inline void addSquaresFixed(const double* y, double* d) {
  const Eigen::Map<const Eigen::Matrix<double, K, 1>> v(y);
  Eigen::Map<Eigen::Matrix<double, K, 1>> target(d);
  target += v.cwiseProduct(v);
}
inline void addSquares(const double* __restrict y, double* __restrict d, int k) {
  switch (k) {
    case 4: addSquaresFixed<4>(y, d); break;
    case 8: addSquaresFixed<8>(y, d); break;
    case 12: addSquaresFixed<12>(y, d); break;
    case 16: addSquaresFixed<16>(y, d); break;
    case 32: addSquaresFixed<32>(y, d); break;
    default: for (int j = 0; j < k; ++j) d[j] += y[j] * y[j];
  }
}

// rowSlopeBounds' bound of one axis, |K_qm| / r_m, from effect = |K_qm|: ∞ where the row has
// no redundancy left (r_m ≤ 1e-6) but moves the position, 0 where it moves nothing.
inline double slopeBoundFromRedundancy(double effect, double r) {
  if (r > 1e-6) return effect / r;
  return effect > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

// The interleaved width for a chunk of k faults: the next width the kernels are specialized
// for (4, 8, 12, 16, 32); the padding right-hand sides are zero.
inline int paddedWidth(int k) { return k <= 16 ? (k + 3) / 4 * 4 : 32; }

}  // namespace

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
  // One interleaved solve and one pass over A for four right-hand sides: X = H⁻¹ [Gᵀ Aᵀb]
  // (Aᵀb the gradient the linearization already accumulated) and Y = A X, whence
  //   P = G H⁻¹ Gᵀ,  K = (A H⁻¹ Gᵀ)ᵀ,  e = S̃ b = b − A H⁻¹ Aᵀ b.
  // Each column gets exactly the arithmetic of its own solve and product. Xt = Xᵀ and Yt = Yᵀ
  // (4 × n, 4 × rows) are the interleaved layouts the solve and the products work in.
  const int n = sys.dimension(), m = sys.rows();
  // On cache lines (cache_aligned.h), as every buffer the interleaved kernels stream through.
  CacheAlignedVector<double> xt(static_cast<std::size_t>(n) * 4), yt(static_cast<std::size_t>(m) * 4, 0.0);
  Eigen::Map<Eigen::MatrixXd> Xt(xt.data(), 4, n), Yt(yt.data(), 4, m);
  Xt.topRows(3) = G;
  Xt.row(3) = sys.gradient().transpose();
  marginals.solveInterleavedInPlace(Xt.data(), 4);
  for (int i = 0; i < static_cast<int>(sys.factorHandles().size()); ++i)
    sys.addFactorJacobianTimesInterleaved(i, Xt.data(), 4, Yt.data() + static_cast<std::size_t>(sys.factorRowOffset(i)) * 4);
  P_ = G * Xt.topRows(3).transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  K_ = Yt.topRows(3);
  e_ = sys.whitenedErrors() - Yt.row(3).transpose();
  h_ = marginals.leverages();
  block_first_position_.assign(static_cast<std::size_t>(sys.numBlocks()), sys.dimension());
  for (int b = 0; b < sys.numBlocks(); ++b)
    for (int c = 0; c < sys.blockDim(b); ++c)
      block_first_position_[static_cast<std::size_t>(b)] =
          std::min(block_first_position_[static_cast<std::size_t>(b)], marginals.eliminationPosition(sys.blockOffset(b) + c));
  // Per factor (one pass over them): the factor of each row, rows × columns, rows, and the
  // first elimination position of its blocks.
  const std::size_t nf = sys.factorHandles().size();
  row_factor_.assign(static_cast<std::size_t>(sys.rows()), -1);
  factor_work_.assign(nf, 0);
  factor_rows_.assign(nf, 0);
  factor_first_position_.assign(nf, sys.dimension());
  for (std::size_t i = 0; i < nf; ++i) {
    const LinearizedFactor& lin = sys.linearizedFactor(static_cast<int>(i));
    if (!lin.valid) continue;
    const int rows = static_cast<int>(lin.b.size()), r0 = sys.factorRowOffset(static_cast<int>(i));
    int cols = 0, first = sys.dimension();
    for (int b : sys.factorBlocks(static_cast<int>(i))) {
      cols += sys.blockDim(b);
      first = std::min(first, block_first_position_[static_cast<std::size_t>(b)]);
    }
    factor_work_[i] = static_cast<long>(rows) * cols;
    factor_rows_[i] = rows;
    factor_first_position_[i] = first;
    std::fill(row_factor_.begin() + r0, row_factor_.begin() + r0 + rows, static_cast<int>(i));
  }
  g_first_position_ = sys.dimension();
  for (int c = 0; c < sys.dimension(); ++c)
    if (!G.col(c).isZero()) {
      g_first_position_ = std::min(g_first_position_, marginals.eliminationPosition(c));
      g_columns_.push_back(c);
    }
  r_ = (Eigen::VectorXd::Ones(sys.rows()) - h_).cwiseMax(0.0);
}

bool FusedAnalysis::movesPosition(double effect, int q, const FaultDirection& fault) const {
  // |K_q u| ≤ ξ_q ‖P_A u‖ ≤ ξ_q ‖u‖ (Cauchy-Schwarz in the H⁻¹ metric): a fault moving the
  // position by less than 1e-8 of that is the round-off of a fault the states absorb entirely.
  return effect > 1e-8 * std::sqrt(P_(q, q)) * std::sqrt(fault.values.squaredNorm());
}

Eigen::VectorXd FusedAnalysis::postFitResiduals(const Eigen::VectorXd& y) const {
  return projectResiduals(y, system().applyJacobianTranspose(y));
}

Eigen::VectorXd FusedAnalysis::projectResiduals(const Eigen::VectorXd& y, const Eigen::VectorXd& At_y) const {
  return y - system().applyJacobian(marginals_->solve(At_y));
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

FusedAnalysis::TestSet FusedAnalysis::testSet(const std::vector<std::vector<int>>& tests, bool complement) const {
  const int m = system().rows();
  if (tests.size() > 8) throw std::invalid_argument("FusedAnalysis::faultEffects: at most 8 tests");
  if (complement && tests.size() != 1) throw std::logic_error("FusedAnalysis: the complement of one test only");
  TestSet ts;
  ts.count = tests.size();
  ts.mask.assign(static_cast<std::size_t>(m), 0);
  for (std::size_t t = 0; t < tests.size(); ++t)
    for (int r : tests[t]) {
      if (r < 0 || r >= m)
        throw std::out_of_range("FusedAnalysis: test row " + std::to_string(r) + " of " + std::to_string(m));
      ts.mask[static_cast<std::size_t>(r)] |= static_cast<std::uint8_t>(1u << t);
    }
  if (complement)
    for (std::uint8_t& bit : ts.mask) bit ^= 1u;
  // The factors holding test rows, in order (rows are stored factor after factor, so that a
  // factor's rows are consecutive), and the first elimination position of the blocks they read.
  ts.first_position = g_first_position_;
  int last = -1;
  for (int r = 0; r < m; ++r) {
    const int fi = row_factor_[static_cast<std::size_t>(r)];
    if (fi < 0 || fi == last || !ts.mask[static_cast<std::size_t>(r)]) continue;  // fi < 0: a zero row of A
    ts.factors.push_back(fi);
    ts.first_position = std::min(ts.first_position, factor_first_position_[static_cast<std::size_t>(fi)]);
    last = fi;
  }
  return ts;
}

long FusedAnalysis::jacobianWork(const TestSet& ts, bool of_the_others) const {
  // Rows × columns of the factors whose rows of A X a chunk's pass computes.
  long work = 0;
  if (!of_the_others) {
    for (int fi : ts.factors) work += factor_work_[static_cast<std::size_t>(fi)];
    return work;
  }
  // The factors with a row outside test 0 (a factor's rows are contiguous; one of test rows
  // with rows outside the test too is in both passes).
  int last = -1;
  for (std::size_t r = 0; r < ts.mask.size(); ++r) {
    const int fi = row_factor_[r];
    if (fi < 0 || fi == last || (ts.mask[r] & 1u)) continue;
    work += factor_work_[static_cast<std::size_t>(fi)];
    last = fi;
  }
  return work;
}

std::vector<FaultEffect> FusedAnalysis::faultEffects(const std::vector<FaultDirection>& faults,
                                                     const std::vector<std::vector<int>>& tests) const {
  const TestSet ts = testSet(tests);
  std::vector<FaultEffect> out(faults.size());
  effectsInto(faults.data(), faults.size(), ts, out.data());
  return out;
}

FaultGram FusedAnalysis::faultGram(const std::vector<FaultDirection>& faults, const std::vector<int>& test_rows) const {
  if (faults.size() > kGramFaults)
    throw std::invalid_argument("FusedAnalysis::faultGram: at most " + std::to_string(kGramFaults) + " faults, got " +
                                std::to_string(faults.size()));
  const TestSet ts = testSet({test_rows});
  std::vector<FaultEffect> effects(faults.size());
  FaultGram out;
  effectsInto(faults.data(), faults.size(), ts, effects.data(), &out.noncentrality);
  out.effects.resize(3, static_cast<Eigen::Index>(faults.size()));
  for (std::size_t a = 0; a < faults.size(); ++a) out.effects.col(static_cast<Eigen::Index>(a)) = effects[a].position_effect;
  return out;
}

void FusedAnalysis::effectsInto(const FaultDirection* faults, std::size_t count, const TestSet& ts,
                                FaultEffect* out, Eigen::MatrixXd* gram) const {
  // For a chunk of k faults at once (the arithmetic of each is that of one fault alone):
  //   X = H⁻¹ Aᵀ [u_1 … u_k]   one interleaved solve, Aᵀu_j from the fault rows' factors only,
  //   K u_j = G x_j,
  //   d_u,t = Σ_{i in test t} (u_j − A x_j)_i²   from the factors holding test rows only,
  // with X held as a k × n matrix (column i: unknown i of every fault), so that every product
  // with a factor's Jacobian runs over the k faults in one contiguous loop.
  const SparseLinearSystem& sys = system();
  const int n = sys.dimension(), m = sys.rows();
  const std::size_t nt = ts.count;
  constexpr std::size_t kChunk = kGramFaults;
  if (gram && count > kChunk) throw std::logic_error("FusedAnalysis::effectsInto: a Gram matrix of one chunk only");
  if (gram) *gram = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(count), static_cast<Eigen::Index>(count));
  struct Correction {
    int factor, row, fault;  // the fault's local index in the chunk
    double value;
  };
  std::vector<Correction> corrections;
  CacheAlignedVector<double> xt, Y, D;  // X (k × n), a factor's A X (k per row), Σ of squares (k per test)
  Eigen::VectorXd u;  // fault values on rows of invalid factors (allocated when there are any)
  for (std::size_t c0 = 0; c0 < count; c0 += kChunk) {
    const int faults_in_chunk = static_cast<int>(std::min(kChunk, count - c0));
    const int k = paddedWidth(faults_in_chunk);  // faults_in_chunk ≤ j < k: zero padding
    const std::size_t ks = static_cast<std::size_t>(k);
    xt.assign(ks * static_cast<std::size_t>(n), 0.0);
    Eigen::Map<Eigen::MatrixXd> Xt(xt.data(), k, n);
    corrections.clear();
    for (int j = 0; j < faults_in_chunk; ++j) {
      const FaultDirection& f = faults[c0 + static_cast<std::size_t>(j)];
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
        const std::span<const int> blocks = sys.factorBlocks(fi);
        for (std::size_t a = 0; a < blocks.size(); ++a) {
          const int off = sys.blockOffset(blocks[a]);
          for (int c = 0; c < sys.blockDim(blocks[a]); ++c) Xt(j, off + c) += v * lin.A[a](lr, c);
        }
        corrections.push_back({fi, lr, j, v});
      }
    }
    // X = H⁻¹ Aᵀ U, on the unknowns that G and the test rows read.
    marginals_->solveInterleavedInPlace(Xt.data(), k, ts.first_position);
    for (int j = 0; j < faults_in_chunk; ++j) {
      FaultEffect& fe = out[c0 + static_cast<std::size_t>(j)];
      // K u = G H⁻¹ Aᵀ u, over the columns G reads.
      fe.position_effect.setZero();
      for (int c : g_columns_) fe.position_effect += G_.col(c) * Xt(j, c);
      fe.noncentrality.assign(nt, 0.0);
    }
    if (nt == 0) continue;
    // The fault values by factor, local row and fault (several on one row add up, in order).
    std::stable_sort(corrections.begin(), corrections.end(), [](const Correction& a, const Correction& b) {
      return a.factor != b.factor ? a.factor < b.factor : a.row != b.row ? a.row < b.row : a.fault < b.fault;
    });
    D.assign(nt * ks, 0.0);
    auto next = corrections.begin();
    for (int fi : ts.factors) {
      while (next != corrections.end() && next->factor < fi) ++next;
      const int mf = factor_rows_[static_cast<std::size_t>(fi)];
      Y.assign(static_cast<std::size_t>(mf) * ks, 0.0);
      sys.addFactorJacobianTimesInterleaved(fi, Xt.data(), k, Y.data());  // the factor's rows of A X
      // Y = A x − u = −S̃u: u subtracted on the fault rows of this factor (the sign of every row
      // the same, so that the Gram matrix's cross products are those of S̃u).
      for (; next != corrections.end() && next->factor == fi; ++next) {
        double uv = next->value;
        while (next + 1 != corrections.end() && (next + 1)->factor == fi && (next + 1)->row == next->row &&
               (next + 1)->fault == next->fault)
          uv += (++next)->value;
        double& y = Y[static_cast<std::size_t>(next->row) * ks + static_cast<std::size_t>(next->fault)];
        y -= uv;
      }
      const int r0 = sys.factorRowOffset(fi);
      for (int lr = 0; lr < mf; ++lr) {
        const std::uint8_t mask = ts.mask[static_cast<std::size_t>(r0 + lr)];
        if (!mask) continue;
        const double* __restrict y = Y.data() + static_cast<std::size_t>(lr) * ks;
        for (std::size_t t = 0; t < nt; ++t) {
          if (!(mask & (1u << t))) continue;
          double* __restrict d = D.data() + t * ks;
          addSquares(y, d, k);
        }
        if (gram && (mask & 1u)) {
          const Eigen::Map<const Eigen::VectorXd> yv(y, faults_in_chunk);
          gram->selfadjointView<Eigen::Lower>().rankUpdate(yv);
        }
      }
    }
    for (int j = 0; j < faults_in_chunk; ++j) {
      const FaultDirection& f = faults[c0 + static_cast<std::size_t>(j)];
      FaultEffect& fe = out[c0 + static_cast<std::size_t>(j)];
      for (std::size_t t = 0; t < nt; ++t) fe.noncentrality[t] = D[t * ks + static_cast<std::size_t>(j)];
      // Fault rows of invalid factors (zero rows of A) that are test rows: S̃u = u there.
      bool invalid_rows = false;
      for (int r : f.rows) invalid_rows |= row_factor_[static_cast<std::size_t>(r)] < 0;
      if (!invalid_rows) continue;
      if (u.size() == 0) u = Eigen::VectorXd::Zero(m);
      for (std::size_t i = 0; i < f.rows.size(); ++i) u[f.rows[i]] += f.values[static_cast<Eigen::Index>(i)];
      for (int r : f.rows) {
        if (row_factor_[static_cast<std::size_t>(r)] >= 0) continue;
        const std::uint8_t mask = ts.mask[static_cast<std::size_t>(r)];
        for (std::size_t t = 0; t < nt; ++t)
          if (mask & (1u << t)) fe.noncentrality[t] += u[r] * u[r];
      }
      for (int r : f.rows) u[r] = 0.0;
    }
    if (gram) addInvalidRowsToGram(faults, faults_in_chunk, ts, *gram);
  }
  if (gram) {
    const Eigen::MatrixXd full = gram->selfadjointView<Eigen::Lower>();
    *gram = full;
  }
}

// The test-0 rows of invalid factors (zero rows of A) in the faults: S̃u = u there, so they add
// Σ_i u_a,i u_b,i to the Gram matrix.
void FusedAnalysis::addInvalidRowsToGram(const FaultDirection* faults, int count, const TestSet& ts,
                                         Eigen::MatrixXd& gram) const {
  std::map<int, Eigen::VectorXd> values;  // row → the faults' values on it
  for (int a = 0; a < count; ++a)
    for (std::size_t i = 0; i < faults[a].rows.size(); ++i) {
      const int r = faults[a].rows[i];
      if (row_factor_[static_cast<std::size_t>(r)] >= 0 || !(ts.mask[static_cast<std::size_t>(r)] & 1u)) continue;
      auto [it, inserted] = values.try_emplace(r, Eigen::VectorXd::Zero(count));
      it->second[a] += faults[a].values[static_cast<Eigen::Index>(i)];
    }
  for (const auto& [r, v] : values) gram.selfadjointView<Eigen::Lower>().rankUpdate(v);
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
    for (int q = 0; q < 3; ++q) s.slope[q] = slopeBoundFromRedundancy(std::abs(K_(q, m)), r_[m]);
  }
  return out;
}

std::vector<double> FusedAnalysis::withinFactorNoncentrality(const std::vector<int>& rows,
                                                             const std::vector<char>& is_test) const {
  const SparseLinearSystem& sys = system();
  if (is_test.size() != static_cast<std::size_t>(sys.rows()))
    throw std::invalid_argument("FusedAnalysis::withinFactorNoncentrality: is_test must have one flag per row (" +
                                std::to_string(sys.rows()) + "), got " + std::to_string(is_test.size()));
  std::vector<double> out(rows.size());
  std::vector<std::pair<int, std::size_t>> by_factor;  // (factor, index in rows) of multi-row factors
  for (std::size_t j = 0; j < rows.size(); ++j) {
    out[j] = r_[rows[j]] * r_[rows[j]];
    const int fi = row_factor_[static_cast<std::size_t>(rows[j])];
    if (fi >= 0 && is_test[rows[j]] && factor_rows_[static_cast<std::size_t>(fi)] >= 3) by_factor.emplace_back(fi, j);
  }
  std::sort(by_factor.begin(), by_factor.end());
  std::vector<double> gram;
  for (std::size_t k = 0; k < by_factor.size();) {
    const int fi = by_factor[k].first;
    const int mf = static_cast<int>(sys.linearizedFactor(fi).b.size()), r0 = sys.factorRowOffset(fi);
    // S̃_F = I − A_F Σ_FF A_Fᵀ.
    gram.resize(static_cast<std::size_t>(mf) * static_cast<std::size_t>(mf));
    marginals_->factorHatBlock(fi, gram.data());
    auto st = [&](int i, int l) {
      return (i == l ? 1.0 : 0.0) - gram[static_cast<std::size_t>(l) * static_cast<std::size_t>(mf) + static_cast<std::size_t>(i)];
    };
    for (; k < by_factor.size() && by_factor[k].first == fi; ++k) {
      const std::size_t j = by_factor[k].second;
      const int lm = rows[j] - r0;
      double sum = 0.0;
      for (int i = 0; i < mf; ++i)
        if (is_test[static_cast<std::size_t>(r0 + i)]) sum += st(i, lm) * st(i, lm);
      out[j] = sum;
    }
  }
  return out;
}

namespace {
std::int64_t groupKey(const RowInfo& info) { return info.id * 8 + static_cast<std::int64_t>(info.block); }
// The hash slot of a key among a power of two of them (Fibonacci hashing).
std::size_t groupSlot(std::int64_t key, std::size_t slots) {
  return static_cast<std::size_t>(static_cast<std::uint64_t>(key) * 0x9E3779B97F4A7C15ull >> 20) & (slots - 1);
}
}  // namespace

FusedAnalysis::IdGroups FusedAnalysis::idGroups(const std::vector<char>& is_test) const {
  IdGroups groups;
  const auto& info = system().rowInfo();
  const int m = static_cast<int>(info.size());
  std::size_t slots = 64;
  while (slots < 2 * info.size()) slots *= 2;
  groups.head.assign(slots, -1);
  groups.next.assign(static_cast<std::size_t>(m), -1);
  groups.key.assign(static_cast<std::size_t>(m), -1);
  std::vector<int> tail(slots, -1);
  for (int i = 0; i < m; ++i) {
    if (!is_test[static_cast<std::size_t>(i)] || info[static_cast<std::size_t>(i)].id < 0) continue;
    const std::int64_t k = groupKey(info[static_cast<std::size_t>(i)]);
    groups.key[static_cast<std::size_t>(i)] = k;
    const std::size_t h = groupSlot(k, slots);
    if (tail[h] < 0) groups.head[h] = i;
    else groups.next[static_cast<std::size_t>(tail[h])] = i;
    tail[h] = i;
  }
  return groups;
}

void FusedAnalysis::IdGroups::of(std::int64_t k, std::vector<int>& out) const {
  out.clear();
  for (int i = head[groupSlot(k, head.size())]; i >= 0; i = next[static_cast<std::size_t>(i)])
    if (key[static_cast<std::size_t>(i)] == k) out.push_back(i);
}

void FusedAnalysis::residualColumnOf(int m, std::span<const int> group, GroupScratch& w, double* column) const {
  const SparseLinearSystem& sys = system();
  const int f = row_factor_[static_cast<std::size_t>(m)];
  if (f < 0) {  // a zero row of A: S̃_im = δ_im
    for (std::size_t r = 0; r < group.size(); ++r) column[r] = group[r] == m ? 1.0 : 0.0;
    return;
  }
  const LinearizedFactor& lf = sys.linearizedFactor(f);
  const std::span<const int> fb = sys.factorBlocks(f);
  const int lm = m - sys.factorRowOffset(f);
  if (w.am.size() != sys.dimension()) {
    w.am.setZero(sys.dimension());
    w.y.setZero(sys.dimension());
  }
  for (std::size_t a = 0; a < fb.size(); ++a)  // a_m on f's columns
    w.am.segment(sys.blockOffset(fb[a]), sys.blockDim(fb[a])) = lf.A[a].row(lm).transpose();
  for (std::size_t p = 0; p < group.size();) {
    const int g = row_factor_[static_cast<std::size_t>(group[p])];
    std::size_t q = p + 1;
    while (q < group.size() && row_factor_[static_cast<std::size_t>(group[q])] == g) ++q;  // rows [p, q) of g
    const std::size_t first = p;
    p = q;
    if (g < 0) {  // zero rows of A: S̃_im = δ_im = 0 (i ≠ m, m's factor is valid)
      for (std::size_t r = first; r < q; ++r) column[r] = 0.0;
      continue;
    }
    const std::span<const int> gb = sys.factorBlocks(g);
    bool available = true;
    for (std::size_t a = 0; available && a < fb.size(); ++a)
      for (std::size_t b = 0; available && b < gb.size(); ++b) available = marginals_->hasCovarianceBlock(fb[a], gb[b]);
    if (!available) {
      for (std::size_t r = first; r < q; ++r) column[r] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    // y = (Σ a_m) on g's blocks, read in place; S̃_im = δ_im − a_iᵀ y for g's rows i.
    for (int b : gb) w.y.segment(sys.blockOffset(b), sys.blockDim(b)).setZero();
    marginals_->addCovarianceTimes(fb, gb, w.am.data(), w.y.data());
    const LinearizedFactor& lg = sys.linearizedFactor(g);
    const int r0 = sys.factorRowOffset(g);
    for (std::size_t r = first; r < q; ++r) {
      const int i = group[r];
      double ay = 0.0;
      for (std::size_t b = 0; b < gb.size(); ++b)
        ay += lg.A[b].row(i - r0).dot(w.y.segment(sys.blockOffset(gb[b]), sys.blockDim(gb[b])));
      column[r] = (i == m ? 1.0 : 0.0) - ay;
    }
  }
  for (int b : fb) w.am.segment(sys.blockOffset(b), sys.blockDim(b)).setZero();
}

double FusedAnalysis::sameIdNoncentralityOf(int m, std::span<const int> group, GroupScratch& w) const {
  if (row_factor_[static_cast<std::size_t>(m)] < 0) return 0.0;
  w.column.resize(static_cast<Eigen::Index>(group.size()));
  residualColumnOf(m, group, w, w.column.data());
  double sum = 0.0;
  for (Eigen::Index r = 0; r < w.column.size(); ++r)
    if (!std::isnan(w.column[r])) sum += w.column[r] * w.column[r];
  return sum;
}

Eigen::MatrixXd FusedAnalysis::groupResiduals(std::span<const int> group, std::vector<int>* kept) const {
  const Eigen::Index p = static_cast<Eigen::Index>(group.size());
  Eigen::MatrixXd S(p, p);
  GroupScratch scratch;
  for (Eigen::Index j = 0; j < p; ++j) residualColumnOf(group[static_cast<std::size_t>(j)], group, scratch, S.col(j).data());
  std::vector<Eigen::Index> rows;
  for (Eigen::Index i = 0; i < p; ++i)
    if (!S.row(i).hasNaN()) rows.push_back(i);
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), p);
  if (kept) kept->clear();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    out.row(static_cast<Eigen::Index>(r)) = S.row(rows[r]);
    if (kept) kept->push_back(group[static_cast<std::size_t>(rows[r])]);
  }
  return out;
}

std::vector<double> FusedAnalysis::sameIdNoncentrality(const std::vector<int>& rows, const std::vector<char>& is_test) const {
  const SparseLinearSystem& sys = system();
  if (is_test.size() != static_cast<std::size_t>(sys.rows()))
    throw std::invalid_argument("FusedAnalysis::sameIdNoncentrality: is_test must have one flag per row (" +
                                std::to_string(sys.rows()) + "), got " + std::to_string(is_test.size()));
  const IdGroups groups = idGroups(is_test);
  GroupScratch scratch;
  std::vector<double> out(rows.size(), 0.0);
  std::vector<int> own;
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const int m = rows[j];
    if (!is_test[static_cast<std::size_t>(m)]) continue;
    const RowInfo& info = sys.rowInfo()[static_cast<std::size_t>(m)];
    if (info.id >= 0) {
      groups.of(groupKey(info), own);
      out[j] = sameIdNoncentralityOf(m, own, scratch);
      continue;
    }
    // No id: the test rows of m's own factor.
    own.clear();
    const int f = row_factor_[static_cast<std::size_t>(m)];
    if (f < 0) continue;
    for (int r = 0; r < factor_rows_[static_cast<std::size_t>(f)]; ++r)
      if (is_test[static_cast<std::size_t>(sys.factorRowOffset(f) + r)]) own.push_back(sys.factorRowOffset(f) + r);
    out[j] = sameIdNoncentralityOf(m, own, scratch);
  }
  return out;
}

Eigen::Vector3d FusedAnalysis::maxRowSlope(const std::vector<int>& rows, const std::vector<int>& test_rows,
                                           MaxRowSlopeCounts* counts) const {
  const int m_rows = system().rows();
  for (const std::vector<int>* list : {&rows, &test_rows})
    for (int r : *list)
      if (r < 0 || r >= m_rows)
        throw std::out_of_range("FusedAnalysis::maxRowSlope: row " + std::to_string(r) + " of " + std::to_string(m_rows));
  std::vector<char> is_test(static_cast<std::size_t>(m_rows), 0);
  for (int r : test_rows) is_test[static_cast<std::size_t>(r)] = 1;
  // The bounds d_m ≥ S̃_mm² (rowSlopeBounds) and d_m ≥ the sum over m's own factor, tighter for
  // factors of many rows (IMU), hold only for test rows; others get an infinite bound.
  const std::size_t n = rows.size();
  const std::vector<double> within = withinFactorNoncentrality(rows, is_test);
  // A floor of the maximum before any solve: d_m ≤ Σ_i S̃_im² = S̃_mm = r_m, so every row's slope
  // is at least |K_qm| / √r_m, and so is the maximum. Rows whose bound does not exceed the floor
  // cannot hold the maximum (unless at the floor, where the row that sets it is computed: its
  // bound is above the floor). Only rows with r_m ≥ 1e-3 set it, where r_m = 1 − h_m carries
  // no cancellation; (1 − 1e-6) covers the round-off between r_m and the solves' d_m (and that
  // of the reciprocal here).
  Eigen::Vector3d floor = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < n; ++j) {
    const int m = rows[j];
    const double r = r_[m];
    if (!(r >= 1e-3)) continue;
    const double scale = (1.0 - 1e-6) / std::sqrt(r);
    for (int q = 0; q < 3; ++q) floor[q] = std::max(floor[q], std::abs(K_(q, m)) * scale);
  }
  // The bounds, of the rows that can rank: a test row whose |K_qm| / r_m (which its bound does not
  // exceed) is below the floor on every axis never enters a heap, and its bound is never read.
  std::vector<std::array<double, 3>> bounds(n);
  for (std::size_t j = 0; j < n; ++j) {
    const int m = rows[j];
    const double r = r_[m];
    if (is_test[static_cast<std::size_t>(m)] && r > 1e-6) {
      bool ranks = false;
      for (int q = 0; q < 3; ++q) ranks |= !(std::abs(K_(q, m)) < floor[q] * r * (1.0 - 1e-12));  // NaN ranks
      if (!ranks) continue;
    }
    // rowSlopeBounds' |K_qm| / r_m, then the within-factor one where it is larger than 1e-12
    // (then d_m > 1e-12: the row is seen, slope = |K_qm| / √d_m) and not r_m² itself (what it is
    // for factors of one or two rows, where √(r_m²) = r_m exactly gives the same bound).
    const double w = within[j];
    const bool use_within = w > 1e-12 && w != r * r;
    const double sqrt_w = use_within ? std::sqrt(w) : 1.0;
    for (int q = 0; q < 3; ++q) {
      const double effect = std::abs(K_(q, m));
      double b = slopeBoundFromRedundancy(effect, r);
      if (use_within) b = std::min(b, effect / sqrt_w);
      bounds[j][q] = b;
    }
  }
  auto bound = [&](std::size_t j, int q) {  // NaN (a NaN hat row) is computed, as ∞
    const double b = bounds[j][q];
    return is_test[rows[j]] && !std::isnan(b) ? b : std::numeric_limits<double>::infinity();
  };
  // For each axis a max-heap of the rows by their bound on it, of the rows above the floor on
  // it (only the rows taken are ever ordered). A row is computed while its bound on some axis
  // exceeds the running maximum on that axis; the axes take turns filling a chunk, so that an
  // axis whose maximum is small does not wait behind rows ranked by another.
  std::array<std::vector<std::pair<double, int>>, 3> heaps;
  for (int q = 0; q < 3; ++q) {
    for (std::size_t j = 0; j < n; ++j)
      if (const double b = bound(j, q); b > floor[q]) heaps[q].emplace_back(b, static_cast<int>(j));
    std::make_heap(heaps[q].begin(), heaps[q].end());
  }
  std::vector<char> done(n, 0), tightened(n, 0);
  // The same-id bound, computed for a row when it first reaches the top of a heap after the
  // first chunk, from the test rows with its (block, id).
  IdGroups groups;  // built at the first row that needs them
  bool have_groups = false;
  std::vector<int> group;
  GroupScratch scratch;
  auto tighten = [&](std::size_t j) {
    const int m = rows[j];
    if (!is_test[static_cast<std::size_t>(m)]) return false;
    const RowInfo& info = system().rowInfo()[static_cast<std::size_t>(m)];
    const int f = row_factor_[static_cast<std::size_t>(m)];
    if (info.id < 0 || f < 0) return false;
    // Factors of ≥ 3 rows have withinFactorNoncentrality, and their id is theirs (IMU intervals).
    if (factor_rows_[static_cast<std::size_t>(f)] >= 3) return false;
    if (!have_groups) {
      groups = idGroups(is_test);
      have_groups = true;
    }
    groups.of(groupKey(info), group);
    const double lb = sameIdNoncentralityOf(m, group, scratch);
    if (!(lb > 1e-12)) return false;
    bool tighter = false;
    for (int q = 0; q < 3; ++q) {
      const double b = std::abs(K_(q, m)) / std::sqrt(lb);
      if (b < bounds[j][q]) {
        bounds[j][q] = b;
        tighter = true;
      }
    }
    return tighter;
  };
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  // Chunks of 16 rows: one interleaved solve each (16 are nearly as cheap per row as 64).
  constexpr std::size_t kChunk = 16;
  int computed = 0, others = 0, again = 0;
  // The non-centrality from the test rows, or, where the other rows' factors are cheaper to
  // multiply (the vision block, most of the rows), from those: for a unit fault the whole
  // ‖S̃e_m‖² = S̃_mm = 1 − h_m, so d_m = 1 − h_m − Σ_{i not in the test} S̃_im². That difference
  // is kept only where it is not a cancellation (1 − h_m ≥ 1e-3 and d_m ≥ 0.1 (1 − h_m)); the
  // other rows are computed again from the test rows.
  const TestSet ts = testSet({test_rows});
  const bool use_complement = jacobianWork(ts, false) > 2 * jacobianWork(ts, true);
  const TestSet tc = use_complement ? testSet({test_rows}, true) : TestSet{};
  std::vector<FaultDirection> chunk, direct;
  std::vector<FaultEffect> effects(kChunk), direct_effects;
  auto take = [&](const FaultDirection& f, const FaultEffect& e) { best = best.cwiseMax(slopeOf(e, 0, f).slope); };
  for (;;) {
    chunk.clear();
    for (bool progress = true; progress && chunk.size() < kChunk;) {
      progress = false;
      for (int q = 0; q < 3 && chunk.size() < kChunk; ++q) {
        auto& heap = heaps[q];
        // Entries of rows taken, or stale since their row's bound was tightened, are dropped.
        while (!heap.empty() && (done[static_cast<std::size_t>(heap.front().second)] ||
                                 heap.front().first > bound(static_cast<std::size_t>(heap.front().second), q))) {
          std::pop_heap(heap.begin(), heap.end());
          heap.pop_back();
        }
        if (heap.empty() || !(heap.front().first > std::max(best[q], floor[q]))) continue;
        const std::size_t j = static_cast<std::size_t>(heap.front().second);
        progress = true;
        if (!tightened[j] && computed > 0) {
          // Before a solve, the bound from the row's own satellite / feature (sameIdNoncentrality);
          // the row goes back into the heaps with it, and is computed only if it still ranks.
          // Not in the first chunk: its rows set the running maximum, after which most rows are
          // pruned without it (on vision-heavy windows tightening them all cost more than the
          // solves it saved).
          tightened[j] = 1;
          if (tighten(j)) {
            tightened[j] = 2;  // lowered
            for (int a = 0; a < 3; ++a) {
              heaps[a].emplace_back(bound(j, a), static_cast<int>(j));
              std::push_heap(heaps[a].begin(), heaps[a].end());
            }
          }
          continue;
        }
        done[j] = 1;
        chunk.push_back(unitRowFault(rows[j]));
      }
    }
    if (chunk.empty()) break;
    computed += static_cast<int>(chunk.size());
    if (!use_complement) {
      effectsInto(chunk.data(), chunk.size(), ts, effects.data());
      for (std::size_t t = 0; t < chunk.size(); ++t) take(chunk[t], effects[t]);
      continue;
    }
    effectsInto(chunk.data(), chunk.size(), tc, effects.data());
    direct.clear();
    for (std::size_t t = 0; t < chunk.size(); ++t) {
      const double whole = 1.0 - h_[chunk[t].rows[0]];
      const double d = whole - effects[t].noncentrality[0];
      if (whole >= 1e-3 && d >= 0.1 * whole) {
        effects[t].noncentrality[0] = d;
        take(chunk[t], effects[t]);
      } else {
        direct.push_back(chunk[t]);
      }
    }
    others += static_cast<int>(chunk.size());
    again += static_cast<int>(direct.size());
    if (direct.empty()) continue;
    direct_effects.resize(direct.size());
    effectsInto(direct.data(), direct.size(), ts, direct_effects.data());
    for (std::size_t t = 0; t < direct.size(); ++t) take(direct[t], direct_effects[t]);
  }
  if (counts) {
    counts->exact_rows = computed;
    counts->from_other_rows = others;
    counts->recomputed = again;
    counts->tightened = 0;
    counts->settled = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (tightened[j] == 2) {
        ++counts->tightened;
        counts->settled += !done[j];
      }
  }
  return best;
}

}  // namespace imgiv::integrity
