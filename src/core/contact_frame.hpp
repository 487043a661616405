// Carrying a tangential vector (stored shear force, bending moment) from the old contact plane
// to the new one, as PFC 4 does (Potyondy & Cundall 2004, Sec. 2.2): first rotate about the
// common normal of the old and new planes (n_old x n_new), then about the new normal by the
// mean spin of the two bodies about it.
//
// Both rotations are exact rotations (they keep |v|), written without libm calls so that the
// result is bit-identical on every x86-64 CPU (glibc's sin/cos pick CPU-specific paths):
// - the first uses Rodrigues' formula with the unnormalised axis k = n_old x n_new, where
//   sin = |k| and cos = n_old . n_new:  v' = c v + k x v + k (k . v) / (1 + c);
// - the second uses the Cayley (rational) rotation by 2 atan(theta/2) = theta + O(theta^3),
//   with theta = 1/2 (w_i + w_j) . n dt, a rotation angle that is tiny per step.
#pragma once
#include "core/v3.hpp"

namespace crumble {

// v: a vector in the old plane (v . n_old = 0); n_old, n_new: unit normals;
// twist_angle: rotation about n_new (rad, right-handed).
// Returns v carried onto the new plane, its normal component removed to stop rounding drift.
// Written over the number type T (core/v3.hpp), as the laws that call it.
template <class T>
inline V3<T> rotate_onto_plane(const V3<T>& v, const V3<T>& n_old, const V3<T>& n_new,
                               T twist_angle) {
  const T c = dot(n_old, n_new);
  const V3<T> k = cross(n_old, n_new);
  const V3<T> tilted = c * v + cross(k, v) + k * (dot(k, v) / (T(1.0) + c));
  // Normals cannot flip by more than 120 degrees in one step of a valid run; beyond that
  // (and at c = -1, where the division is 1/0) the tilt is left out.
  const V3<T> r = select(c > T(-0.5), tilted, v);
  const T t = T(0.5) * twist_angle;  // Cayley: cos = (1-t^2)/(1+t^2), sin = 2t/(1+t^2)
  const T inv = T(1.0) / (T(1.0) + t * t);
  const V3<T> r2 = ((T(1.0) - t * t) * inv) * r + (T(2.0) * t * inv) * cross(n_new, r);
  return r2 - n_new * dot(n_new, r2);
}

inline Vec3 rotate_onto_plane(const Vec3& v, const Vec3& n_old, const Vec3& n_new,
                              double twist_angle) {
  return rotate_onto_plane(V3<double>(v), V3<double>(n_old), V3<double>(n_new), twist_angle).vec();
}

}  // namespace crumble
