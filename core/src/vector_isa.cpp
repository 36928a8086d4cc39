#include "imgiv/core/vector_isa.h"

#include <atomic>
#include <cstdlib>
#include <iostream>

#include "interleaved_kernels.h"

namespace imgiv {

namespace {

VectorIsa detectVectorIsa() {
#if IMGIV_HAVE_AVX_KERNELS
  // __builtin_cpu_supports checks the OS's saving of the YMM and ZMM state too (XGETBV).
  if (__builtin_cpu_supports("avx512f")) return VectorIsa::kAvx512;
  if (__builtin_cpu_supports("avx")) return VectorIsa::kAvx;
#endif
  return VectorIsa::kBaseline;
}

VectorIsa initialVectorIsa() {
  const VectorIsa supported = detectVectorIsa();
  const char* env = std::getenv("IMGIV_VECTOR_ISA");
  if (!env) return supported;
  for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx, VectorIsa::kAvx512})
    if (toString(isa) == env) return static_cast<int>(isa) <= static_cast<int>(supported) ? isa : supported;
  std::cerr << "imgiv: IMGIV_VECTOR_ISA=\"" << env << "\" is none of \"baseline\", \"avx\", \"avx512\"; using "
            << toString(supported) << "\n";
  return supported;
}

// −1: not read yet; otherwise a VectorIsa.
std::atomic<int> g_vector_isa{-1};

}  // namespace

VectorIsa supportedVectorIsa() { return detectVectorIsa(); }

VectorIsa vectorIsa() {
  int v = g_vector_isa.load(std::memory_order_relaxed);
  if (v < 0) {  // the first call: the environment's choice (two racing first calls agree)
    v = static_cast<int>(initialVectorIsa());
    g_vector_isa.store(v, std::memory_order_relaxed);
  }
  return static_cast<VectorIsa>(v);
}

VectorIsa setVectorIsa(VectorIsa isa) {
  const VectorIsa supported = detectVectorIsa();
  const VectorIsa chosen = static_cast<int>(isa) <= static_cast<int>(supported) ? isa : supported;
  g_vector_isa.store(static_cast<int>(chosen), std::memory_order_relaxed);
  return chosen;
}

std::string toString(VectorIsa isa) {
  switch (isa) {
    case VectorIsa::kBaseline: return "baseline";
    case VectorIsa::kAvx: return "avx";
    case VectorIsa::kAvx512: return "avx512";
  }
  return "unknown";
}

}  // namespace imgiv
