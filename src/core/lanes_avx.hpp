// Four lanes in one AVX register: the same kernels as Lane2 (core/lanes.hpp), four pairs per
// instruction. AVX is not in the x86-64 baseline, so nothing here is compiled for the whole
// program (no -march): each function carries the "avx" target itself, and the engine calls
// the four-lane passes only when the CPU reports AVX (engine.hpp, kernel_lanes). A caller
// must be an "avx" function marked flatten, so that the kernels, written for any lane type,
// inline into it and run as AVX code.
//
// Same bits as Lane2 and double: vaddpd, vsubpd, vmulpd, vdivpd and vsqrtpd are the IEEE
// operations lane by lane, there is no FMA (-ffp-contract=off, and "avx" does not enable
// it), negation and abs flip or clear the sign bit only.
#pragma once
#include <immintrin.h>

#include "core/lanes.hpp"

#define CRUMBLE_AVX gnu::target("avx")

namespace crumble {

struct Lane4 {
  static constexpr int width = 4;
  __m256d v;
  Lane4() = default;
  [[CRUMBLE_AVX]] Lane4(double a) : v(_mm256_set1_pd(a)) {}  // the same value in every lane
  [[CRUMBLE_AVX]] explicit Lane4(__m256d a) : v(a) {}
  [[CRUMBLE_AVX]] static Lane4 of(double l0, double l1, double l2, double l3) {
    return Lane4(_mm256_set_pd(l3, l2, l1, l0));
  }
  [[CRUMBLE_AVX]] void store(double* to) const { _mm256_storeu_pd(to, v); }  // lane k to to[k]
};

[[CRUMBLE_AVX]] inline Lane4 operator+(Lane4 a, Lane4 b) { return Lane4(_mm256_add_pd(a.v, b.v)); }
[[CRUMBLE_AVX]] inline Lane4 operator-(Lane4 a, Lane4 b) { return Lane4(_mm256_sub_pd(a.v, b.v)); }
[[CRUMBLE_AVX]] inline Lane4 operator*(Lane4 a, Lane4 b) { return Lane4(_mm256_mul_pd(a.v, b.v)); }
[[CRUMBLE_AVX]] inline Lane4 operator/(Lane4 a, Lane4 b) { return Lane4(_mm256_div_pd(a.v, b.v)); }
[[CRUMBLE_AVX]] inline Lane4 operator-(Lane4 a) {  // exact
  return Lane4(_mm256_xor_pd(a.v, _mm256_set1_pd(-0.0)));
}
[[CRUMBLE_AVX]] inline Lane4 sqrt(Lane4 a) { return Lane4(_mm256_sqrt_pd(a.v)); }
[[CRUMBLE_AVX]] inline Lane4 abs(Lane4 a) {  // exact
  return Lane4(_mm256_andnot_pd(_mm256_set1_pd(-0.0), a.v));
}

// A per-lane condition: all ones where true.
struct Mask4 {
  __m256d m;
  [[CRUMBLE_AVX]] static Mask4 of(bool l0, bool l1, bool l2, bool l3) {
    return {_mm256_castsi256_pd(_mm256_set_epi64x(-std::int64_t{l3}, -std::int64_t{l2},
                                                  -std::int64_t{l1}, -std::int64_t{l0}))};
  }
};
// Ordered and quiet: false where either is NaN, as SSE2's cmpgtpd.
[[CRUMBLE_AVX]] inline Mask4 operator>(Lane4 a, Lane4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)}; }
[[CRUMBLE_AVX]] inline bool any(Mask4 c) { return _mm256_movemask_pd(c.m) != 0; }
[[CRUMBLE_AVX]] inline Lane4 select(Mask4 c, Lane4 if_true, Lane4 if_false) {
  return Lane4(_mm256_blendv_pd(if_false.v, if_true.v, c.m));
}

// Whether this CPU runs the four-lane kernels (and its OS saves the AVX registers).
inline bool cpu_has_avx() { return __builtin_cpu_supports("avx"); }

}  // namespace crumble
