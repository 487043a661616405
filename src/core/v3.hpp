// The number type of the laws. Every pair law and the ball update are written once over a
// number type T: T = double is one contact, one bond or one ball, and reads as plain physics;
// the lane types of src/lanes/ (Lane2, Lane4, Lane8) hold two, four or eight of them, one per
// lane, and run the same law on all at once. Every operation used here is the IEEE operation
// of its scalar form applied to each lane (add, sub, mul, div and sqrt correctly rounded, no
// fusing under -ffp-contract=off), so a law gives the same bits whatever T is
// (tests/property/test_bond_parallel.cpp and test_contact_linear.cpp check it).
#pragma once
#include <cmath>
#include <type_traits>

#include "core/vec.hpp"

namespace crumble {

// A condition on T: bool for double, a per-lane mask for a lane type. The laws branch only
// through select (both sides computed, one kept per lane) and any (true if any lane is).
inline double select(bool c, double if_true, double if_false) { return c ? if_true : if_false; }
inline bool any(bool c) { return c; }
template <class T>
using MaskOf = decltype(T() > T());

// A 3-vector of T. The operations keep the evaluation order of Eigen's fixed-size Vector3d
// (a dot product sums (x + y) + z, a cross product is y1 z2 - z1 y2 per component), so
// V3<double> and Vec3 give the same bits.
template <class T>
struct V3 {
  T x, y, z;
  V3() = default;
  V3(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
  explicit V3(const Vec3& a) requires std::is_same_v<T, double> : x(a.x()), y(a.y()), z(a.z()) {}
  Vec3 vec() const requires std::is_same_v<T, double> { return {x, y, z}; }
};

template <class T> inline V3<T> operator+(const V3<T>& a, const V3<T>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class T> inline V3<T> operator-(const V3<T>& a, const V3<T>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class T> inline V3<T> operator-(const V3<T>& a) { return {-a.x, -a.y, -a.z}; }
template <class T> inline V3<T> operator*(std::type_identity_t<T> s, const V3<T>& a) { return {s * a.x, s * a.y, s * a.z}; }
template <class T> inline V3<T> operator*(const V3<T>& a, std::type_identity_t<T> s) { return {a.x * s, a.y * s, a.z * s}; }
template <class T> inline V3<T> operator/(const V3<T>& a, std::type_identity_t<T> s) { return {a.x / s, a.y / s, a.z / s}; }
template <class T> inline T dot(const V3<T>& a, const V3<T>& b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
template <class T> inline T norm(const V3<T>& a) { using std::sqrt; return sqrt(dot(a, a)); }
template <class T> inline V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class C, class T> inline V3<T> select(C c, const V3<T>& a, const V3<T>& b) {
  return {select(c, a.x, b.x), select(c, a.y, b.y), select(c, a.z, b.z)};
}

}  // namespace crumble
