// Four lanes in one AVX register: the same kernels as Lane2 (lanes/lane2.hpp), four pairs per
// instruction. AVX is not in the x86-64 baseline, so nothing here is compiled for the whole
// program (no -march): each function carries the "avx" target itself, and the engine calls
// the four-lane passes only when the CPU reports AVX (engine.hpp, kernels). A caller
// must be an "avx" function marked flatten, so that the kernels, written for any lane type,
// inline into it and run as AVX code.
//
// Same bits as Lane2 and double: vaddpd, vsubpd, vmulpd, vdivpd and vsqrtpd are the IEEE
// operations lane by lane, there is no FMA (-ffp-contract=off, and "avx" does not enable
// it), negation and abs flip or clear the sign bit only.
#pragma once
#include <immintrin.h>

#include "lanes/lane2.hpp"

#define CRUMBLE_AVX gnu::target("avx")
// The target of the eight-lane kernels (lanes/lane8.hpp) for CPUs with AVX-512F and VL:
// 512-bit registers, 32 of them. The same IEEE arithmetic (no FMA under -ffp-contract=off, no
// approximate reciprocals), so the same bits.
#define CRUMBLE_AVX512 gnu::target("avx,avx512f,avx512vl")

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

[[CRUMBLE_AVX]] inline Lane4 copysign(Lane4 mag, Lane4 sgn) {  // exact: |mag| with the sign bit of sgn
  const __m256d S = _mm256_set1_pd(-0.0);
  return Lane4(_mm256_or_pd(_mm256_andnot_pd(S, mag.v), _mm256_and_pd(S, sgn.v)));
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
[[CRUMBLE_AVX]] inline Mask4 operator>=(Lane4 a, Lane4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)}; }
[[CRUMBLE_AVX]] inline Mask4 operator&(Mask4 a, Mask4 b) { return {_mm256_and_pd(a.m, b.m)}; }
[[CRUMBLE_AVX]] inline Mask4 operator|(Mask4 a, Mask4 b) { return {_mm256_or_pd(a.m, b.m)}; }
[[CRUMBLE_AVX]] inline bool any(Mask4 c) { return _mm256_movemask_pd(c.m) != 0; }
[[CRUMBLE_AVX]] inline Lane4 select(Mask4 c, Lane4 if_true, Lane4 if_false) {
  return Lane4(_mm256_blendv_pd(if_false.v, if_true.v, c.m));
}

// Rows (lanes/lane2.hpp) four lanes wide: a 4 x 4 transpose per four doubles of each row; a
// pair of doubles is stored by a 4 x 2 one.
[[CRUMBLE_AVX]] inline void transpose4(__m256d& r0, __m256d& r1, __m256d& r2, __m256d& r3) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);  // 00 10 02 12, 01 11 03 13
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);  // 20 30 22 32, 21 31 23 33
  r0 = _mm256_permute2f128_pd(t0, t2, 0x20);
  r1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  r2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  r3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}
template <int N>
  requires(N % 4 == 0)
[[CRUMBLE_AVX]] inline void load_rows(const double* const* row, Lane4* v) {
  for (int k = 0; k < N; k += 4) {
    __m256d r0 = _mm256_loadu_pd(row[0] + k), r1 = _mm256_loadu_pd(row[1] + k);
    __m256d r2 = _mm256_loadu_pd(row[2] + k), r3 = _mm256_loadu_pd(row[3] + k);
    transpose4(r0, r1, r2, r3);
    v[k] = Lane4(r0); v[k + 1] = Lane4(r1); v[k + 2] = Lane4(r2); v[k + 3] = Lane4(r3);
  }
}
template <int N>
  requires(N % 4 == 0)
[[CRUMBLE_AVX]] inline void store_rows(double* const* row, const Lane4* v) {
  for (int k = 0; k < N; k += 4) {
    __m256d r0 = v[k].v, r1 = v[k + 1].v, r2 = v[k + 2].v, r3 = v[k + 3].v;
    transpose4(r0, r1, r2, r3);
    _mm256_storeu_pd(row[0] + k, r0); _mm256_storeu_pd(row[1] + k, r1);
    _mm256_storeu_pd(row[2] + k, r2); _mm256_storeu_pd(row[3] + k, r3);
  }
}
template <int N>
  requires(N == 2)
[[CRUMBLE_AVX]] inline void store_rows(double* const* row, const Lane4* v) {
  const __m256d a = _mm256_unpacklo_pd(v[0].v, v[1].v);  // rows 0 and 2
  const __m256d b = _mm256_unpackhi_pd(v[0].v, v[1].v);  // rows 1 and 3
  _mm_storeu_pd(row[0], _mm256_castpd256_pd128(a)); _mm_storeu_pd(row[2], _mm256_extractf128_pd(a, 1));
  _mm_storeu_pd(row[1], _mm256_castpd256_pd128(b)); _mm_storeu_pd(row[3], _mm256_extractf128_pd(b, 1));
}

// Four consecutive Vec3 (lanes/lane2.hpp, load_vec3s): three loads and five shuffles.
[[CRUMBLE_AVX]] inline void load_vec3s(const Vec3* p, V3<Lane4>& out) {
  const double* d = p->data();
  const __m256d m1 = _mm256_loadu_pd(d), m2 = _mm256_loadu_pd(d + 4), m3 = _mm256_loadu_pd(d + 8);
  // m1 = x0 y0 z0 x1, m2 = y1 z1 x2 y2, m3 = z2 x3 y3 z3
  const __m256d a = _mm256_blend_pd(m1, m2, 0b1100);         // x0 y0 x2 y2
  const __m256d b = _mm256_permute2f128_pd(m1, m3, 0x21);    // z0 x1 z2 x3
  const __m256d c = _mm256_blend_pd(m2, m3, 0b1100);         // y1 z1 y3 z3
  out = {Lane4(_mm256_shuffle_pd(a, b, 0b1010)), Lane4(_mm256_shuffle_pd(a, c, 0b0101)),
         Lane4(_mm256_shuffle_pd(b, c, 0b1010))};
}
[[CRUMBLE_AVX]] inline void store_vec3s(Vec3* p, const V3<Lane4>& v) {
  double* d = p->data();
  const __m256d a = _mm256_shuffle_pd(v.x.v, v.y.v, 0b0000);  // x0 y0 x2 y2
  const __m256d b = _mm256_shuffle_pd(v.z.v, v.x.v, 0b1010);  // z0 x1 z2 x3
  const __m256d c = _mm256_shuffle_pd(v.y.v, v.z.v, 0b1111);  // y1 z1 y3 z3
  _mm256_storeu_pd(d, _mm256_permute2f128_pd(a, b, 0x20));
  _mm256_storeu_pd(d + 4, _mm256_permute2f128_pd(c, a, 0x30));
  _mm256_storeu_pd(d + 8, _mm256_permute2f128_pd(b, c, 0x31));
}

// Whether this CPU runs the four-lane kernels (and its OS saves the AVX registers), and their
// AVX-512VL build.
inline bool cpu_has_avx() { return __builtin_cpu_supports("avx"); }
inline bool cpu_has_avx512vl() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
}

}  // namespace crumble
