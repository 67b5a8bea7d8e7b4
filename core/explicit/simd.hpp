// Run-time choice of AVX2/FMA clones of the explicit path's hot loops (the default build targets
// plain x86-64, so these instructions are otherwise never used).
// SPDX-License-Identifier: MIT
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__AVX2__)
/// Clones of the bond and sphere sweeps compiled for AVX2 + FMA exist in this build.
#define DEM_EXPLICIT_AVX2 1
/// Attributes of such a clone: AVX2 and FMA code, a*b+c contracted to one rounding.
#define DEM_EXPLICIT_AVX2_CLONE [[gnu::target("avx2,fma"), gnu::optimize("fp-contract=fast")]]
#else
#define DEM_EXPLICIT_AVX2 0
#endif

namespace dem {

/// Whether this CPU runs the AVX2/FMA clones (checked once).
inline bool has_avx2_fma() {
#if DEM_EXPLICIT_AVX2
  static const bool ok = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return ok;
#else
  return false;
#endif
}

}  // namespace dem
