// The three-load-case SIMD pack of core/statics/solver_kernels.cpp, included once per instruction
// set (AVX2, AVX-512) inside its namespace and `#pragma GCC target` region, after the definition
// of `load3`, the masked load that differs between them.
// SPDX-License-Identifier: MIT
// No include guard: meant to be included several times.

// Three load cases in a 256-bit register, the fourth lane zero: loads are masked (fast), stores
// are a 128-bit and a 64-bit one (masked stores are slow on AMD).
struct Pack3 {
  static constexpr int kLanes = 3;
  __m256d v;
  static DEM_ALWAYS_INLINE Pack3 load(const double* p) { return {load3(p)}; }
  static DEM_ALWAYS_INLINE Pack3 set1(double x) { return {_mm256_set1_pd(x)}; }
  static DEM_ALWAYS_INLINE Pack3 zero() { return {_mm256_setzero_pd()}; }
  DEM_ALWAYS_INLINE void store(double* p) const {
    _mm_storeu_pd(p, __builtin_shufflevector(v, v, 0, 1));
    p[2] = v[2];
  }
  friend DEM_ALWAYS_INLINE Pack3 operator+(Pack3 a, Pack3 b) { return {_mm256_add_pd(a.v, b.v)}; }
  friend DEM_ALWAYS_INLINE Pack3 operator-(Pack3 a, Pack3 b) { return {_mm256_sub_pd(a.v, b.v)}; }
  friend DEM_ALWAYS_INLINE Pack3 operator*(Pack3 a, Pack3 b) { return {_mm256_mul_pd(a.v, b.v)}; }
  // a * b + c and a * b - c
  static DEM_ALWAYS_INLINE Pack3 fma(Pack3 a, Pack3 b, Pack3 c) {
    return {_mm256_fmadd_pd(a.v, b.v, c.v)};
  }
  static DEM_ALWAYS_INLINE Pack3 fms(Pack3 a, Pack3 b, Pack3 c) {
    return {_mm256_fmsub_pd(a.v, b.v, c.v)};
  }
};
