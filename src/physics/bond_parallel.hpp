// Parallel bond of Potyondy & Cundall (2004) as in PFC 4 (MODEL section 3): a disc of cement of
// radius Rb = lambda min(Ri, Rj) glued to both balls, carrying a normal force, a shear force, a
// twisting moment and a bending moment that grow incrementally with the relative motion of the
// two balls, and breaking for good when its peak tensile or shear stress reaches the strength.
//
// Conventions (MODEL section 0, (23)): i < j; n = (xj - xi)/|xj - xi| points from i to j; the bond acts at
// the contact point xc = xi + (Ri + g/2) n, g = |xj - xi| - Ri - Rj, whether or not the balls
// overlap. Stored quantities are those acting on j: F = -Fbn n + Fbs, Mj = Mbn n + Mbs; i gets
// the opposite force and moment, so Newton's third law holds by construction. The kernel is
// header-inline and allocation-free: the engine calls it for every bond at every step.
//
// Cost (g++ 12 -O2): about 330 floating-point operations per bond, 4 sqrt and 5 divisions on
// the path without a break. The kernel is written once over lanes (core/lanes.hpp):
// bond_parallel_step runs it on one bond, bond_parallel_steps on two (SSE2) or four (AVX) at
// once with the same bits. In a hot loop over 2,000 bonds held in lanes: 82 ns per bond one at
// a time, 36-54 two at a time, 17-18 four at a time in one AVX register (four lanes in two
// SSE2 registers took 70: spills). Of the two-lane 54, carrying Fbs and Mbs onto the new plane
// takes 13 and the mid-step normal 6 (measured by leaving each out). In the engine the moves
// between the bonds, the balls and the lanes cost about as much again (bond_pass, src/engine/forces.cpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <numbers>

#include "core/contact_frame.hpp"
#include "core/lanes.hpp"
#include "core/pair_kinematics.hpp"
#include "core/vec.hpp"

