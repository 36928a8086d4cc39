#include "interleaved_kernels.h"

#include <cstddef>
#include <type_traits>

#include <Eigen/Core>

#include "imgiv/core/vector_isa.h"

#if IMGIV_HAVE_AVX_KERNELS
#include <immintrin.h>
#endif

namespace imgiv {

namespace detail {

namespace {

// ---- baseline: Eigen's packets for the fixed widths (GCC leaves the fixed-length loops scalar)

template <int K>
void ldlSolveBaseline(const int* Lp, const int* Li, const int* Lnz, const double* Lx, int n, double* Y, int k_runtime,
                      int first) {
  const int k = K > 0 ? K : k_runtime;
  const std::size_t ks = static_cast<std::size_t>(k);
  for (int j = 0; j < n; ++j) {  // L Y = P X
    const double* yj = Y + static_cast<std::size_t>(j) * ks;
    bool nonzero = false;
    for (int c = 0; c < k; ++c) nonzero |= yj[c] != 0.0;
    if (!nonzero) continue;  // y_j = 0: its updates would subtract zeros
    for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) {
      const double l = Lx[p];
      double* __restrict yi = Y + static_cast<std::size_t>(Li[p]) * ks;
      if constexpr (K > 0) {
        Eigen::Map<Eigen::Matrix<double, K, 1>> target(yi);
        target -= l * Eigen::Map<const Eigen::Matrix<double, K, 1>>(yj);
      } else {
        for (int c = 0; c < k; ++c) yi[c] -= l * yj[c];
      }
    }
  }
  for (int j = first; j < n; ++j) {  // D
    const double d = Lx[Lp[j]];
    double* yj = Y + static_cast<std::size_t>(j) * ks;
    for (int c = 0; c < k; ++c) yj[c] /= d;
  }
  for (int j = n - 1; j >= first; --j) {  // Lᵀ, from the last position down to first
    double* yj = Y + static_cast<std::size_t>(j) * ks;
    if constexpr (K > 0) {
      Eigen::Matrix<double, K, 1> acc = Eigen::Map<const Eigen::Matrix<double, K, 1>>(yj);
      for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p)
        acc -= Lx[p] * Eigen::Map<const Eigen::Matrix<double, K, 1>>(Y + static_cast<std::size_t>(Li[p]) * ks);
      Eigen::Map<Eigen::Matrix<double, K, 1>> out(yj);
      out = acc;
    } else {
      for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) {
        const double l = Lx[p];
        const double* __restrict yi = Y + static_cast<std::size_t>(Li[p]) * ks;
        for (int c = 0; c < k; ++c) yj[c] -= l * yi[c];
      }
    }
  }
}

template <int K>
void addBlockBaseline(const double* A, int m, int d, const double* X, double* Y, int k_runtime) {
  const int k = K > 0 ? K : k_runtime;
  for (int c = 0; c < d; ++c, A += m) {
    const double* __restrict xc = X + static_cast<std::size_t>(c) * k;
    for (int r = 0; r < m; ++r) {
      double* __restrict yr = Y + static_cast<std::size_t>(r) * k;
      const double a = A[r];
      if constexpr (K > 0) {
        Eigen::Map<Eigen::Matrix<double, K, 1>> target(yr);
        target += a * Eigen::Map<const Eigen::Matrix<double, K, 1>>(xc);
      } else {
        for (int j = 0; j < k; ++j) yr[j] += a * xc[j];
      }
    }
  }
}

// As addFewRowsAvx below: a factor of one or two rows with its sums in registers.
template <int K, int M>
void addFewRowsBaseline(const Eigen::MatrixXd* A, const int* blocks, int count, const int* block_offset,
                        const int* block_dim, const double* X, double* Y) {
  using Row = Eigen::Matrix<double, K, 1>;
  Row y[M];
  for (int r = 0; r < M; ++r) y[r] = Eigen::Map<const Row>(Y + static_cast<std::size_t>(r) * K);
  for (int a = 0; a < count; ++a) {
    const double* Aa = A[a].data();
    const double* Xa = X + static_cast<std::size_t>(block_offset[blocks[a]]) * K;
    for (int c = 0; c < block_dim[blocks[a]]; ++c, Aa += M) {
      const Eigen::Map<const Row> x(Xa + static_cast<std::size_t>(c) * K);
      for (int r = 0; r < M; ++r) y[r] += Aa[r] * x;
    }
  }
  for (int r = 0; r < M; ++r) Eigen::Map<Row>(Y + static_cast<std::size_t>(r) * K) = y[r];
}

