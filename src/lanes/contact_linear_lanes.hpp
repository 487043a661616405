// The linear contact law (physics/contact_linear.hpp) on W overlapping pairs at once, one per
// lane (any lane type L of lanes/, W = L::width): the pairs' constants and stored states moved
// into lanes, one contact_step on all of them, and the results moved back.
#pragma once
#include "lanes/lane2.hpp"
#include "lanes/two_balls_lanes.hpp"
#include "physics/contact_linear.hpp"

namespace crumble {

template <class L>
inline LinearContact<L> linear_contacts(const LinearContactParams* const* p, ContactState* const* s) {
  return {gather<L>([&](int a) { return p[a]->Kn; }), gather<L>([&](int a) { return p[a]->Ks; }),
          gather<L>([&](int a) { return p[a]->mu; }),
          gather3<L>([&](int a) -> const Vec3& { return s[a]->Fs; }),
          gather3<L>([&](int a) -> const Vec3& { return s[a]->n; }),
          gather<L>([&](int a) { return s[a]->Fn; }),
          gather_mask<L>([&](int a) { return s[a]->active; })};
}
template <class L>
inline void store(const LinearContact<L>& c, ContactState* const* s) {
  const Unpacked3<L> Fs(c.Fs), n(c.n);
  const Unpacked<L> Fn(c.Fn);
  for (int a = 0; a < L::width; ++a) {
    s[a]->Fs = Fs[a]; s[a]->n = n[a]; s[a]->Fn = Fn.lane[a]; s[a]->active = true;
  }
}

// p and s hold W entries, lane a of k is pair a's kinematics; result(a, F) receives pair a's
// PairForces, in lane order (a callback: inlined, the forces go from the lanes to the balls
// without a round trip through memory). Bit for bit W contact_linear_step calls
// (tests/property/test_contact_linear.cpp, TwoLanesAreTwoSingleSteps, FourLanesAreFourSingleSteps).
template <class L, class Result>
inline void contact_linear_steps(const LinearContactParams* const* p, ContactState* const* s,
                                 const TwoBalls<L>& k, double dt, Result&& result) {
  LinearContact<L> c = linear_contacts<L>(p, s);
  const ContactStep<L> r = contact_step(c, k, dt);
  store(c, s);
  const Unpacked3<L> Fj(r.Fj), Ti(r.Ti), Tj(r.Tj);
  const Unpacked<L> slip(r.slip);
  for (int a = 0; a < L::width; ++a) result(a, PairForces{-Fj[a], Fj[a], Ti[a], Tj[a], slip.lane[a]});
}

}  // namespace crumble
