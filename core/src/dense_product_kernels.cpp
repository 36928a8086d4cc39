#include "dense_product_kernels.h"

#include <cstddef>

#include "imgiv/core/vector_isa.h"

#if defined(__SSE2__)  // part of x86-64: the baseline there
#include <emmintrin.h>
#define IMGIV_HAVE_SSE2_KERNEL 1
#else
#define IMGIV_HAVE_SSE2_KERNEL 0
#endif
#if IMGIV_HAVE_AVX_KERNELS
#include <immintrin.h>
#endif

namespace imgiv::detail {

namespace {

struct Operands {
  const double* A;
  std::size_t lda;
  const double* B;
  std::size_t ldb;
  double* C;
  std::size_t ldc;
  int inner;
};

// Rows [i0, rows) one entry at a time: what every lane of the tiles below computes.
inline void singleRows(const Operands& o, int i0, int rows, int cols) {
  for (int i = i0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      double acc = 0.0;
      const double* b = o.B + static_cast<std::size_t>(j) * o.ldb;
      for (int k = 0; k < o.inner; ++k) acc += o.A[static_cast<std::size_t>(k) * o.lda + i] * b[k];
      o.C[static_cast<std::size_t>(j) * o.ldc + i] = acc;
    }
}

#if IMGIV_HAVE_SSE2_KERNEL
// The products of rows [i, i + R·lanes) and columns [j, j + N): R registers of `lanes` per
// column, N columns; every lane sums its entry's products in order, from zero.
template <class Vec, int R, int N>
inline void tile(const Operands& o, int i, int j) {
  typename Vec::type c[N][R];
  for (auto& col : c)
    for (auto& reg : col) reg = Vec::zero();
  for (int k = 0; k < o.inner; ++k) {
    const double* a = o.A + static_cast<std::size_t>(k) * o.lda + i;
    typename Vec::type ak[R];
    for (int r = 0; r < R; ++r) ak[r] = Vec::load(a + r * Vec::lanes);
    for (int t = 0; t < N; ++t) {
      const typename Vec::type b = Vec::broadcast(o.B + static_cast<std::size_t>(j + t) * o.ldb + k);
      for (int r = 0; r < R; ++r) c[t][r] = Vec::add(c[t][r], Vec::mul(ak[r], b));
    }
  }
  for (int t = 0; t < N; ++t)
    for (int r = 0; r < R; ++r) Vec::store(o.C + static_cast<std::size_t>(j + t) * o.ldc + i + r * Vec::lanes, c[t][r]);
}

// Rows [i, i + R·lanes) of every column: tiles of four columns, then one at a time.
template <class Vec, int R>
inline void rowPanel(const Operands& o, int i, int cols) {
  int j = 0;
  for (; j + 4 <= cols; j += 4) tile<Vec, R, 4>(o, i, j);
  for (; j < cols; ++j) tile<Vec, R, 1>(o, i, j);
}

// Panels of 2·lanes rows, then of lanes rows, then single rows.
template <class Vec>
inline void product(const Operands& o, int rows, int cols) {
  int i = 0;
  for (; i + 2 * Vec::lanes <= rows; i += 2 * Vec::lanes) rowPanel<Vec, 2>(o, i, cols);
  for (; i + Vec::lanes <= rows; i += Vec::lanes) rowPanel<Vec, 1>(o, i, cols);
  singleRows(o, i, rows, cols);
}

struct Sse2 {
  using type = __m128d;
  static constexpr int lanes = 2;
  static type zero() { return _mm_setzero_pd(); }
  static type load(const double* p) { return _mm_loadu_pd(p); }
  static type broadcast(const double* p) { return _mm_set1_pd(*p); }
  static type add(type a, type b) { return _mm_add_pd(a, b); }
  static type mul(type a, type b) { return _mm_mul_pd(a, b); }
  static void store(double* p, type v) { _mm_storeu_pd(p, v); }
};

#endif

void denseProductBaseline(const Operands& o, int rows, int cols) {
#if IMGIV_HAVE_SSE2_KERNEL
  product<Sse2>(o, rows, cols);
#else
  singleRows(o, 0, rows, cols);
#endif
}

#if IMGIV_HAVE_AVX_KERNELS
// ---- AVX: the same tiles with registers of four (GCC does not inline across target
// attributes, so they are written out here rather than instantiated from the templates above).
#define IMGIV_AVX __attribute__((target("avx")))

template <int R, int N>
IMGIV_AVX inline void tileAvx(const Operands& o, int i, int j) {
  __m256d c[N][R];
  for (auto& col : c)
    for (auto& reg : col) reg = _mm256_setzero_pd();
  for (int k = 0; k < o.inner; ++k) {
    const double* a = o.A + static_cast<std::size_t>(k) * o.lda + i;
    __m256d ak[R];
    for (int r = 0; r < R; ++r) ak[r] = _mm256_loadu_pd(a + 4 * r);
    for (int t = 0; t < N; ++t) {
      const __m256d b = _mm256_broadcast_sd(o.B + static_cast<std::size_t>(j + t) * o.ldb + k);
      for (int r = 0; r < R; ++r) c[t][r] = _mm256_add_pd(c[t][r], _mm256_mul_pd(ak[r], b));
    }
  }
  for (int t = 0; t < N; ++t)
    for (int r = 0; r < R; ++r) _mm256_storeu_pd(o.C + static_cast<std::size_t>(j + t) * o.ldc + i + 4 * r, c[t][r]);
}

template <int R>
IMGIV_AVX inline void rowPanelAvx(const Operands& o, int i, int cols) {
  int j = 0;
  for (; j + 4 <= cols; j += 4) tileAvx<R, 4>(o, i, j);
  for (; j < cols; ++j) tileAvx<R, 1>(o, i, j);
}

// Panels of eight and four rows, then the rows left (fewer than four) as the baseline does
// them: the same sums either way.
IMGIV_AVX void denseProductAvx(const Operands& o, int rows, int cols) {
  int i = 0;
  for (; i + 8 <= rows; i += 8) rowPanelAvx<2>(o, i, cols);
  for (; i + 4 <= rows; i += 4) rowPanelAvx<1>(o, i, cols);
  if (i < rows) {
    _mm256_zeroupper();  // before the legacy-SSE code below
    const Operands rest{o.A + i, o.lda, o.B, o.ldb, o.C + i, o.ldc, o.inner};
    denseProductBaseline(rest, rows - i, cols);
  }
}

// ---- AVX-512: tiles of registers of eight, then the AVX version for the rows left (fewer
// than eight). -ffp-contract=off (core's CMakeLists) keeps target("avx512f") from fusing the
// products and sums into FMAs.
#define IMGIV_AVX512 __attribute__((target("avx512f")))

template <int R, int N>
IMGIV_AVX512 inline void tileAvx512(const Operands& o, int i, int j) {
  __m512d c[N][R];
  for (auto& col : c)
    for (auto& reg : col) reg = _mm512_setzero_pd();
  for (int k = 0; k < o.inner; ++k) {
    const double* a = o.A + static_cast<std::size_t>(k) * o.lda + i;
    __m512d ak[R];
    for (int r = 0; r < R; ++r) ak[r] = _mm512_loadu_pd(a + 8 * r);
    for (int t = 0; t < N; ++t) {
      const __m512d b = _mm512_set1_pd(o.B[static_cast<std::size_t>(j + t) * o.ldb + k]);
      for (int r = 0; r < R; ++r) c[t][r] = _mm512_add_pd(c[t][r], _mm512_mul_pd(ak[r], b));
    }
  }
  for (int t = 0; t < N; ++t)
    for (int r = 0; r < R; ++r) _mm512_storeu_pd(o.C + static_cast<std::size_t>(j + t) * o.ldc + i + 8 * r, c[t][r]);
}

template <int R>
IMGIV_AVX512 inline void rowPanelAvx512(const Operands& o, int i, int cols) {
  int j = 0;
  for (; j + 4 <= cols; j += 4) tileAvx512<R, 4>(o, i, j);
  for (; j < cols; ++j) tileAvx512<R, 1>(o, i, j);
}

IMGIV_AVX512 void denseProductAvx512(const Operands& o, int rows, int cols) {
  int i = 0;
  for (; i + 16 <= rows; i += 16) rowPanelAvx512<2>(o, i, cols);
  for (; i + 8 <= rows; i += 8) rowPanelAvx512<1>(o, i, cols);
  if (i < rows) {
    const Operands rest{o.A + i, o.lda, o.B, o.ldb, o.C + i, o.ldc, o.inner};
    denseProductAvx(rest, rows - i, cols);
  }
}
#undef IMGIV_AVX512
#endif

}  // namespace

void denseProduct(const double* A, int lda, const double* B, int ldb, double* C, int ldc, int rows, int inner,
                  int cols) {
  const Operands o{A, static_cast<std::size_t>(lda), B, static_cast<std::size_t>(ldb), C, static_cast<std::size_t>(ldc),
                   inner};
#if IMGIV_HAVE_AVX_KERNELS
  if (vectorIsa() == VectorIsa::kAvx512) return denseProductAvx512(o, rows, cols);
  if (vectorIsa() == VectorIsa::kAvx) return denseProductAvx(o, rows, cols);
#endif
  denseProductBaseline(o, rows, cols);
}

}  // namespace imgiv::detail
