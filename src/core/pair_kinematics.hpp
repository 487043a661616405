// The state of two balls that a pair law (contact or bond) needs at one step.
#pragma once
#include "core/lanes.hpp"

namespace crumble {

// Positions at step n, velocities and spins at the half step n-1/2 (leapfrog, SPEC 1).
struct PairKinematics {
  Vec3 xi, xj;  // m
  Vec3 vi, vj;  // m/s
  Vec3 wi, wj;  // rad/s
  double Ri, Rj;  // m
};

// The same for one pair (T = double) or two pairs at once (T = Lane2, core/lanes.hpp).
template <class T>
struct PairLanes {
  V3<T> xi, xj, vi, vj, wi, wj;
  T Ri, Rj;
};
inline PairLanes<double> pair_lanes(const PairKinematics& k) {
  return {V3<double>(k.xi), V3<double>(k.xj), V3<double>(k.vi), V3<double>(k.vj),
          V3<double>(k.wi), V3<double>(k.wj), k.Ri, k.Rj};
}
inline PairLanes<Lane2> pair_lanes(const PairKinematics& a, const PairKinematics& b) {
  return {lanes(a.xi, b.xi), lanes(a.xj, b.xj), lanes(a.vi, b.vi), lanes(a.vj, b.vj),
          lanes(a.wi, b.wi), lanes(a.wj, b.wj), Lane2::of(a.Ri, b.Ri), Lane2::of(a.Rj, b.Rj)};
}

}  // namespace crumble
