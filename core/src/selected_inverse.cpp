// SelectedInverse's recursion: the Takahashi recursion over the pattern of L
// (selected_inverse.h), from the dense trailing block down by runs of columns that share
// their rows below the run, with the plan of the runs and their gathers kept per analysis; and
// the entries and joint blocks read from it.
#include "imgiv/core/selected_inverse.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>


#include "dense_product_kernels.h"

namespace imgiv {

namespace {

// U = L_JJ⁻¹ for the unit lower n × n block of L on columns [j0, j0 + n) whose column c holds
// L_JJ(c.., c) from its diagonal on (Lx[Lp[j0 + c] + (u − c)] = L_JJ(u, c)): row by row,
// U_i = e_i − Σ_{l<i} L_il U_l (row l is zero right of its diagonal), into U row-major and
// Ut = U column-major (n × n each). Lrow: n × n scratch for L_JJ's strict lower part row-major,
// so that row i's L_il are contiguous.
void unitLowerInverse(const int* Lp, const double* Lx, int j0, int n, double* U, double* Ut, double* Lrow) {
  const std::size_t ns = static_cast<std::size_t>(n);
  for (int c = 0; c < n; ++c) {
    const double* col = Lx + Lp[j0 + c];
    for (int i = c + 1; i < n; ++i) Lrow[static_cast<std::size_t>(i) * ns + static_cast<std::size_t>(c)] = col[i - c];
  }
  std::fill(U, U + ns * ns, 0.0);
  for (int i = 0; i < n; ++i) {
    double* __restrict ui = U + static_cast<std::size_t>(i) * ns;
    const double* li = Lrow + static_cast<std::size_t>(i) * ns;
    ui[i] = 1.0;
    for (int l = 0; l < i; ++l) {
      const double lil = li[l];
      const double* __restrict ul = U + static_cast<std::size_t>(l) * ns;
      for (int c = 0; c <= l; ++c) ui[c] -= lil * ul[c];
    }
  }
  for (std::size_t i = 0; i < ns; ++i)
    for (std::size_t c = 0; c < ns; ++c) Ut[c * ns + i] = U[i * ns + c];
}
}  // namespace

SelectedInverse::SelectedInverse(const CholmodFactorization& factorization) : factorization_(factorization) {}

bool SelectedInverse::ready() const {
  return factorization_.factorized() && computed_factorization_ == factorization_.factorizationCount();
}

void SelectedInverse::requireReady() const {
  if (!ready()) throw std::logic_error("SelectedInverse: call compute() on the present factor first");
}

void SelectedInverse::compute(int first_position) {
  if (!factorization_.factorized()) throw std::logic_error("SelectedInverse::compute: the factorization is not factorized");
  const CholmodFactorization::FactorColumns L = factorization_.factorColumns();
  const int n = L.n;
  computed_factorization_ = -1;
  const int* Lnz = L.nz;
  // Every entry of the columns from first_position on is written below; the others are never
  // read (entry() refuses them).
  selected_.resize(L.nzmax);
  first_position = std::clamp(first_position, 0, n);
  ensureBlockStructure();

  // The trailing columns whose part of L is dense form a dense Schur complement
  // S_T = L_TT D_T L_TTᵀ, and Σ_TT = S_T⁻¹ = Uᵀ D_T⁻¹ U with U = L_TT⁻¹ (unit lower): a
  // triangular inversion, then the product in panels of columns through denseProduct (the
  // selected inverse's runs use the same kernel). Written here rather than with Eigen's
  // triangular solve and rank update, which on a block of ~50 spent more on packing than on
  // arithmetic (17 µs for the reference window's 47 columns against 6 µs here), or LAPACK's dpotri, whose rounding
  // (and, with ATLAS, ~1 MB of scratch allocated per call) would depend on the BLAS the
  // system's alternatives select.
  int t = n;
  while (t > 0 && Lnz[t - 1] == n - t + 1) --t;
  const int nT = n - t;
  int j = n - 1;
  stats_ = {};
  if (nT >= 16 && first_position <= t) {
    denseTrailingInverse(t, nT);
    j = t - 1;
    stats_.dense_columns = nT;
  }

  // Above it, run by run of columns that share their rows below the run, R (supernodes),
  // with Σ_RR gathered once per run instead of once per column. Two kinds of run:
  //  * nested: column c of the run holds the run's rows below c, then R (a variable block's
  //    columns, often with the next blocks'): with L_JJ unit lower, L_RJ below it and D_J,
  //      Σ_RJ = −Σ_RR L_RJ L_JJ⁻¹,   Σ_JJ = L_JJ⁻ᵀ (D_J⁻¹ L_JJ⁻¹ − L_RJᵀ Σ_RJ);
  //  * independent: every column holds only R (scalar variables that share no factor, such as
  //    the inverse depths of features seen by the same keyframes): L_JJ = I, and only the
  //    diagonal of Σ_JJ is in the pattern, Σ_jj = 1/d_j − L_Rjᵀ Σ_Rj.
  // Both are the block form of the column recursion below, with the same sums grouped.
  // Columns that fit neither fall back to the scalar recursion.
  lcol_.assign(n, 0.0);
  w_.assign(n, 0.0);
  auto count = [&](const InverseStep& step) {
    (step.kind == 0 ? stats_.scalar_columns
                    : step.kind == 2 ? stats_.independent_columns : stats_.nested_columns) += step.nJ;
  };
  if (plan_.analysis == factorization_.analysisCount() && plan_.first_position == first_position) {
    for (const InverseStep& step : plan_.steps) {
      if (step.kind == 0) scalarColumn(step.j0);
      else runStep(step);
      count(step);
    }
  } else {
    // Work the steps out, and record them (valid once complete).
    plan_ = {};
    while (j >= first_position) {
      bool independent = false;
      const int j0 = runStart(j, first_position, &independent);
      const std::size_t copies_before = plan_.copies.size();
      int nR = 0;
      InverseStep step{j, 1, 0, 0, copies_before, copies_before};
      if (j0 < j && planRun(j0, j - j0 + 1, independent, &nR, plan_.copies)) {
        step = {j0, j - j0 + 1, nR, independent ? 2 : 1, copies_before, plan_.copies.size()};
        runStep(step);
      } else {
        plan_.copies.resize(copies_before);
        scalarColumn(j);
      }
      count(step);
      plan_.steps.push_back(step);
      j = step.j0 - 1;
    }
    plan_.analysis = factorization_.analysisCount();
    plan_.first_position = first_position;
  }
  computed_factorization_ = factorization_.factorizationCount();
  from_ = first_position;
}

void SelectedInverse::denseTrailingInverse(int t, int nT) {
  const CholmodFactorization::FactorColumns L = factorization_.factorColumns();
  const int* Lp = L.p;
  const double* Lx = L.x;
  // Panels J of kPanel columns from the last: each a nested run whose rows R below it are the
  // rest of the block (every column of the block holds every row below it), with Σ_RR read in
  // place from Σ_TT, kept whole (both triangles, column-major) as the panels fill it.
  constexpr int kPanel = 16;
  const std::size_t ns = static_cast<std::size_t>(nT);
  dense_sigma_.resize(ns * ns);
  double* S = dense_sigma_.data();
  for (int j1 = nT; j1 > 0; j1 -= kPanel) {
    const int j0 = std::max(0, j1 - kPanel), nJ = j1 - j0, nR = nT - j1;
    const std::size_t nJs = static_cast<std::size_t>(nJ), nRs = static_cast<std::size_t>(nR);
    lrj_.resize(nRs * nJs);
    for (int c = 0; c < nJ; ++c) {  // rows j1.. of column j0 + c of L_TT (none for the last panel)
      const double* src = Lx + Lp[t + j0 + c] + (j1 - j0 - c);
      std::copy(src, src + nRs, lrj_.data() + static_cast<std::size_t>(c) * nRs);
    }
    srj_.resize(nRs * nJs);
    if (nR > 0) {  // W = Σ_RR L_RJ
      const std::size_t rr = static_cast<std::size_t>(j1) * ns + static_cast<std::size_t>(j1);
      detail::denseProduct(S + rr, nT, lrj_.data(), nR, srj_.data(), nR, nR, nR, nJ);
    }
    run_sigma_rj_.resize(nRs * nJs);
    run_sigma_jj_.resize(nJs * nJs);
    nestedRunInverse(t + j0, nJ, nR, srj_.data(), lrj_.data(), run_sigma_rj_.data(), run_sigma_jj_.data());
    for (std::size_t c = 0; c < nJs; ++c) {
      double* sc = S + (static_cast<std::size_t>(j0) + c) * ns;
      for (std::size_t u = 0; u < nJs; ++u) sc[static_cast<std::size_t>(j0) + u] = run_sigma_jj_[c * nJs + u];
      for (std::size_t r = 0; r < nRs; ++r) {
        const double v = run_sigma_rj_[c * nRs + r];
        sc[static_cast<std::size_t>(j1) + r] = v;                                      // Σ_RJ
        S[(static_cast<std::size_t>(j1) + r) * ns + static_cast<std::size_t>(j0) + c] = v;  // Σ_JR
      }
    }
  }
  for (int c = 0; c < nT; ++c) {
    const int p0 = Lp[t + c];
    const double* col = S + static_cast<std::size_t>(c) * ns;
    for (int i = c; i < nT; ++i) selected_[static_cast<std::size_t>(p0 + (i - c))] = col[i];
  }
}

void SelectedInverse::scalarColumn(int j) {
  const CholmodFactorization::FactorColumns L = factorization_.factorColumns();
  const int* Lp = L.p;
  const int* Li = L.i;
  const int* Lnz = L.nz;
  const double* Lx = L.x;
  // lcol holds column j of L scattered (zero outside S_j), w the sums w_i; entries of w
  // outside S_j receive harmless garbage, which keeps the inner loop free of branches.
  double* lcol = lcol_.data();
  double* w = w_.data();
  const int p0 = Lp[j], p1 = Lp[j] + Lnz[j];
  for (int p = p0 + 1; p < p1; ++p) {
    lcol[Li[p]] = Lx[p];
    w[Li[p]] = 0.0;
  }
  // w_i = Σ_{k∈S_j} L_kj Σ_ik, reading each Σ_ik (i ≥ k) once from column k:
  // Σ_ik feeds w_i through L_kj and, for i > k, w_k through L_ij.
  for (int p = p0 + 1; p < p1; ++p) {
    const int k = Li[p];
    const double lkj = Lx[p];
    const int q0 = Lp[k], q1 = Lp[k] + Lnz[k];
    double wk = lkj * selected_[q0];  // diagonal Σ_kk
    for (int q = q0 + 1; q < q1; ++q) {
      const int i = Li[q];
      const double s = selected_[q];
      w[i] += lkj * s;
      wk += lcol[i] * s;
    }
    w[k] += wk;
  }
  double diag = 1.0 / Lx[p0];
  for (int p = p0 + 1; p < p1; ++p) {
    selected_[p] = -w[Li[p]];
    diag += Lx[p] * w[Li[p]];
  }
  selected_[p0] = diag;
  for (int p = p0 + 1; p < p1; ++p) lcol[Li[p]] = 0.0;
}

int SelectedInverse::runStart(int j, int first_position, bool* independent) const {
  const CholmodFactorization::FactorColumns L = factorization_.factorColumns();
  const int* Lp = L.p;
  const int* Li = L.i;
  const int* Lnz = L.nz;
  // Nested: column j0 − 1 holds row j0 − 1 (its diagonal), then exactly the rows of column j0.
  int j0 = j;
  while (j0 - 1 >= first_position && Lnz[j0 - 1] == Lnz[j0] + 1 &&
         std::equal(Li + Lp[j0 - 1] + 1, Li + Lp[j0 - 1] + Lnz[j0 - 1], Li + Lp[j0]))
    --j0;
  *independent = false;
  if (j0 < j || Lnz[j] < 2) return j0;
  // Independent: column j0 − 1 holds its diagonal, then exactly the rows of column j below its
  // diagonal (all after j, so no row of the run).
  while (j0 - 1 >= first_position && Lnz[j0 - 1] == Lnz[j] &&
         std::equal(Li + Lp[j0 - 1] + 1, Li + Lp[j0 - 1] + Lnz[j0 - 1], Li + Lp[j] + 1))
    --j0;
  *independent = j0 < j;
  return j0;
}

bool SelectedInverse::planRun(int j0, int nJ, bool independent, int* nR_out, std::vector<GatherCopy>& copies) {
  const std::vector<int>& perm = factorization_.permutation();
  const std::vector<int>& inverse_perm = factorization_.inversePermutation();
  const CholmodFactorization::FactorColumns L = factorization_.factorColumns();
  const int* Lp = L.p;
  const int* Li = L.i;
  const int* Lnz = L.nz;
  // Where R starts in column j0: after the run's rows (nested), or after the diagonal.
  const int r0 = Lp[j0] + (independent ? 1 : nJ);
  const int nR = Lnz[j0] - (r0 - Lp[j0]);
  if (nR <= 0) return false;
  const int* R = Li + r0;
  // R as whole variable blocks: (index in R, natural block, its first position).
  segments_.clear();
  for (int r = 0; r < nR;) {
    const int rb = column_block_[perm[R[r]]];
    const int pos = inverse_perm[block_offset_[rb]];
    if (R[r] != pos || r + block_dim_[rb] > nR || R[r + block_dim_[rb] - 1] != pos + block_dim_[rb] - 1) return false;
    segments_.push_back({r, rb, pos});
    r += block_dim_[rb];
  }
  // Σ_RR, both triangles, from the columns already computed (a block's columns share their
  // structure below it, so column t of a block starts another block's rows t entries before its
  // first column does). Down each column of Σ_RR block after block, one copy for the blocks
  // whose rows follow each other in the column of Σ too: most blocks have 3 rows, and a copy
  // per block pair made the copies plan larger than Σ (8694 of 2.9 entries on the reference
  // window) and the loop over them most of the gather.
  const std::size_t first_copy = copies.size();
  for (std::size_t s1 = 0; s1 < segments_.size(); ++s1) {
    const Segment& c = segments_[s1];
    const int dc = block_dim_[c.block];
    for (int tc = 0; tc < dc; ++tc) {
      const int ic = c.index + tc;
      for (std::size_t s2 = s1; s2 < segments_.size(); ++s2) {
        const Segment& r = segments_[s2];
        const int start = (s1 == s2) ? 0 : blockPairStart(c.block, r.block);
        if (start < 0) return false;  // the caller drops the copies appended so far
        const int tr0 = (s1 == s2) ? tc : 0;
        const GatherCopy g{Lp[c.position + tc] + (start - tc) + tr0, ic * nR + r.index + tr0, (r.index + tr0) * nR + ic,
                           block_dim_[r.block] - tr0};
        if (copies.size() > first_copy) {
          GatherCopy& last = copies.back();
          if (last.src + last.length == g.src && last.dst_col + last.length == g.dst_col &&
              last.dst_row + last.length * nR == g.dst_row) {
            last.length += g.length;
            continue;
          }
        }
        copies.push_back(g);
      }
    }
  }
  *nR_out = nR;
  return true;
}

void SelectedInverse::runStep(const InverseStep& step) {
  const CholmodFactorization::FactorColumns L = factorization_.factorColumns();
  const int* Lp = L.p;
  const double* Lx = L.x;
  const int j0 = step.j0, nJ = step.nJ, nR = step.nR;
  const bool independent = step.kind == 2;
  auto r_begin = [&](int c) { return Lp[j0 + c] + (independent ? 1 : nJ - c); };
  const std::size_t nRs = static_cast<std::size_t>(nR);
  srr_.resize(nRs * nRs);
  for (std::size_t q = step.copy_begin; q < step.copy_end; ++q) {
    const GatherCopy& g = plan_.copies[q];
    const double* src = selected_.data() + g.src;
    double* col = srr_.data() + g.dst_col;
    double* row = srr_.data() + g.dst_row;
    for (int t = 0; t < g.length; ++t) {
      col[t] = src[t];
      row[static_cast<std::size_t>(t) * nRs] = src[t];
    }
  }
  lrj_.resize(nRs * static_cast<std::size_t>(nJ));
  srj_.resize(nRs * static_cast<std::size_t>(nJ));
  Eigen::Map<Eigen::MatrixXd> Lrj(lrj_.data(), nR, nJ), Srj(srj_.data(), nR, nJ);
  for (int c = 0; c < nJ; ++c) std::memcpy(lrj_.data() + static_cast<std::size_t>(c) * nRs, Lx + r_begin(c), sizeof(double) * nRs);
  // W = Σ_RR L_RJ: a small dense product, faster by hand than by Eigen's packing (and the same
  // bits under every vector ISA).
  detail::denseProduct(srr_.data(), nR, lrj_.data(), nR, srj_.data(), nR, nR, nR, nJ);
  if (independent) {
    for (int c = 0; c < nJ; ++c) {
      const int p0 = Lp[j0 + c];
      selected_[p0] = 1.0 / Lx[p0] + Lrj.col(c).dot(Srj.col(c));
      double* out = selected_.data() + p0 + 1;
      for (int r = 0; r < nR; ++r) out[r] = -Srj(r, c);
    }
    return;
  }
  const std::size_t nJs = static_cast<std::size_t>(nJ);
  run_sigma_rj_.resize(nRs * nJs);
  run_sigma_jj_.resize(nJs * nJs);
  nestedRunInverse(j0, nJ, nR, srj_.data(), lrj_.data(), run_sigma_rj_.data(), run_sigma_jj_.data());
  for (int c = 0; c < nJ; ++c) {
    const int p0 = Lp[j0 + c];
    const double* sjj = run_sigma_jj_.data() + static_cast<std::size_t>(c) * nJs;
    for (int u = c; u < nJ; ++u) selected_[p0 + (u - c)] = sjj[u];
    const double* src = run_sigma_rj_.data() + static_cast<std::size_t>(c) * nRs;
    for (int r = 0; r < nR; ++r) selected_[p0 + (nJ - c) + r] = src[r];
  }
}

void SelectedInverse::nestedRunInverse(int j0, int nJ, int nR, const double* W, const double* lrj, double* srj,
                                            double* sjj) {
  // With U = L_JJ⁻¹ (unit lower; column c of the run holds L_JJ(c.., c) from its diagonal on):
  //   Σ_RJ = −W U,   Σ_JJ = Uᵀ M with M = D⁻¹ U − L_RJᵀ Σ_RJ,
  // as small dense products (the terms with U's zeros above its diagonal add exact zeros).
  const CholmodFactorization::FactorColumns L = factorization_.factorColumns();
  const int* Lp = L.p;
  const double* Lx = L.x;
  const std::size_t nJs = static_cast<std::size_t>(nJ), nRs = static_cast<std::size_t>(nR);
  run_u_.resize(nJs * nJs);
  run_ut_.resize(nJs * nJs);
  run_scratch_.resize(nJs * nJs);
  unitLowerInverse(Lp, Lx, j0, nJ, run_u_.data(), run_ut_.data(), run_scratch_.data());
  detail::denseProduct(W, nR, run_ut_.data(), nJ, srj, nR, nR, nJ, nJ);
  for (std::size_t q = 0; q < nRs * nJs; ++q) srj[q] = -srj[q];
  // L_RJᵀ Σ_RJ, by the small product on L_RJᵀ laid out as rows.
  lrt_.resize(nJs * nRs);
  for (std::size_t c = 0; c < nJs; ++c)
    for (std::size_t r = 0; r < nRs; ++r) lrt_[r * nJs + c] = lrj[c * nRs + r];
  jj_product_.resize(nJs * nJs);
  detail::denseProduct(lrt_.data(), nJ, srj, nR, jj_product_.data(), nJ, nJ, nR, nJ);
  run_m_.resize(nJs * nJs);
  double* M = run_m_.data();
  for (std::size_t c = 0; c < nJs; ++c)
    for (std::size_t u = 0; u < nJs; ++u)
      M[c * nJs + u] = run_ut_[c * nJs + u] / Lx[Lp[j0 + static_cast<int>(u)]] - jj_product_[c * nJs + u];
  // Σ_JJ = Uᵀ M (A(i, k) = U_ki: the row-major U read column-major), then symmetrized.
  jj_.resize(nJs * nJs);
  detail::denseProduct(run_u_.data(), nJ, M, nJ, jj_.data(), nJ, nJ, nJ, nJ);
  for (std::size_t c = 0; c < nJs; ++c)
    for (std::size_t u = c; u < nJs; ++u) sjj[c * nJs + u] = sjj[u * nJs + c] = 0.5 * (jj_[c * nJs + u] + jj_[u * nJs + c]);
}

long SelectedInverse::find(int i, int j) const {
  const int n = factorization_.dimension();
  if (!factorization_.factorized() || i < 0 || j < 0 || i >= n || j >= n) return -1;
  const std::vector<int>& inverse_perm = factorization_.inversePermutation();
  int pi = inverse_perm[i], pj = inverse_perm[j];
  if (pi < pj) std::swap(pi, pj);  // row pi ≥ column pj
  const CholmodFactorization::FactorColumns L = factorization_.factorColumns();
  const int* Lp = L.p;
  const int* Li = L.i;
  const int* Lnz = L.nz;
  const int* begin = Li + Lp[pj];
  const int* end = begin + Lnz[pj];
  const int* it = std::lower_bound(begin, end, pi);
  if (it == end || *it != pi) return -1;
  return static_cast<long>(it - Li);
}

double SelectedInverse::entry(int i, int j) const {
  requireReady();
  const std::vector<int>& inverse_perm = factorization_.inversePermutation();
  const long p = find(i, j);
  if (p >= 0 && std::min(inverse_perm[i], inverse_perm[j]) < from_)
    throw std::out_of_range("SelectedInverse: entry (" + std::to_string(i) + ", " +
                            std::to_string(j) + ") precedes the computed part of the inverse");
  if (p < 0)
    throw std::out_of_range("SelectedInverse: entry (" + std::to_string(i) + ", " +
                            std::to_string(j) + ") is outside the pattern of L");
  return selected_[p];
}

void SelectedInverse::ensureBlockStructure() const {
  if (structure_analysis_ == factorization_.analysisCount()) return;
  const std::vector<int>& perm = factorization_.permutation();
  const std::vector<int>& inverse_perm = factorization_.inversePermutation();
  block_dim_ = factorization_.analyzedBlockDims();
  const int nb = static_cast<int>(block_dim_.size());
  block_offset_.resize(nb);
  column_block_.assign(factorization_.dimension(), 0);
  for (int b = 0, offset = 0; b < nb; offset += block_dim_[b], ++b) {
    block_offset_[b] = offset;
    for (int d = 0; d < block_dim_[b]; ++d) column_block_[offset + d] = b;
  }
  const CholmodFactorization::FactorColumns L = factorization_.factorColumns();
  const int* Lp = L.p;
  const int* Li = L.i;
  const int* Lnz = L.nz;
  block_rows_.assign(nb, {});
  for (int c = 0; c < nb; ++c) {
    const int pc = inverse_perm[block_offset_[c]];
    int last = -1;
    for (int q = 0; q < Lnz[pc]; ++q) {
      const int r = column_block_[perm[Li[Lp[pc] + q]]];
      if (r != last) block_rows_[c].emplace_back(r, q);
      last = r;
    }
    std::sort(block_rows_[c].begin(), block_rows_[c].end());
  }
  // A dense table of the same, for windows small enough (nb ≤ 1024: at most 4 MB).
  block_pair_table_.clear();
  if (nb <= 1024) {
    block_pair_table_.assign(static_cast<std::size_t>(nb) * nb, -1);
    for (int c = 0; c < nb; ++c)
      for (const auto& [r, q] : block_rows_[c]) block_pair_table_[static_cast<std::size_t>(c) * nb + r] = q;
  }
  structure_analysis_ = factorization_.analysisCount();
}

void SelectedInverse::jointBlock(const int* blocks, int count, double* out) const {
  requireReady();
  ensureBlockStructure();
  const std::vector<int>& inverse_perm = factorization_.inversePermutation();
  const int* Lp = factorization_.factorColumns().p;
  int d = 0;
  for (int a = 0; a < count; ++a) d += block_dim_[blocks[a]];
  for (int a = 0, oa = 0; a < count; oa += block_dim_[blocks[a]], ++a) {
    const int ba = blocks[a], da = block_dim_[ba];
    const int pa = inverse_perm[block_offset_[ba]];
    if (pa < from_)
      throw std::out_of_range("SelectedInverse: block outside the computed part of the inverse");
    // The diagonal block: column t of the block holds rows t.. of it (lower triangle).
    for (int t = 0; t < da; ++t) {
      const double* col = selected_.data() + Lp[pa + t];
      for (int u = t; u < da; ++u) out[(oa + u) + (oa + t) * d] = col[u - t];
    }
    for (int b = a + 1, ob = oa + da; b < count; ob += block_dim_[blocks[b]], ++b) {
      const int bb = blocks[b], db = block_dim_[bb];
      const int pb = inverse_perm[block_offset_[bb]];
      // Σ_ba (rows of b, columns of a: below the diagonal of out) is stored in the columns of
      // the block eliminated first, in the rows of the other; a block's columns share their
      // structure below it, so column t of a block starts the other block's rows t entries
      // before its first column does.
      const bool a_first = pa < pb;
      const int start = a_first ? blockPairStart(ba, bb) : blockPairStart(bb, ba);
      if (start < 0) throw std::out_of_range("SelectedInverse: block pair outside the pattern of L");
      if (a_first) {
        for (int t = 0; t < da; ++t) {
          const double* col = selected_.data() + Lp[pa + t] + (start - t);  // Σ(b_u, a_t)
          for (int u = 0; u < db; ++u) out[(ob + u) + (oa + t) * d] = col[u];
        }
      } else {
        for (int t = 0; t < db; ++t) {
          const double* col = selected_.data() + Lp[pb + t] + (start - t);  // Σ(a_u, b_t)
          for (int u = 0; u < da; ++u) out[(ob + t) + (oa + u) * d] = col[u];
        }
      }
    }
  }
}

}  // namespace imgiv