namespace crumble {

struct BondParams {
  double kn_bar = 0.0;   // N/m^3, normal stiffness per unit area
  double ks_bar = 0.0;   // N/m^3, shear stiffness per unit area
  double sigma_c = 0.0;  // Pa, tensile strength
  double tau_c = 0.0;    // Pa, shear strength
  bool breakable = true;  // false: the uncrushable comparison (paper Fig. 8b)
};

struct BondState {
  double Rb = 0.0;  // m, bond radius lambda min(Ri, Rj), fixed at creation
  double A = 0.0;   // m^2, area pi Rb^2
  double I = 0.0;   // m^4, second moment of area pi Rb^4 / 4
  double J = 0.0;   // m^4, polar moment of area pi Rb^4 / 2
  // Reciprocals fixed at creation, so the per-step stress check needs no division.
  double inv_A = 0.0;     // 1/m^2
  double Rb_by_I = 0.0;   // 1/m^3
  double Rb_by_J = 0.0;   // 1/m^3
  double Fbn = 0.0;            // N, normal force, tension positive
  Vec3 Fbs = Vec3::Zero();     // N, shear force on j, in the bond plane
  double Mbn = 0.0;            // N m, twisting moment on j (about n)
  Vec3 Mbs = Vec3::Zero();     // N m, bending moment on j, in the bond plane
  Vec3 n = Vec3::UnitX();      // unit normal i->j at the last update (old plane for rotation)
  bool intact = true;          // false once broken; a broken bond keeps its forces at failure
                               // for the break log, but they no longer act
};

// Which criterion of MODEL (28) broke the bond (tensile is checked first).
enum class BreakMode : std::uint8_t { none, tensile, shear };

// PairKinematics (core/pair_kinematics.hpp): positions at step n, v and w at n - 1/2.

struct BondResult {
  Vec3 Fi, Fj;      // N, bond force on i and on j (Fi = -Fj)
  Vec3 Ti, Tj;      // N m, bond moment on each ball about its own centre
  BreakMode broke;  // none, or the mode in which the bond broke at this step
  double released;  // J, stored energy of the bond when it broke at this step (else 0)
};

// A stress-free bond between two balls at xi and xj (MODEL (22)).
inline BondState make_bond(const Vec3& xi, const Vec3& xj, double Ri, double Rj,
                           double lambda) {
  BondState s;
  s.Rb = lambda * (Ri < Rj ? Ri : Rj);
  const double Rb2 = s.Rb * s.Rb;
  s.A = std::numbers::pi * Rb2;
  s.I = std::numbers::pi * Rb2 * Rb2 / 4.0;
  s.J = std::numbers::pi * Rb2 * Rb2 / 2.0;
  s.inv_A = 1.0 / s.A;
  s.Rb_by_I = s.Rb / s.I;
  s.Rb_by_J = s.Rb / s.J;
  const Vec3 d = xj - xi;
  s.n = d * (1.0 / d.norm());  // as in bond_parallel_step, so an unmoved pair has the same n
  return s;
}

// Pa: largest normal stress on the bond's rim, tension positive (MODEL (27)): Fbn / A + |Mbs| Rb / I.
inline double bond_sigma_max(const BondState& s) {
  return s.Fbn * s.inv_A + s.Mbs.norm() * s.Rb_by_I;
}

// Pa: largest shear stress on the bond's rim (MODEL (27)): |Fbs| / A + |Mbn| Rb / J.
inline double bond_tau_max(const BondState& s) {
  const double Mbn_abs = s.Mbn < 0.0 ? -s.Mbn : s.Mbn;
  return s.Fbs.norm() * s.inv_A + Mbn_abs * s.Rb_by_J;
}

// J: elastic energy stored in one bond (MODEL (55)); 0 for a broken bond, which
// stores nothing (its energy was booked as released at the step it broke).
inline double bond_energy(const BondParams& p, const BondState& s) {
  if (!s.intact) return 0.0;
  return 0.5 * (s.Fbn * s.Fbn / (p.kn_bar * s.A) + s.Fbs.squaredNorm() / (p.ks_bar * s.A) +
                s.Mbn * s.Mbn / (p.ks_bar * s.J) + s.Mbs.squaredNorm() / (p.kn_bar * s.I));
}

// What one step of a bond reads and updates, one lane per bond (T = double: one bond;
// T = Lane2: two bonds at once, core/lanes.hpp).
template <class T>
struct BondLanes {
  T kn_A, ks_A;        // N/m: kn_bar A and ks_bar A
  T ks_J, kn_I;        // N m/rad: ks_bar J (twisting) and kn_bar I (bending)
  T inv_A, Rb_by_I, Rb_by_J;  // for the rim stresses
  T Fbn, Mbn;          // the stored state of BondState
  V3<T> Fbs, Mbs, n;
};

template <class T>
struct BondLanesStep {
  V3<T> Fj;              // N, force on j (i gets -Fj)
  V3<T> Ti, Tj;          // N m, moments on i and j about their own centres
  T sigma_max, tau_max;  // Pa, rim stresses after the update (failure check)
  T dUn, dTn;            // m, rad: this step's opening and twist
  V3<T> dUs, dTs;        // m, rad: this step's sliding and bending
};

// One step of the bond (MODEL (23)-(27)). Order: new frame, rotation of the stored shear force and
// bending moment onto it, increments from the relative motion over the step, forces, and the
// stresses for the failure check that bond_parallel_step makes.
template <class T>
inline BondLanesStep<T> bond_lanes_step(BondLanes<T>& s, const PairLanes<T>& k, double dt) {
  using std::abs;
  BondLanesStep<T> out;
  // Frame at step n (MODEL (23)). |xj - xi| > 0: bonded balls are never concentric.
  const V3<T> d = k.xj - k.xi;
  const T L = norm(d);  // m
  const V3<T> n = d * (T(1.0) / L);
  const T g = L - k.Ri - k.Rj;                  // m, gap (negative: overlap)
  const V3<T> xc = k.xi + (k.Ri + T(0.5) * g) * n;  // m, contact point
  const V3<T> ri = xc - k.xi;                   // m, arm of i
  const V3<T> rj = xc - k.xj;                   // m, arm of j

  // Carry the stored tangential vectors onto the new plane: tilt from s.n to n, then twist by
  // the mean spin of the two balls about n over the step (PFC 4; core/contact_frame.hpp).
  const T twist = T(0.5) * dot(k.wi + k.wj, n) * T(dt);  // rad
  s.Fbs = rotate_onto_plane(s.Fbs, s.n, n, twist);
  s.Mbs = rotate_onto_plane(s.Mbs, s.n, n, twist);
  s.n = n;

  // Relative motion over the step (MODEL (24)), resolved on the frame at the middle of the step:
  // v(n-1/2) dt moved the balls between the frames of steps n-1 and n, and leapfrog gives the
  // mid-step centre line exactly, d_mid = (d(n) + d(n-1))/2 = d - dt/2 (vj - vi). Resolved on
  // the end-of-step frame instead, a rigidly turning bond opens by L (w dt)^2 / 2 per step, the
  // lever arms are half an increment long and the increment misses half the twist: each leaves
  // the ledger's trapezoidal work and the stored energy apart at first order in dt (measured,
  // tests/property/test_ledger_order.cpp). xc_mid - xi = ((Ri - Rj) n_mid + d_mid)/2.
  const V3<T> d_mid = d - T(0.5 * dt) * (k.vj - k.vi);        // m
  const V3<T> n_mid = d_mid * (T(1.0) / norm(d_mid));          // the projection normal
  const V3<T> ri_mid = T(0.5) * ((k.Ri - k.Rj) * n_mid + d_mid);  // m, arm of i at mid-step
  const V3<T> rj_mid = ri_mid - d_mid;                         // m, arm of j at mid-step
  const V3<T> V = (k.vj + cross(k.wj, rj_mid)) - (k.vi + cross(k.wi, ri_mid));  // m/s
  const T Vn = dot(V, n_mid);
  out.dUn = Vn * T(dt);                       // m, opening positive
  const V3<T> dTheta = (k.wj - k.wi) * T(dt);  // rad, relative rotation of j
  out.dTn = dot(dTheta, n_mid);                // rad, twist
  // Sliding and bending lie in the mid plane; carried onto the end plane like the stored
  // vectors: the second half of the twist, then the half tilt by projection (both exact to
  // first order in the turn, which is all second order in the ledger needs).
  auto onto_end_plane = [&](const V3<T>& u_mid) {
    const V3<T> u = u_mid + (T(0.5) * twist) * cross(n, u_mid);
    return u - n * dot(n, u);
  };
  out.dUs = onto_end_plane((V - Vn * n_mid) * T(dt));  // m, sliding of j
  out.dTs = onto_end_plane(dTheta - out.dTn * n_mid);  // rad, bending

  // Increments (MODEL (25)): each resists its own motion.
  s.Fbn = s.Fbn + s.kn_A * out.dUn;
  s.Fbs = s.Fbs - s.ks_A * out.dUs;
  s.Mbn = s.Mbn - s.ks_J * out.dTn;
  s.Mbs = s.Mbs - s.kn_I * out.dTs;

  // Rim stresses (MODEL (27), as bond_sigma_max and bond_tau_max).
  out.sigma_max = s.Fbn * s.inv_A + norm(s.Mbs) * s.Rb_by_I;
  out.tau_max = norm(s.Fbs) * s.inv_A + abs(s.Mbn) * s.Rb_by_J;

  // Force and moment on j, and their reactions on i (MODEL (26)): tension pulls j back towards i.
  out.Fj = -s.Fbn * n + s.Fbs;         // N, on j
  const V3<T> Mj = s.Mbn * n + s.Mbs;  // N m, on j
  out.Tj = cross(rj, out.Fj) + Mj;
  out.Ti = cross(ri, -out.Fj) - Mj;
  return out;
}

// The lanes of one bond.
inline BondLanes<double> bond_lanes(const BondParams& p, const BondState& s) {
  return {p.kn_bar * s.A, p.ks_bar * s.A, p.ks_bar * s.J, p.kn_bar * s.I, s.inv_A,
          s.Rb_by_I, s.Rb_by_J, s.Fbn, s.Mbn, V3<double>(s.Fbs), V3<double>(s.Mbs), V3<double>(s.n)};
}
inline void store(const BondLanes<double>& b, BondState& s) {
  s.Fbn = b.Fbn; s.Mbn = b.Mbn; s.Fbs = b.Fbs.vec(); s.Mbs = b.Mbs.vec(); s.n = b.n.vec();
}

// The same for W bonds, one per lane (any lane type L of core/lanes.hpp, W = L::width). The
// stored fields from A to n are laid out in a row (checked below), so they move between the
// bonds and the lanes as rows (load_rows, store_rows: a transpose, not a gather per field).
template <class L>
inline BondLanes<L> bond_lanes(const BondParams* const* p, BondState* const* s) {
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
inline void store(const BondLanes<L>& b, BondState* const* s) {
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
// The row that bond_lanes and store read and write.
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
              "BondState: the fields from A to n must follow one another (bond_lanes, store)");
// A step's outputs taken apart by lane.
template <class L>
struct UnpackedBondStep {
  Unpacked3<L> Fj, Ti, Tj, dUs, dTs;
  Unpacked<L> sigma_max, tau_max, dUn, dTn;
  explicit UnpackedBondStep(const BondLanesStep<L>& r)
      : Fj(r.Fj), Ti(r.Ti), Tj(r.Tj), dUs(r.dUs), dTs(r.dTs), sigma_max(r.sigma_max),
        tau_max(r.tau_max), dUn(r.dUn), dTn(r.dTn) {}
  BondLanesStep<double> operator[](int a) const {
    return {V3<double>(Fj[a]), V3<double>(Ti[a]), V3<double>(Tj[a]), sigma_max.lane[a],
            tau_max.lane[a], dUn.lane[a], dTn.lane[a], V3<double>(dUs[a]), V3<double>(dTs[a])};
  }
};

// The failure check and the result of one bond's step (s already updated by bond_lanes_step).
// Failure (MODEL (28)) is checked after the update, tensile first; a bond that fails carries
// nothing this step.
inline bool bond_fails(const BondParams& p, double sigma_max, double tau_max) {
  return p.breakable && (sigma_max >= p.sigma_c || tau_max >= p.tau_c);
}
inline BondResult bond_outcome(const BondParams& p, BondState& s, const BondLanesStep<double>& r) {
  BondResult out{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), BreakMode::none, 0.0};
  if (bond_fails(p, r.sigma_max, r.tau_max)) {
    out.broke = r.sigma_max >= p.sigma_c ? BreakMode::tensile : BreakMode::shear;
    // Released energy (MODEL (29)), booked as E_bond_released by the caller: the bond's energy
    // at the middle of the step in which it broke, E_new + 1/2 F_new . d (d: this step's
    // increments, F.d = -Fbn dUn + Fbs.dUs + Mbn dTn + Mbs.dTs). The ledger books the balls'
    // work over [n-1, n] trapezoidally and the broken bond applies nothing at n, so this is
    // what the balls did not get back; releasing E_new instead would leave 1/2 F_new . d in
    // the residual at every break, an error of first order in dt. For a pure mode it equals
    // sqrt(E_old E_new); it is within one increment of the energy at the strength.
    out.released = bond_energy(p, s) + 0.5 * (-s.Fbn * r.dUn + s.Fbs.dot(r.dUs.vec()) +
                                              s.Mbn * r.dTn + s.Mbs.dot(r.dTs.vec()));
    s.intact = false;
    return out;
  }
  out.Fj = r.Fj.vec();
  out.Fi = -out.Fj;
  out.Tj = r.Tj.vec();
  out.Ti = r.Ti.vec();
  return out;
}

// One step of one bond: the pure function the tests call; the engine runs the same kernel
// two bonds at a time (src/engine/forces.cpp, bond_pass), bit-identical.
inline BondResult bond_parallel_step(const BondParams& p, BondState& s, const PairKinematics& k,
                                     double dt) {
  if (!s.intact)
    return {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), BreakMode::none, 0.0};
  BondLanes<double> b = bond_lanes(p, s);
  const BondLanesStep<double> r = bond_lanes_step(b, pair_lanes(k), dt);
  store(b, s);
  return bond_outcome(p, s, r);
}

