#pragma once
// The dense product inside the selected inverse's runs (CholmodFactorization::selectedInverseRun):
// W = Σ_RR L_RJ for a gathered Σ_RR of a few dozen rows and a run of a few dozen columns, where
// Eigen's blocked products spend as much on packing as on arithmetic. Dispatched on vectorIsa();
// both versions give the same bits (see denseProduct).
#include "interleaved_kernels.h"  // IMGIV_HAVE_AVX_KERNELS

namespace imgiv::detail {

/// C = S B with S n × n, B and C n × m, all column-major with leading dimension n. Every entry
/// is the sum over k = 0 … n−1 in increasing order of the rounded products S_ik B_kj, from 0,
/// with no contraction into FMA: the baseline (two lanes) and the AVX version (four) agree bit
/// for bit, whatever the blocking.
void denseProduct(const double* S, const double* B, double* C, int n, int m);

}  // namespace imgiv::detail
