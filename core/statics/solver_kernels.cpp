// Per-sphere bond-operator kernels, one copy per instruction set (target attributes only on the
// entry points, so no inline function shared with other files is compiled for a newer CPU).
// SPDX-License-Identifier: MIT
#include "core/statics/solver_kernels.hpp"

#include <cstdlib>
#include <cstring>
#include <type_traits>

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#endif

namespace dem::detail {
namespace {

#define DEM_ALWAYS_INLINE inline __attribute__((always_inline))

// GCC only: clang ignores `#pragma GCC target`, so the packs' intrinsics would not compile there
// (the clang fuzz build then uses the generic kernels, as explicit_simd.hpp does).
#if defined(__GNUC__) && !defined(__clang__) && (defined(__x86_64__) || defined(__i386__))
#define DEM_KERNEL_X86 1
#endif

namespace generic {
using Pack6 = void;
using Pack3 = void;
#include "core/statics/solver_kernels_body.hpp"
}  // namespace generic

#ifdef DEM_KERNEL_X86
#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace avx2 {
// Six load cases as a 256-bit plus a 128-bit register.
struct Pack6 {
  static constexpr int kLanes = 6;
  __m256d lo;
  __m128d hi;
  static DEM_ALWAYS_INLINE Pack6 load(const double* p) {
    return {_mm256_loadu_pd(p), _mm_loadu_pd(p + 4)};
  }
  static DEM_ALWAYS_INLINE Pack6 set1(double x) { return {_mm256_set1_pd(x), _mm_set1_pd(x)}; }
  static DEM_ALWAYS_INLINE Pack6 zero() { return {_mm256_setzero_pd(), _mm_setzero_pd()}; }
  DEM_ALWAYS_INLINE void store(double* p) const {
    _mm256_storeu_pd(p, lo);
    _mm_storeu_pd(p + 4, hi);
  }
  friend DEM_ALWAYS_INLINE Pack6 operator+(Pack6 a, Pack6 b) {
    return {_mm256_add_pd(a.lo, b.lo), _mm_add_pd(a.hi, b.hi)};
  }
  friend DEM_ALWAYS_INLINE Pack6 operator-(Pack6 a, Pack6 b) {
    return {_mm256_sub_pd(a.lo, b.lo), _mm_sub_pd(a.hi, b.hi)};
  }
  friend DEM_ALWAYS_INLINE Pack6 operator*(Pack6 a, Pack6 b) {
    return {_mm256_mul_pd(a.lo, b.lo), _mm_mul_pd(a.hi, b.hi)};
  }
  // a * b + c and a * b - c
  static DEM_ALWAYS_INLINE Pack6 fma(Pack6 a, Pack6 b, Pack6 c) {
    return {_mm256_fmadd_pd(a.lo, b.lo, c.lo), _mm_fmadd_pd(a.hi, b.hi, c.hi)};
  }
  static DEM_ALWAYS_INLINE Pack6 fms(Pack6 a, Pack6 b, Pack6 c) {
    return {_mm256_fmsub_pd(a.lo, b.lo, c.lo), _mm_fmsub_pd(a.hi, b.hi, c.hi)};
  }
};

// Pack3 loads three lanes, the fourth zero.
DEM_ALWAYS_INLINE __m256d load3(const double* p) {
  return _mm256_maskload_pd(p, _mm256_set_epi64x(0, -1, -1, -1));
}
// The body needs Pack3, which needs this block's load3: keep the order.
// clang-format off
#include "core/statics/solver_kernels_pack3.hpp"
#include "core/statics/solver_kernels_body.hpp"
// clang-format on
}  // namespace avx2
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx2,fma")
namespace avx512 {
// Six load cases as one 512-bit register, lanes 6 and 7 zero. Loads are masked; stores are a
// 256-bit and a 128-bit one (masked stores are slow on some CPUs, AMD Zen 4/5).
struct Pack6 {
  static constexpr int kLanes = 6;
  __m512d v;
  static DEM_ALWAYS_INLINE Pack6 load(const double* p) { return {_mm512_maskz_loadu_pd(0x3F, p)}; }
  static DEM_ALWAYS_INLINE Pack6 set1(double x) { return {_mm512_set1_pd(x)}; }
  static DEM_ALWAYS_INLINE Pack6 zero() { return {_mm512_setzero_pd()}; }
  DEM_ALWAYS_INLINE void store(double* p) const {
    _mm256_storeu_pd(p, __builtin_shufflevector(v, v, 0, 1, 2, 3));
    _mm_storeu_pd(p + 4, __builtin_shufflevector(v, v, 4, 5));
  }
  friend DEM_ALWAYS_INLINE Pack6 operator+(Pack6 a, Pack6 b) { return {_mm512_add_pd(a.v, b.v)}; }
  friend DEM_ALWAYS_INLINE Pack6 operator-(Pack6 a, Pack6 b) { return {_mm512_sub_pd(a.v, b.v)}; }
  friend DEM_ALWAYS_INLINE Pack6 operator*(Pack6 a, Pack6 b) { return {_mm512_mul_pd(a.v, b.v)}; }
  static DEM_ALWAYS_INLINE Pack6 fma(Pack6 a, Pack6 b, Pack6 c) {
    return {_mm512_fmadd_pd(a.v, b.v, c.v)};
  }
  static DEM_ALWAYS_INLINE Pack6 fms(Pack6 a, Pack6 b, Pack6 c) {
    return {_mm512_fmsub_pd(a.v, b.v, c.v)};
  }
};

// Pack3 loads three lanes with an AVX-512VL masked load, the fourth zero.
DEM_ALWAYS_INLINE __m256d load3(const double* p) { return _mm256_maskz_loadu_pd(0x7, p); }
// The body needs Pack3, which needs this block's load3: keep the order.
// clang-format off
#include "core/statics/solver_kernels_pack3.hpp"
#include "core/statics/solver_kernels_body.hpp"
// clang-format on
}  // namespace avx512
#pragma GCC pop_options
#endif

bool cpu_has(const char* isa) {
  if (std::strcmp(isa, "generic") == 0) return true;
#ifdef DEM_KERNEL_X86
  __builtin_cpu_init();
  const bool has_avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (std::strcmp(isa, "avx2") == 0) return has_avx2;
  if (std::strcmp(isa, "avx512") == 0)
    return has_avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
#endif
  return false;
}

template <int R>
const SweepKernels<R>* kernels_for(const char* isa) {
  static const SweepKernels<R> generic_kernels = generic::kernels<R>("generic");
#ifdef DEM_KERNEL_X86
  static const SweepKernels<R> avx2_kernels = avx2::kernels<R>("avx2");
  static const SweepKernels<R> avx512_kernels = avx512::kernels<R>("avx512");
  if (std::strcmp(isa, "avx512") == 0 && cpu_has("avx512")) return &avx512_kernels;
  if (std::strcmp(isa, "avx2") == 0 && cpu_has("avx2")) return &avx2_kernels;
#endif
  if (std::strcmp(isa, "generic") == 0) return &generic_kernels;
  return nullptr;
}

template <int R>
const SweepKernels<R>& choose_kernels() {
  if (const char* forced = std::getenv("DEM_KERNEL_ISA")) {
    if (const SweepKernels<R>* k = kernels_for<R>(forced)) return *k;
  }
  for (const char* isa : {"avx512", "avx2"})
    if (const SweepKernels<R>* k = kernels_for<R>(isa)) return *k;
  return *kernels_for<R>("generic");
}

}  // namespace

template <int R>
const SweepKernels<R>& sweep_kernels() {
  static const SweepKernels<R>& chosen = choose_kernels<R>();
  return chosen;
}

template <int R>
const SweepKernels<R>* sweep_kernels_for(const char* isa) {
  return kernels_for<R>(isa);
}

void coupling_block(const HalfBond& h, double* block) {
  for (int c = 0; c < 6; ++c) {
    double unit[6] = {}, column[6] = {};
    unit[c] = 1.0;
    generic::pull<1>(h, unit, column, 1.0);
    for (int r = 0; r < 6; ++r) block[6 * r + c] = column[r];
  }
}

template const SweepKernels<1>& sweep_kernels<1>();
template const SweepKernels<3>& sweep_kernels<3>();
template const SweepKernels<6>& sweep_kernels<6>();
template const SweepKernels<1>* sweep_kernels_for<1>(const char*);
template const SweepKernels<3>* sweep_kernels_for<3>(const char*);
template const SweepKernels<6>* sweep_kernels_for<6>(const char*);

}  // namespace dem::detail
