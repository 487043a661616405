// The state of two balls that a pair law (contact or bond) needs at one step.
#pragma once
#include "core/v3.hpp"

namespace crumble {

// Positions at step n, velocities and spins at the half step n-1/2 (leapfrog, MODEL (2)-(3)).
struct PairKinematics {
  Vec3 xi, xj;  // m
  Vec3 vi, vj;  // m/s
  Vec3 wi, wj;  // rad/s
  double Ri, Rj;  // m
};

// The same over the number type T of the laws (core/v3.hpp): T = double is one pair; the
// lanes of several pairs are gathered in lanes/two_balls_lanes.hpp.
template <class T>
struct TwoBalls {
  V3<T> xi, xj, vi, vj, wi, wj;
  T Ri, Rj;
};
inline TwoBalls<double> two_balls(const PairKinematics& k) {
  return {V3<double>(k.xi), V3<double>(k.xj), V3<double>(k.vi), V3<double>(k.vj),
          V3<double>(k.wi), V3<double>(k.wj), k.Ri, k.Rj};
}

}  // namespace crumble
