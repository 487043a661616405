// Local (non-viscous, Cundall) damping, SPEC 1: per component k,
//   Fd_k = -alpha |F_k| sign(v_k),
// with v taken at the half step n-1/2 (PFC's choice: the velocity the step starts from).
// It opposes the motion component by component, so Fd . v <= 0: it never adds energy.
#pragma once
#include <cmath>

#include "core/vec.hpp"

namespace crumble {

// F: the unbalanced force (or moment) on a ball; v: its velocity (or spin) at n-1/2;
// alpha in [0, 1). Returns the damping force (or moment).
inline Vec3 local_damping(double alpha, const Vec3& F, const Vec3& v) {
  Vec3 d;
  for (int k = 0; k < 3; ++k)
    d[k] = v[k] > 0.0 ? -alpha * std::abs(F[k]) : v[k] < 0.0 ? alpha * std::abs(F[k]) : 0.0;
  return d;
}

}  // namespace crumble
