// The kinematics of W pairs (core/pair_kinematics.hpp) moved into lanes, one pair per lane (any
// lane type L of lanes/, W = L::width), and back.
#pragma once
#include "core/pair_kinematics.hpp"
#include "lanes/lane2.hpp"

namespace crumble {

// W pairs, one per lane (any lane type L, W = L::width): lane a from f(a), a reference to a
// PairKinematics.
template <class L, class F>
inline TwoBalls<L> two_balls(F&& f) {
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
  explicit UnpackedPair(const TwoBalls<L>& k)
      : xi(k.xi), xj(k.xj), vi(k.vi), vj(k.vj), wi(k.wi), wj(k.wj), Ri(k.Ri), Rj(k.Rj) {}
  PairKinematics operator[](int a) const {
    return {xi[a], xj[a], vi[a], vj[a], wi[a], wj[a], Ri.lane[a], Rj.lane[a]};
  }
};

}  // namespace crumble
