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
#include "core/vec.hpp"

namespace crumble {

// v: a vector in the old plane (v . n_old = 0); n_old, n_new: unit normals;
// twist_angle: rotation about n_new (rad, right-handed).
// Returns v carried onto the new plane, its normal component removed to stop rounding drift.
inline Vec3 rotate_onto_plane(const Vec3& v, const Vec3& n_old, const Vec3& n_new,
                              double twist_angle) {
  const double c = n_old.dot(n_new);
  Vec3 r = v;
  if (c > -0.5) {  // normals cannot flip by more than 120 degrees in one step of a valid run
    const Vec3 k = n_old.cross(n_new);
    r = c * v + k.cross(v) + k * (k.dot(v) / (1.0 + c));
  }
  const double t = 0.5 * twist_angle;  // Cayley: cos = (1-t^2)/(1+t^2), sin = 2t/(1+t^2)
  const double inv = 1.0 / (1.0 + t * t);
  r = ((1.0 - t * t) * inv) * r + (2.0 * t * inv) * n_new.cross(r);
  return r - n_new * n_new.dot(r);
}

}  // namespace crumble