template <int K>
void addFactorBaseline(const Eigen::MatrixXd* A, const int* blocks, int count, int m, const int* block_offset,
                       const int* block_dim, const double* X, double* Y, int k) {
  if constexpr (K > 0) {
    if (m == 1) return addFewRowsBaseline<K, 1>(A, blocks, count, block_offset, block_dim, X, Y);
    if (m == 2) return addFewRowsBaseline<K, 2>(A, blocks, count, block_offset, block_dim, X, Y);
  }
  for (int a = 0; a < count; ++a)
    addBlockBaseline<K>(A[a].data(), m, block_dim[blocks[a]], X + static_cast<std::size_t>(block_offset[blocks[a]]) * k,
                        Y, k);
}

#if IMGIV_HAVE_AVX_KERNELS
// ---- AVX: K/4 registers of four; every lane computes what the baseline computes for its
// entry (a product rounded, then a difference or sum rounded: no contraction into FMA).

#define IMGIV_AVX __attribute__((target("avx")))

template <int K>
IMGIV_AVX void ldlSolveAvx(const int* Lp, const int* Li, const int* Lnz, const double* Lx, int n, double* Y,
                           int first) {
  static_assert(K % 4 == 0);
  constexpr int V = K / 4;
  constexpr std::size_t ks = K;
  for (int j = 0; j < n; ++j) {
    const double* yj = Y + static_cast<std::size_t>(j) * ks;
    __m256d x[V];
    __m256d any = _mm256_setzero_pd();
    for (int v = 0; v < V; ++v) {
      x[v] = _mm256_loadu_pd(yj + 4 * v);
      any = _mm256_or_pd(any, _mm256_cmp_pd(x[v], _mm256_setzero_pd(), _CMP_NEQ_UQ));  // NaN counts as nonzero
    }
    if (_mm256_movemask_pd(any) == 0) continue;
    for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) {
      const __m256d l = _mm256_set1_pd(Lx[p]);
      double* yi = Y + static_cast<std::size_t>(Li[p]) * ks;
      for (int v = 0; v < V; ++v)
        _mm256_storeu_pd(yi + 4 * v, _mm256_sub_pd(_mm256_loadu_pd(yi + 4 * v), _mm256_mul_pd(l, x[v])));
    }
  }
  for (int j = first; j < n; ++j) {
    const __m256d d = _mm256_set1_pd(Lx[Lp[j]]);
    double* yj = Y + static_cast<std::size_t>(j) * ks;
    for (int v = 0; v < V; ++v) _mm256_storeu_pd(yj + 4 * v, _mm256_div_pd(_mm256_loadu_pd(yj + 4 * v), d));
  }
  for (int j = n - 1; j >= first; --j) {
    double* yj = Y + static_cast<std::size_t>(j) * ks;
    __m256d acc[V];
    for (int v = 0; v < V; ++v) acc[v] = _mm256_loadu_pd(yj + 4 * v);
    for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) {
      const __m256d l = _mm256_set1_pd(Lx[p]);
      const double* yi = Y + static_cast<std::size_t>(Li[p]) * ks;
      for (int v = 0; v < V; ++v) acc[v] = _mm256_sub_pd(acc[v], _mm256_mul_pd(l, _mm256_loadu_pd(yi + 4 * v)));
    }
    for (int v = 0; v < V; ++v) _mm256_storeu_pd(yj + 4 * v, acc[v]);
  }
}

template <int K>
IMGIV_AVX void addBlockAvx(const double* A, int m, int d, const double* X, double* Y) {
  static_assert(K % 4 == 0);
  constexpr int V = K / 4;
  for (int c = 0; c < d; ++c, A += m) {
    const double* xc = X + static_cast<std::size_t>(c) * K;
    __m256d x[V];
    for (int v = 0; v < V; ++v) x[v] = _mm256_loadu_pd(xc + 4 * v);
    for (int r = 0; r < m; ++r) {
      double* yr = Y + static_cast<std::size_t>(r) * K;
      const __m256d a = _mm256_set1_pd(A[r]);
      for (int v = 0; v < V; ++v)
        _mm256_storeu_pd(yr + 4 * v, _mm256_add_pd(_mm256_loadu_pd(yr + 4 * v), _mm256_mul_pd(a, x[v])));
    }
  }
}

