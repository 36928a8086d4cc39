#pragma once
// The kernels behind CholmodFactorization::solveInterleavedInPlace and
// SparseLinearSystem::addFactorJacobianTimesInterleaved, for k right-hand sides interleaved
// (entry c of column j at [j k + c]), dispatched on vectorIsa(). Widths 4, 8, 12, 16 and 32 have
// AVX kernels; they and 3 have baseline ones with k fixed at compile time; the others run a
// plain loop.
#include <Eigen/Core>

// The AVX kernels exist for x86-64 with GCC's or Clang's target attributes.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define IMGIV_HAVE_AVX_KERNELS 1
#else
#define IMGIV_HAVE_AVX_KERNELS 0
#endif

namespace imgiv::detail {

/// The three passes of L D Lᵀ x = b over CHOLMOD's simplicial columns (Lp, Li, Lnz, Lx; unit
/// diagonal below D) on Y, the permuted right-hand sides: the forward pass skips the columns
/// whose k values are all zero, and the diagonal and backward passes stop at position first.
void interleavedLdlSolve(const int* Lp, const int* Li, const int* Lnz, const double* Lx, int n, double* Y, int k,
                         int first);

/// Y += A X for one factor of m rows: A[a] its column-major m × block_dim[blocks[a]] block on
/// the unknowns from block_offset[blocks[a]], X: k per unknown, Y: k per row of the factor.
/// Each entry of Y receives the products block by block, column by column (the sums of k
/// separate passes).
void addFactorTimesInterleaved(const Eigen::MatrixXd* A, const int* blocks, int count, int m, const int* block_offset,
                               const int* block_dim, const double* X, double* Y, int k);

}  // namespace imgiv::detail
