// The state of two balls that a pair law (contact or bond) needs at one step.
#pragma once
#include "core/lanes.hpp"

namespace crumble {

// Positions at step n, velocities and spins at the half step n-1/2 (leapfrog, MODEL (2)-(3)).
struct PairKinematics {
  Vec3 xi, xj;  // m
  Vec3 vi, vj;  // m/s
  Vec3 wi, wj;  // rad/s
  double Ri, Rj;  // m
};

// The same for one pair (T = double) or several at once (T = Lane2 or Lane4, core/lanes.hpp).
template <class T>
struct PairLanes {
  V3<T> xi, xj, vi, vj, wi, wj;
  T Ri, Rj;
};
inline PairLanes<double> pair_lanes(const PairKinematics& k) {
  return {V3<double>(k.xi), V3<double>(k.xj), V3<double>(k.vi), V3<double>(k.vj),
          V3<double>(k.wi), V3<double>(k.wj), k.Ri, k.Rj};
}
// W pairs, one per lane (any lane type L, W = L::width): lane a from f(a), a reference to a
// PairKinematics.
template <class L, class F>
inline PairLanes<L> pair_lanes(F&& f) {
  return {gather3<L>([&](int a) -> const Vec3& { return f(a).xi; }),
          gather3<L>([&](int a) -> const Vec3& { return f(a).xj; }),
          gather3<L>([&](int a) -> const Vec3& { return f(a).vi; }),
          gather3<L>([&](int a) -> const Vec3& { return f(a).vj; }),
          gather3<L>([&](int a) -> const Vec3& { return f(a).wi; }),
          gather3<L>([&](int a) -> const Vec3& { return f(a).wj; }),
          gather<L>([&](int a) { return f(a).Ri; }), gather<L>([&](int a) { return f(a).Rj; })};
}
// And back, pair by pair.
template <class L>
struct UnpackedPair {
  Unpacked3<L> xi, xj, vi, vj, wi, wj;
  Unpacked<L> Ri, Rj;
  explicit UnpackedPair(const PairLanes<L>& k)
      : xi(k.xi), xj(k.xj), vi(k.vi), vj(k.vj), wi(k.wi), wj(k.wj), Ri(k.Ri), Rj(k.Rj) {}
  PairKinematics operator[](int a) const {
    return {xi[a], xj[a], vi[a], vj[a], wi[a], wj[a], Ri.lane[a], Rj.lane[a]};
  }
};

}  // namespace crumble