// Factors of one or two rows (vision, pseudoranges): each row's K sums held in registers over
// all the factor's columns, instead of stored and reloaded per column (a chain through memory).
// The same additions in the same order.
template <int K, int M>
IMGIV_AVX void addFewRowsAvx(const Eigen::MatrixXd* A, const int* blocks, int count, const int* block_offset,
                             const int* block_dim, const double* X, double* Y) {
  constexpr int V = K / 4;
  __m256d y[M][V];
  for (int r = 0; r < M; ++r)
    for (int v = 0; v < V; ++v) y[r][v] = _mm256_loadu_pd(Y + static_cast<std::size_t>(r) * K + 4 * v);
  for (int a = 0; a < count; ++a) {
    const double* Aa = A[a].data();
    const double* Xa = X + static_cast<std::size_t>(block_offset[blocks[a]]) * K;
    for (int c = 0; c < block_dim[blocks[a]]; ++c, Aa += M) {
      const double* xc = Xa + static_cast<std::size_t>(c) * K;
      for (int v = 0; v < V; ++v) {
        const __m256d x = _mm256_loadu_pd(xc + 4 * v);
        for (int r = 0; r < M; ++r) y[r][v] = _mm256_add_pd(y[r][v], _mm256_mul_pd(_mm256_set1_pd(Aa[r]), x));
      }
    }
  }
  for (int r = 0; r < M; ++r)
    for (int v = 0; v < V; ++v) _mm256_storeu_pd(Y + static_cast<std::size_t>(r) * K + 4 * v, y[r][v]);
}

template <int K>
IMGIV_AVX void addFactorAvx(const Eigen::MatrixXd* A, const int* blocks, int count, int m, const int* block_offset,
                            const int* block_dim, const double* X, double* Y) {
  if (m == 1) return addFewRowsAvx<K, 1>(A, blocks, count, block_offset, block_dim, X, Y);
  if (m == 2) return addFewRowsAvx<K, 2>(A, blocks, count, block_offset, block_dim, X, Y);
  for (int a = 0; a < count; ++a)
    addBlockAvx<K>(A[a].data(), m, block_dim[blocks[a]], X + static_cast<std::size_t>(block_offset[blocks[a]]) * K, Y);
}

#undef IMGIV_AVX

// ---- AVX-512: K = 8·V + 4·Q lanes as V registers of eight and Q (0 or 1) of four; every lane
// computes what the baseline computes for its entry. target("avx512f") lets GCC contract a
// product and a sum into an FMA: this file is compiled with -ffp-contract=off (core's
// CMakeLists), which the tests of bit-identity between the ISAs check.

#define IMGIV_AVX512 __attribute__((target("avx512f")))

