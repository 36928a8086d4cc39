#pragma once
// Small dense products where Eigen's blocked ones spend as much on packing as on arithmetic:
// the selected inverse's runs (W = Σ_RR L_RJ, a few dozen rows and columns) and the integrity
// layer's within-factor residual sensitivities (A_F Σ_FF A_Fᵀ of an IMU interval). Dispatched
// on vectorIsa(); both versions give the same bits (see denseProduct).
#include "interleaved_kernels.h"  // IMGIV_HAVE_AVX_KERNELS

namespace imgiv::detail {

/// C = A B for A rows × inner, B inner × cols and C rows × cols, column-major with leading
/// dimensions lda, ldb, ldc (C must not overlap A or B). Every entry is the sum over
/// k = 0 … inner−1 in increasing order of the rounded products A_ik B_kj, from 0, with no
/// contraction into FMA: the baseline (two lanes) and the AVX version (four) agree bit for bit,
/// whatever the tiling.
void denseProduct(const double* A, int lda, const double* B, int ldb, double* C, int ldc, int rows, int inner,
                  int cols);

}  // namespace imgiv::detail
