#include "dense_product_kernels.h"

#include <cstddef>

#include "imgiv/core/vector_isa.h"

#include <emmintrin.h>  // SSE2: part of x86-64, the baseline
#if IMGIV_HAVE_AVX_KERNELS
#include <immintrin.h>
#endif

namespace imgiv::detail {

namespace {

// One entry the plain way: what every lane of the kernels below computes for its entry.
inline double entry(const double* S, const double* B, int n, int i, int j) {
  double acc = 0.0;
  const double* b = B + static_cast<std::size_t>(j) * n;
  for (int k = 0; k < n; ++k) acc += S[static_cast<std::size_t>(k) * n + i] * b[k];
  return acc;
}

// ---- baseline (SSE2): tiles of 4 rows × 4 columns, two registers of two per column.
void denseProductBaseline(const double* S, const double* B, double* C, int n, int m) {
  const std::size_t ns = static_cast<std::size_t>(n);
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    int j = 0;
    for (; j + 4 <= m; j += 4) {
      __m128d c[4][2];
      for (auto& col : c) col[0] = col[1] = _mm_setzero_pd();
      for (int k = 0; k < n; ++k) {
        const double* s = S + static_cast<std::size_t>(k) * ns + i;
        const __m128d a0 = _mm_loadu_pd(s), a1 = _mm_loadu_pd(s + 2);
        for (int t = 0; t < 4; ++t) {
          const __m128d b = _mm_set1_pd(B[static_cast<std::size_t>(j + t) * ns + k]);
          c[t][0] = _mm_add_pd(c[t][0], _mm_mul_pd(a0, b));
          c[t][1] = _mm_add_pd(c[t][1], _mm_mul_pd(a1, b));
        }
      }
      for (int t = 0; t < 4; ++t) {
        double* out = C + static_cast<std::size_t>(j + t) * ns + i;
        _mm_storeu_pd(out, c[t][0]);
        _mm_storeu_pd(out + 2, c[t][1]);
      }
    }
    for (; j < m; ++j)
      for (int r = i; r < i + 4; ++r) C[static_cast<std::size_t>(j) * ns + r] = entry(S, B, n, r, j);
  }
  for (; i < n; ++i)
    for (int j = 0; j < m; ++j) C[static_cast<std::size_t>(j) * ns + i] = entry(S, B, n, i, j);
}

#if IMGIV_HAVE_AVX_KERNELS
// ---- AVX: tiles of 8 rows × 4 columns, two registers of four per column (eight accumulators).
#define IMGIV_AVX __attribute__((target("avx")))

IMGIV_AVX void denseProductAvx(const double* S, const double* B, double* C, int n, int m) {
  const std::size_t ns = static_cast<std::size_t>(n);
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    int j = 0;
    for (; j + 4 <= m; j += 4) {
      __m256d c[4][2];
      for (auto& col : c) col[0] = col[1] = _mm256_setzero_pd();
      for (int k = 0; k < n; ++k) {
        const double* s = S + static_cast<std::size_t>(k) * ns + i;
        const __m256d a0 = _mm256_loadu_pd(s), a1 = _mm256_loadu_pd(s + 4);
        for (int t = 0; t < 4; ++t) {
          const __m256d b = _mm256_broadcast_sd(B + static_cast<std::size_t>(j + t) * ns + k);
          c[t][0] = _mm256_add_pd(c[t][0], _mm256_mul_pd(a0, b));
          c[t][1] = _mm256_add_pd(c[t][1], _mm256_mul_pd(a1, b));
        }
      }
      for (int t = 0; t < 4; ++t) {
        double* out = C + static_cast<std::size_t>(j + t) * ns + i;
        _mm256_storeu_pd(out, c[t][0]);
        _mm256_storeu_pd(out + 4, c[t][1]);
      }
    }
    for (; j < m; ++j) {  // one column: two registers
      __m256d c0 = _mm256_setzero_pd(), c1 = c0;
      const double* b = B + static_cast<std::size_t>(j) * ns;
      for (int k = 0; k < n; ++k) {
        const double* s = S + static_cast<std::size_t>(k) * ns + i;
        const __m256d bk = _mm256_broadcast_sd(b + k);
        c0 = _mm256_add_pd(c0, _mm256_mul_pd(_mm256_loadu_pd(s), bk));
        c1 = _mm256_add_pd(c1, _mm256_mul_pd(_mm256_loadu_pd(s + 4), bk));
      }
      double* out = C + static_cast<std::size_t>(j) * ns + i;
      _mm256_storeu_pd(out, c0);
      _mm256_storeu_pd(out + 4, c1);
    }
  }
  for (; i < n; ++i)
    for (int j = 0; j < m; ++j) C[static_cast<std::size_t>(j) * ns + i] = entry(S, B, n, i, j);
}
#endif

}  // namespace

void denseProduct(const double* S, const double* B, double* C, int n, int m) {
#if IMGIV_HAVE_AVX_KERNELS
  if (vectorIsa() == VectorIsa::kAvx) return denseProductAvx(S, B, C, n, m);
#endif
  denseProductBaseline(S, B, C, n, m);
}

}  // namespace imgiv::detail