template <int K>
IMGIV_AVX512 void ldlSolveAvx512(const int* Lp, const int* Li, const int* Lnz, const double* Lx, int n, double* Y,
                                 int first) {
  static_assert(K % 4 == 0 && K >= 8);
  constexpr int V = K / 8;
  constexpr int Q = (K % 8) / 4;
  constexpr std::size_t ks = K;
  for (int j = 0; j < n; ++j) {
    const double* yj = Y + static_cast<std::size_t>(j) * ks;
    __m512d x[V];
    __m256d xq[Q > 0 ? Q : 1];
    __mmask8 any = 0;
    for (int v = 0; v < V; ++v) {
      x[v] = _mm512_loadu_pd(yj + 8 * v);
      any |= _mm512_cmp_pd_mask(x[v], _mm512_setzero_pd(), _CMP_NEQ_UQ);  // NaN counts as nonzero
    }
    if constexpr (Q > 0) {
      xq[0] = _mm256_loadu_pd(yj + 8 * V);
      any |= static_cast<__mmask8>(_mm256_movemask_pd(_mm256_cmp_pd(xq[0], _mm256_setzero_pd(), _CMP_NEQ_UQ)));
    }
    if (any == 0) continue;
    for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) {
      const __m512d l = _mm512_set1_pd(Lx[p]);
      double* yi = Y + static_cast<std::size_t>(Li[p]) * ks;
      for (int v = 0; v < V; ++v)
        _mm512_storeu_pd(yi + 8 * v, _mm512_sub_pd(_mm512_loadu_pd(yi + 8 * v), _mm512_mul_pd(l, x[v])));
      if constexpr (Q > 0)
        _mm256_storeu_pd(yi + 8 * V,
                         _mm256_sub_pd(_mm256_loadu_pd(yi + 8 * V), _mm256_mul_pd(_mm256_set1_pd(Lx[p]), xq[0])));
    }
  }
  for (int j = first; j < n; ++j) {
    const __m512d d = _mm512_set1_pd(Lx[Lp[j]]);
    double* yj = Y + static_cast<std::size_t>(j) * ks;
    for (int v = 0; v < V; ++v) _mm512_storeu_pd(yj + 8 * v, _mm512_div_pd(_mm512_loadu_pd(yj + 8 * v), d));
    if constexpr (Q > 0)
      _mm256_storeu_pd(yj + 8 * V, _mm256_div_pd(_mm256_loadu_pd(yj + 8 * V), _mm256_set1_pd(Lx[Lp[j]])));
  }
  for (int j = n - 1; j >= first; --j) {
    double* yj = Y + static_cast<std::size_t>(j) * ks;
    __m512d acc[V];
    __m256d accq[Q > 0 ? Q : 1];
    for (int v = 0; v < V; ++v) acc[v] = _mm512_loadu_pd(yj + 8 * v);
    if constexpr (Q > 0) accq[0] = _mm256_loadu_pd(yj + 8 * V);
    for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) {
      const __m512d l = _mm512_set1_pd(Lx[p]);
      const double* yi = Y + static_cast<std::size_t>(Li[p]) * ks;
      for (int v = 0; v < V; ++v) acc[v] = _mm512_sub_pd(acc[v], _mm512_mul_pd(l, _mm512_loadu_pd(yi + 8 * v)));
      if constexpr (Q > 0)
        accq[0] = _mm256_sub_pd(accq[0], _mm256_mul_pd(_mm256_set1_pd(Lx[p]), _mm256_loadu_pd(yi + 8 * V)));
    }
    for (int v = 0; v < V; ++v) _mm512_storeu_pd(yj + 8 * v, acc[v]);
    if constexpr (Q > 0) _mm256_storeu_pd(yj + 8 * V, accq[0]);
  }
}

template <int K>
IMGIV_AVX512 void addBlockAvx512(const double* A, int m, int d, const double* X, double* Y) {
  constexpr int V = K / 8;
  constexpr int Q = (K % 8) / 4;
  for (int c = 0; c < d; ++c, A += m) {
    const double* xc = X + static_cast<std::size_t>(c) * K;
    __m512d x[V];
    __m256d xq[Q > 0 ? Q : 1];
    for (int v = 0; v < V; ++v) x[v] = _mm512_loadu_pd(xc + 8 * v);
    if constexpr (Q > 0) xq[0] = _mm256_loadu_pd(xc + 8 * V);
    for (int r = 0; r < m; ++r) {
      double* yr = Y + static_cast<std::size_t>(r) * K;
      const __m512d a = _mm512_set1_pd(A[r]);
      for (int v = 0; v < V; ++v)
        _mm512_storeu_pd(yr + 8 * v, _mm512_add_pd(_mm512_loadu_pd(yr + 8 * v), _mm512_mul_pd(a, x[v])));
      if constexpr (Q > 0)
        _mm256_storeu_pd(yr + 8 * V,
                         _mm256_add_pd(_mm256_loadu_pd(yr + 8 * V), _mm256_mul_pd(_mm256_set1_pd(A[r]), xq[0])));
    }
  }
}

