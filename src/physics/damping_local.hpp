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
  // Written without branches: the sign of a velocity component is a coin toss for the branch
  // predictor, and six mispredictions per ball cost more than the rest of the update.
  // -copysign(alpha |F_k|, v_k) is the value of the formula for v_k != 0; v_k = 0 (or NaN)
  // gives 0.
  Vec3 d;
  for (int k = 0; k < 3; ++k) {
    const double opposed = -std::copysign(alpha * std::abs(F[k]), v[k]);
    d[k] = std::abs(v[k]) > 0.0 ? opposed : 0.0;
  }
  return d;
}

}  // namespace crumble
