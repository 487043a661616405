// The parallel bond (physics/bond_parallel.hpp) on W intact bonds at once, one per lane (any
// lane type L of lanes/, W = L::width): the bonds' constants and stored states moved into
// lanes, one bond_step on all of them, the failure check, and the results moved back.
#pragma once
#include <cstddef>

#include "lanes/lane2.hpp"
#include "lanes/two_balls_lanes.hpp"
#include "physics/bond_parallel.hpp"

namespace crumble {

// W bonds, one per lane. The stored fields from A to n are laid out in a row (checked below),
// so they move between the bonds and the lanes as rows (load_rows, store_rows: a transpose,
// not a gather per field).
template <class L>
inline ParallelBond<L> parallel_bonds(const BondParams* const* p, BondState* const* s) {
  const double* row[L::width];
  for (int a = 0; a < L::width; ++a) row[a] = &s[a]->A;
  L v[16];  // A I J inv_A Rb_by_I Rb_by_J Fbn Fbs.x Fbs.y Fbs.z Mbn Mbs.x Mbs.y Mbs.z n.x n.y
  load_rows<16>(row, v);
  const L nz = gather<L>([&](int a) { return s[a]->n.z(); });
  const L kn = gather<L>([&](int a) { return p[a]->kn_bar; });
  const L ks = gather<L>([&](int a) { return p[a]->ks_bar; });
  return {kn * v[0], ks * v[0], ks * v[2], kn * v[1], v[3], v[4], v[5], v[6], v[10],
          {v[7], v[8], v[9]}, {v[11], v[12], v[13]}, {v[14], v[15], nz}};
}
template <class L>
inline void store(const ParallelBond<L>& b, BondState* const* s) {
  double* row[L::width];
  for (int a = 0; a < L::width; ++a) row[a] = &s[a]->Fbn;
  const L v[8] = {b.Fbn, b.Fbs.x, b.Fbs.y, b.Fbs.z, b.Mbn, b.Mbs.x, b.Mbs.y, b.Mbs.z};
  store_rows<8>(row, v);
  for (int a = 0; a < L::width; ++a) row[a] = s[a]->n.data();
  const L n[2] = {b.n.x, b.n.y};
  store_rows<2>(row, n);
  const Unpacked<L> nz(b.n.z);
  for (int a = 0; a < L::width; ++a) s[a]->n.z() = nz.lane[a];
}
// The row that parallel_bonds and store read and write.
static_assert(offsetof(BondState, I) == offsetof(BondState, A) + 8 &&
              offsetof(BondState, J) == offsetof(BondState, A) + 16 &&
              offsetof(BondState, inv_A) == offsetof(BondState, A) + 24 &&
              offsetof(BondState, Rb_by_I) == offsetof(BondState, A) + 32 &&
              offsetof(BondState, Rb_by_J) == offsetof(BondState, A) + 40 &&
              offsetof(BondState, Fbn) == offsetof(BondState, A) + 48 &&
              offsetof(BondState, Fbs) == offsetof(BondState, A) + 56 &&
              offsetof(BondState, Mbn) == offsetof(BondState, A) + 80 &&
              offsetof(BondState, Mbs) == offsetof(BondState, A) + 88 &&
              offsetof(BondState, n) == offsetof(BondState, A) + 112 && sizeof(Vec3) == 24,
              "BondState: the fields from A to n must follow one another (parallel_bonds, store)");
// A step's outputs taken apart by lane.
template <class L>
struct UnpackedBondStep {
  Unpacked3<L> Fj, Ti, Tj, dUs, dTs;
  Unpacked<L> sigma_max, tau_max, dUn, dTn;
  explicit UnpackedBondStep(const BondStep<L>& r)
      : Fj(r.Fj), Ti(r.Ti), Tj(r.Tj), dUs(r.dUs), dTs(r.dTs), sigma_max(r.sigma_max),
        tau_max(r.tau_max), dUn(r.dUn), dTn(r.dTn) {}
  BondStep<double> operator[](int a) const {
    return {V3<double>(Fj[a]), V3<double>(Ti[a]), V3<double>(Tj[a]), sigma_max.lane[a],
            tau_max.lane[a], dUn.lane[a], dTn.lane[a], V3<double>(dUs[a]), V3<double>(dTs[a])};
  }
};

// W bonds at once on the W lanes of the same kernel (L = Lane2: W = 2; L = Lane4 from an AVX
// caller, lanes/lane4.hpp: W = 4; L = Lane8 from an AVX-512 caller, lanes/lane8.hpp:
// W = 8): p and s hold W entries, lane a of k is bond a's
// kinematics; result(a, r) receives bond a's BondResult, in lane order. Bit for bit the
// results of W calls of bond_parallel_step (tests/property/test_bond_parallel.cpp,
// TwoLanesAreTwoSingleSteps, FourLanesAreFourSingleSteps), and faster: each instruction does
// the work of W bonds (above). A callback rather than an array of results: inlined,
// the results go from the lanes to the balls without a round trip through memory.
template <class L, class Result>
inline void bond_parallel_steps(const BondParams* const* p, BondState* const* s,
                                const TwoBalls<L>& k, double dt, Result&& result) {
  bool intact = true;
  for (int a = 0; a < L::width; ++a) intact = intact && s[a]->intact;
  if (!intact) {  // not in the engine, which steps only intact bonds on lanes
    const UnpackedPair<L> one(k);
    for (int a = 0; a < L::width; ++a) result(a, bond_parallel_step(*p[a], *s[a], one[a], dt));
    return;
  }
  ParallelBond<L> b = parallel_bonds<L>(p, s);
  const BondStep<L> r = bond_step(b, k, dt);
  store(b, s);
  // Breaks are rare: while no lane fails, the forces and moments are all that leave the lanes
  // (what bond_outcome returns for a bond that holds). The check is bond_fails on all lanes at
  // once: the same exact compares, so the same outcome in every lane.
  const L sigma_c = gather<L>([&](int a) { return p[a]->sigma_c; });
  const L tau_c = gather<L>([&](int a) { return p[a]->tau_c; });
  const auto breakable = gather_mask<L>([&](int a) { return p[a]->breakable; });
  if (any(breakable & ((r.sigma_max >= sigma_c) | (r.tau_max >= tau_c)))) {
    const UnpackedBondStep<L> lane(r);
    for (int a = 0; a < L::width; ++a) result(a, bond_outcome(*p[a], *s[a], lane[a]));
    return;
  }
  const Unpacked3<L> Fj(r.Fj), Ti(r.Ti), Tj(r.Tj);
  for (int a = 0; a < L::width; ++a)
    result(a, BondResult{-Fj[a], Fj[a], Ti[a], Tj[a], BreakMode::none, 0.0});
}

}  // namespace crumble
