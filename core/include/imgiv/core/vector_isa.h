#pragma once
// Which vector instructions the interleaved kernels (the many-right-hand-side solve of
// CholmodFactorization and the Jacobian products of SparseLinearSystem) run with. They are
// chosen at run time, so that one generic x86-64 build (Debian's) uses 256-bit AVX or 512-bit
// AVX-512 on the CPUs that have them. The vector kernels multiply and add in the same order as
// the baseline ones, without fused multiply-adds, so that all give bit-identical results.
#include <string>

namespace imgiv {

enum class VectorIsa {
  kBaseline,  // what the build targets (SSE2 on x86-64), through Eigen's packets
  kAvx,       // 256-bit AVX, no FMA
  kAvx512,    // 512-bit AVX-512F (and AVX for widths of four), no FMA
};

/// The widest the CPU supports (kBaseline off x86-64 or with compilers without target
/// attributes).
VectorIsa supportedVectorIsa();
/// The one in use: supportedVectorIsa(), unless the environment variable IMGIV_VECTOR_ISA
/// (read at the first call: "baseline", "avx" or "avx512") or setVectorIsa() asks for less.
VectorIsa vectorIsa();
/// Caps the kernels at isa (at most supportedVectorIsa()); returns the one now in use.
VectorIsa setVectorIsa(VectorIsa isa);
std::string toString(VectorIsa isa);

}  // namespace imgiv