template <int K, int M>
IMGIV_AVX512 void addFewRowsAvx512(const Eigen::MatrixXd* A, const int* blocks, int count, const int* block_offset,
                                   const int* block_dim, const double* X, double* Y) {
  constexpr int V = K / 8;
  constexpr int Q = (K % 8) / 4;
  __m512d y[M][V];
  __m256d yq[M][Q > 0 ? Q : 1];
  for (int r = 0; r < M; ++r) {
    for (int v = 0; v < V; ++v) y[r][v] = _mm512_loadu_pd(Y + static_cast<std::size_t>(r) * K + 8 * v);
    if constexpr (Q > 0) yq[r][0] = _mm256_loadu_pd(Y + static_cast<std::size_t>(r) * K + 8 * V);
  }
  for (int a = 0; a < count; ++a) {
    const double* Aa = A[a].data();
    const double* Xa = X + static_cast<std::size_t>(block_offset[blocks[a]]) * K;
    for (int c = 0; c < block_dim[blocks[a]]; ++c, Aa += M) {
      const double* xc = Xa + static_cast<std::size_t>(c) * K;
      for (int v = 0; v < V; ++v) {
        const __m512d x = _mm512_loadu_pd(xc + 8 * v);
        for (int r = 0; r < M; ++r) y[r][v] = _mm512_add_pd(y[r][v], _mm512_mul_pd(_mm512_set1_pd(Aa[r]), x));
      }
      if constexpr (Q > 0) {
        const __m256d x = _mm256_loadu_pd(xc + 8 * V);
        for (int r = 0; r < M; ++r) yq[r][0] = _mm256_add_pd(yq[r][0], _mm256_mul_pd(_mm256_set1_pd(Aa[r]), x));
      }
    }
  }
  for (int r = 0; r < M; ++r) {
    for (int v = 0; v < V; ++v) _mm512_storeu_pd(Y + static_cast<std::size_t>(r) * K + 8 * v, y[r][v]);
    if constexpr (Q > 0) _mm256_storeu_pd(Y + static_cast<std::size_t>(r) * K + 8 * V, yq[r][0]);
  }
}

template <int K>
IMGIV_AVX512 void addFactorAvx512(const Eigen::MatrixXd* A, const int* blocks, int count, int m,
                                  const int* block_offset, const int* block_dim, const double* X, double* Y) {
  if (m == 1) return addFewRowsAvx512<K, 1>(A, blocks, count, block_offset, block_dim, X, Y);
  if (m == 2) return addFewRowsAvx512<K, 2>(A, blocks, count, block_offset, block_dim, X, Y);
  for (int a = 0; a < count; ++a)
    addBlockAvx512<K>(A[a].data(), m, block_dim[blocks[a]],
                      X + static_cast<std::size_t>(block_offset[blocks[a]]) * K, Y);
}

#undef IMGIV_AVX512
#endif

// f(std::integral_constant<int, K>) for the widths the kernels are specialized for (3: the hat
// rows' A X; 4, 8, 12, 16, 32: fault chunks and hat rows with residuals), K = 0 for the others.
template <typename F>
void withWidth(int k, F&& f) {
  switch (k) {
    case 3: return f(std::integral_constant<int, 3>{});
    case 4: return f(std::integral_constant<int, 4>{});
    case 8: return f(std::integral_constant<int, 8>{});
    case 12: return f(std::integral_constant<int, 12>{});
    case 16: return f(std::integral_constant<int, 16>{});
    case 32: return f(std::integral_constant<int, 32>{});
    default: return f(std::integral_constant<int, 0>{});
  }
}

}  // namespace

void interleavedLdlSolve(const int* Lp, const int* Li, const int* Lnz, const double* Lx, int n, double* Y, int k,
                         int first) {
  withWidth(k, [&](auto width) {
    constexpr int K = decltype(width)::value;
#if IMGIV_HAVE_AVX_KERNELS
    if constexpr (K % 4 == 0 && K >= 8)
      if (vectorIsa() == VectorIsa::kAvx512) return ldlSolveAvx512<K>(Lp, Li, Lnz, Lx, n, Y, first);
    if constexpr (K % 4 == 0 && K > 0)
      if (vectorIsa() >= VectorIsa::kAvx) return ldlSolveAvx<K>(Lp, Li, Lnz, Lx, n, Y, first);
#endif
    ldlSolveBaseline<K>(Lp, Li, Lnz, Lx, n, Y, k, first);
  });
}

void addFactorTimesInterleaved(const Eigen::MatrixXd* A, const int* blocks, int count, int m, const int* block_offset,
                               const int* block_dim, const double* X, double* Y, int k) {
  withWidth(k, [&](auto width) {
    constexpr int K = decltype(width)::value;
#if IMGIV_HAVE_AVX_KERNELS
    if constexpr (K % 4 == 0 && K >= 8)
      if (vectorIsa() == VectorIsa::kAvx512)
        return addFactorAvx512<K>(A, blocks, count, m, block_offset, block_dim, X, Y);
    if constexpr (K % 4 == 0 && K > 0)
      if (vectorIsa() >= VectorIsa::kAvx) return addFactorAvx<K>(A, blocks, count, m, block_offset, block_dim, X, Y);
#endif
    addFactorBaseline<K>(A, blocks, count, m, block_offset, block_dim, X, Y, k);
  });
}

}  // namespace detail
}  // namespace imgiv
