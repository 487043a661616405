// Two lanes in one SSE2 register (every x86-64 CPU): the number type T of the laws
// (core/v3.hpp) for two pairs or balls at once, and the moves between the engine's arrays and
// the lanes (gathers, row transposes, unpacking) for any lane width. Four and eight lanes:
// lanes/lane4.hpp, lanes/lane8.hpp. Each lane operation is the IEEE operation of its scalar
// form, so a law gives the same bits on every lane type.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <emmintrin.h>
#include <utility>

#include "core/v3.hpp"

namespace crumble {

// Two doubles, one per pair; lane 0 is the low half.
struct Lane2 {
  static constexpr int width = 2;
  __m128d v;
  Lane2() = default;
  Lane2(double a) : v(_mm_set1_pd(a)) {}  // the same value in both lanes (implicit: constants)
  explicit Lane2(__m128d a) : v(a) {}
  static Lane2 of(double lane0, double lane1) { return Lane2(_mm_set_pd(lane1, lane0)); }
  double lane0() const { return _mm_cvtsd_f64(v); }
  double lane1() const { return _mm_cvtsd_f64(_mm_unpackhi_pd(v, v)); }
  void store(double* to) const { _mm_storeu_pd(to, v); }  // lane k to to[k]
};

inline Lane2 operator+(Lane2 a, Lane2 b) { return Lane2(_mm_add_pd(a.v, b.v)); }
inline Lane2 operator-(Lane2 a, Lane2 b) { return Lane2(_mm_sub_pd(a.v, b.v)); }
inline Lane2 operator*(Lane2 a, Lane2 b) { return Lane2(_mm_mul_pd(a.v, b.v)); }
inline Lane2 operator/(Lane2 a, Lane2 b) { return Lane2(_mm_div_pd(a.v, b.v)); }
inline Lane2 operator-(Lane2 a) { return Lane2(_mm_xor_pd(a.v, _mm_set1_pd(-0.0))); }  // exact
inline Lane2 sqrt(Lane2 a) { return Lane2(_mm_sqrt_pd(a.v)); }
inline Lane2 abs(Lane2 a) { return Lane2(_mm_andnot_pd(_mm_set1_pd(-0.0), a.v)); }  // exact
inline Lane2 copysign(Lane2 mag, Lane2 sgn) {  // exact: |mag| with the sign bit of sgn
  const __m128d S = _mm_set1_pd(-0.0);
  return Lane2(_mm_or_pd(_mm_andnot_pd(S, mag.v), _mm_and_pd(S, sgn.v)));
}

// A per-lane condition: all ones where true.
struct Mask2 {
  __m128d m;
  static Mask2 of(bool lane0, bool lane1) {  // lane k true where its argument is
    return {_mm_castsi128_pd(_mm_set_epi64x(-std::int64_t{lane1}, -std::int64_t{lane0}))};
  }
};
inline Mask2 operator>(Lane2 a, Lane2 b) { return {_mm_cmpgt_pd(a.v, b.v)}; }
inline Mask2 operator>=(Lane2 a, Lane2 b) { return {_mm_cmpge_pd(a.v, b.v)}; }  // false if either is NaN
inline Mask2 operator&(Mask2 a, Mask2 b) { return {_mm_and_pd(a.m, b.m)}; }
inline Mask2 operator|(Mask2 a, Mask2 b) { return {_mm_or_pd(a.m, b.m)}; }
inline bool any(Mask2 c) { return _mm_movemask_pd(c.m) != 0; }
inline Lane2 select(Mask2 c, Lane2 if_true, Lane2 if_false) {
  return Lane2(_mm_or_pd(_mm_and_pd(c.m, if_true.v), _mm_andnot_pd(c.m, if_false.v)));
}

// Packing two Eigen vectors into lanes and back.
inline V3<Lane2> lanes(const Vec3& a, const Vec3& b) {
  return {Lane2::of(a.x(), b.x()), Lane2::of(a.y(), b.y()), Lane2::of(a.z(), b.z())};
}
inline Vec3 lane0(const V3<Lane2>& a) { return {a.x.lane0(), a.y.lane0(), a.z.lane0()}; }
inline Vec3 lane1(const V3<Lane2>& a) { return {a.x.lane1(), a.y.lane1(), a.z.lane1()}; }

// Any width: lane k of gather<L>(f) is f(k), with L::of (one insert per lane, no store-to-load
// round trip); Unpacked<L> takes a lane value apart (one store, then plain loads).
template <class L, class F>
inline L gather(F&& f) {
  return [&]<std::size_t... k>(std::index_sequence<k...>) {
    return L::of(f(int(k))...);
  }(std::make_index_sequence<std::size_t(L::width)>{});
}
template <class L, class F>
inline V3<L> gather3(F&& f) {  // f(k): the Vec3 of lane k
  return {gather<L>([&](int k) { return f(k).x(); }), gather<L>([&](int k) { return f(k).y(); }),
          gather<L>([&](int k) { return f(k).z(); })};
}
template <class L, class F>
inline auto gather_mask(F&& f) {
  return [&]<std::size_t... k>(std::index_sequence<k...>) {
    return decltype(L() > L())::of(f(int(k))...);
  }(std::make_index_sequence<std::size_t(L::width)>{});
}
// Rows: N consecutive doubles at each of W addresses (fields laid out one after another in a
// struct), value k of lane a being row[a][k]. load_rows turns them into N lane values and
// store_rows back: one wide load or store per row and a few shuffles (a transpose) in place of
// N gathers or spills of W scalars. For Lane2 here, for Lane4 in lanes/lane4.hpp.
template <int N>
  requires(N % 2 == 0)
inline void load_rows(const double* const* row, Lane2* v) {
  for (int k = 0; k < N; k += 2) {
    const __m128d a = _mm_loadu_pd(row[0] + k), b = _mm_loadu_pd(row[1] + k);
    v[k] = Lane2(_mm_unpacklo_pd(a, b));
    v[k + 1] = Lane2(_mm_unpackhi_pd(a, b));
  }
}
template <int N>
  requires(N % 2 == 0)
inline void store_rows(double* const* row, const Lane2* v) {
  for (int k = 0; k < N; k += 2) {
    _mm_storeu_pd(row[0] + k, _mm_unpacklo_pd(v[k].v, v[k + 1].v));
    _mm_storeu_pd(row[1] + k, _mm_unpackhi_pd(v[k].v, v[k + 1].v));
  }
}

template <class L>
struct Unpacked {
  alignas(32) double lane[L::width];
  explicit Unpacked(L a) { a.store(lane); }
};
// W consecutive Vec3 (3 W doubles in a row, as in a std::vector<Vec3>) to and from lanes, lane
// k being p[k]: three loads and a transpose (Lane4: lanes/lane4.hpp).
inline void load_vec3s(const Vec3* p, V3<Lane2>& out) {  // x0 y0 | z0 x1 | y1 z1
  const double* d = p->data();
  const __m128d m1 = _mm_loadu_pd(d), m2 = _mm_loadu_pd(d + 2), m3 = _mm_loadu_pd(d + 4);
  out = {Lane2(_mm_shuffle_pd(m1, m2, 0b10)), Lane2(_mm_shuffle_pd(m1, m3, 0b01)),
         Lane2(_mm_shuffle_pd(m2, m3, 0b10))};
}
inline void store_vec3s(Vec3* p, const V3<Lane2>& a) {
  double* d = p->data();
  _mm_storeu_pd(d, _mm_unpacklo_pd(a.x.v, a.y.v));
  _mm_storeu_pd(d + 2, _mm_shuffle_pd(a.z.v, a.x.v, 0b10));
  _mm_storeu_pd(d + 4, _mm_unpackhi_pd(a.y.v, a.z.v));
}
template <class L>
struct Unpacked3 {
  Unpacked<L> x, y, z;
  explicit Unpacked3(const V3<L>& a) : x(a.x), y(a.y), z(a.z) {}
  Vec3 operator[](int k) const { return {x.lane[k], y.lane[k], z.lane[k]}; }
};

}  // namespace crumble
