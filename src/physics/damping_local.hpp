// Local (non-viscous, Cundall) damping, MODEL (4): per component k,
//   Fd_k = -alpha |F_k| sign(v_k),
// with v taken at the half step n-1/2 (PFC's choice: the velocity the step starts from).
// It opposes the motion component by component, so Fd . v <= 0: it never adds energy.
#pragma once
#include <cmath>

#include "core/v3.hpp"

namespace crumble {

// F: the unbalanced force (or moment) on a ball; v: its velocity (or spin) at n-1/2;
// alpha in [0, 1). Returns the damping force (or moment). Over the number type T (core/v3.hpp) as
// the pair laws: T = double for one ball, a lane type of src/lanes/ for consecutive balls.
template <class T>
inline V3<T> local_damping(T alpha, const V3<T>& F, const V3<T>& v) {
  // Written without branches: the sign of a velocity component is a coin toss for the branch
  // predictor, and six mispredictions per ball cost more than the rest of the update.
  // -copysign(alpha |F_k|, v_k) is the value of the formula for v_k != 0; v_k = 0 (or NaN)
  // gives 0.
  using std::abs;
  using std::copysign;
  auto one = [&](T F_k, T v_k) { return select(abs(v_k) > T(0.0), -copysign(alpha * abs(F_k), v_k), T(0.0)); };
  return {one(F.x, v.x), one(F.y, v.y), one(F.z, v.z)};
}
inline Vec3 local_damping(double alpha, const Vec3& F, const Vec3& v) {
  return local_damping(alpha, V3<double>(F), V3<double>(v)).vec();
}

}  // namespace crumble
