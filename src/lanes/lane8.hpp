// Eight lanes in one AVX-512 register: the same kernels as Lane2 and Lane4 (lanes/lane2.hpp,
// lanes/lane4.hpp), eight pairs per instruction. AVX-512 is not in the x86-64 baseline, so
// as for Lane4 each function carries its target itself and the engine calls the eight-lane
// passes only when the CPU reports AVX-512F and VL (engine.hpp, kernels); a caller must be a
// CRUMBLE_AVX512 function marked flatten.
//
// Same bits as the other widths: vaddpd, vsubpd, vmulpd, vdivpd and vsqrtpd are the IEEE
// operations lane by lane under the default rounding (no embedded rounding, no FMA, no
// approximate reciprocals); negation and abs flip or clear the sign bit only.
//
// Why: on a core with full-width 512-bit units each instruction does the work of eight pairs,
// and the per-batch costs (spills, the loop) are shared by eight. Rows and consecutive Vec3 go
// in and out as two halves of four lanes (the Lane4 transposes), joined by one insert.
#pragma once
#include <cstdint>
#include <immintrin.h>

#include "lanes/lane4.hpp"

namespace crumble {

struct Lane8 {
  static constexpr int width = 8;
  __m512d v;
  Lane8() = default;
  [[CRUMBLE_AVX512]] Lane8(double a) : v(_mm512_set1_pd(a)) {}  // the same value in every lane
  [[CRUMBLE_AVX512]] explicit Lane8(__m512d a) : v(a) {}
  [[CRUMBLE_AVX512]] static Lane8 of(double l0, double l1, double l2, double l3, double l4, double l5,
                                     double l6, double l7) {
    return Lane8(_mm512_set_pd(l7, l6, l5, l4, l3, l2, l1, l0));
  }
  [[CRUMBLE_AVX512]] static Lane8 of(Lane4 low, Lane4 high) {  // lanes 0-3, then 4-7
    return Lane8(_mm512_insertf64x4(_mm512_castpd256_pd512(low.v), high.v, 1));
  }
  [[CRUMBLE_AVX512]] Lane4 low() const { return Lane4(_mm512_castpd512_pd256(v)); }
  [[CRUMBLE_AVX512]] Lane4 high() const { return Lane4(_mm512_extractf64x4_pd(v, 1)); }
  [[CRUMBLE_AVX512]] void store(double* to) const { _mm512_storeu_pd(to, v); }  // lane k to to[k]
};

[[CRUMBLE_AVX512]] inline Lane8 operator+(Lane8 a, Lane8 b) { return Lane8(_mm512_add_pd(a.v, b.v)); }
[[CRUMBLE_AVX512]] inline Lane8 operator-(Lane8 a, Lane8 b) { return Lane8(_mm512_sub_pd(a.v, b.v)); }
[[CRUMBLE_AVX512]] inline Lane8 operator*(Lane8 a, Lane8 b) { return Lane8(_mm512_mul_pd(a.v, b.v)); }
[[CRUMBLE_AVX512]] inline Lane8 operator/(Lane8 a, Lane8 b) { return Lane8(_mm512_div_pd(a.v, b.v)); }
[[CRUMBLE_AVX512]] inline Lane8 operator-(Lane8 a) {  // exact
  return Lane8(_mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a.v), _mm512_set1_epi64(INT64_MIN))));
}
[[CRUMBLE_AVX512]] inline Lane8 sqrt(Lane8 a) { return Lane8(_mm512_sqrt_pd(a.v)); }
[[CRUMBLE_AVX512]] inline Lane8 abs(Lane8 a) {  // exact
  return Lane8(_mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(a.v), _mm512_set1_epi64(INT64_MAX))));
}
[[CRUMBLE_AVX512]] inline Lane8 copysign(Lane8 mag, Lane8 sgn) {  // exact: |mag| with the sign bit of sgn
  const __m512i S = _mm512_set1_epi64(INT64_MIN);
  return Lane8(_mm512_castsi512_pd(_mm512_or_si512(_mm512_andnot_si512(S, _mm512_castpd_si512(mag.v)),
                                                   _mm512_and_si512(S, _mm512_castpd_si512(sgn.v)))));
}

// A per-lane condition: bit k for lane k.
struct Mask8 {
  __mmask8 m;
  [[CRUMBLE_AVX512]] static Mask8 of(bool l0, bool l1, bool l2, bool l3, bool l4, bool l5, bool l6, bool l7) {
    return {__mmask8(unsigned(l0) | unsigned(l1) << 1 | unsigned(l2) << 2 | unsigned(l3) << 3 |
                     unsigned(l4) << 4 | unsigned(l5) << 5 | unsigned(l6) << 6 | unsigned(l7) << 7)};
  }
};
// Ordered and quiet: false where either is NaN, as SSE2's cmpgtpd.
[[CRUMBLE_AVX512]] inline Mask8 operator>(Lane8 a, Lane8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ)}; }
[[CRUMBLE_AVX512]] inline Mask8 operator>=(Lane8 a, Lane8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ)}; }
[[CRUMBLE_AVX512]] inline Mask8 operator&(Mask8 a, Mask8 b) { return {__mmask8(a.m & b.m)}; }
[[CRUMBLE_AVX512]] inline Mask8 operator|(Mask8 a, Mask8 b) { return {__mmask8(a.m | b.m)}; }
[[CRUMBLE_AVX512]] inline bool any(Mask8 c) { return c.m != 0; }
[[CRUMBLE_AVX512]] inline Lane8 select(Mask8 c, Lane8 if_true, Lane8 if_false) {
  return Lane8(_mm512_mask_blend_pd(c.m, if_false.v, if_true.v));
}

// Rows (lanes/lane2.hpp): lanes 0-3 and 4-7 through the Lane4 transposes.
template <int N>
  requires(N % 4 == 0)
[[CRUMBLE_AVX512]] inline void load_rows(const double* const* row, Lane8* v) {
  Lane4 low[N], high[N];
  load_rows<N>(row, low);
  load_rows<N>(row + 4, high);
  for (int k = 0; k < N; ++k) v[k] = Lane8::of(low[k], high[k]);
}
template <int N>
  requires(N % 4 == 0 || N == 2)
[[CRUMBLE_AVX512]] inline void store_rows(double* const* row, const Lane8* v) {
  Lane4 low[N], high[N];
  for (int k = 0; k < N; ++k) {
    low[k] = v[k].low();
    high[k] = v[k].high();
  }
  store_rows<N>(row, low);
  store_rows<N>(row + 4, high);
}

// Eight consecutive Vec3 (lanes/lane2.hpp, load_vec3s): two groups of four.
[[CRUMBLE_AVX512]] inline void load_vec3s(const Vec3* p, V3<Lane8>& out) {
  V3<Lane4> low, high;
  load_vec3s(p, low);
  load_vec3s(p + 4, high);
  out = {Lane8::of(low.x, high.x), Lane8::of(low.y, high.y), Lane8::of(low.z, high.z)};
}
[[CRUMBLE_AVX512]] inline void store_vec3s(Vec3* p, const V3<Lane8>& v) {
  store_vec3s(p, V3<Lane4>(v.x.low(), v.y.low(), v.z.low()));
  store_vec3s(p + 4, V3<Lane4>(v.x.high(), v.y.high(), v.z.high()));
}

}  // namespace crumble