// W bonds at once on the W lanes of the same kernel (L = Lane2: W = 2; L = Lane4 from an AVX
// caller, core/lanes_avx.hpp: W = 4; L = Lane8 from an AVX-512 caller, core/lanes_avx512.hpp:
// W = 8): p and s hold W entries, lane a of k is bond a's
// kinematics; result(a, r) receives bond a's BondResult, in lane order. Bit for bit the
// results of W calls of bond_parallel_step (tests/property/test_bond_parallel.cpp,
// TwoLanesAreTwoSingleSteps, FourLanesAreFourSingleSteps), and faster: each instruction does
// the work of W bonds (above). A callback rather than an array of results: inlined,
// the results go from the lanes to the balls without a round trip through memory.
template <class L, class Result>
inline void bond_parallel_steps(const BondParams* const* p, BondState* const* s,
                                const PairLanes<L>& k, double dt, Result&& result) {
  bool intact = true;
  for (int a = 0; a < L::width; ++a) intact = intact && s[a]->intact;
  if (!intact) {  // not in the engine, which steps only intact bonds on lanes
    const UnpackedPair<L> one(k);
    for (int a = 0; a < L::width; ++a) result(a, bond_parallel_step(*p[a], *s[a], one[a], dt));
    return;
  }
  BondLanes<L> b = bond_lanes<L>(p, s);
  const BondLanesStep<L> r = bond_lanes_step(b, k, dt);
  store(b, s);
  // Breaks are rare: while no lane fails, the forces and moments are all that leave the lanes
  // (what bond_outcome returns for a bond that holds).
  const Unpacked<L> sigma(r.sigma_max), tau(r.tau_max);
  bool fails = false;
  for (int a = 0; a < L::width; ++a) fails = fails || bond_fails(*p[a], sigma.lane[a], tau.lane[a]);
  if (fails) {
    const UnpackedBondStep<L> lane(r);
    for (int a = 0; a < L::width; ++a) result(a, bond_outcome(*p[a], *s[a], lane[a]));
    return;
  }
  const Unpacked3<L> Fj(r.Fj), Ti(r.Ti), Tj(r.Tj);
  for (int a = 0; a < L::width; ++a)
    result(a, BondResult{-Fj[a], Fj[a], Ti[a], Tj[a], BreakMode::none, 0.0});
}

}  // namespace crumble
