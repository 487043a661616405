// Parallel bond of Potyondy & Cundall (2004) as in PFC 4 (SPEC section 3): a disc of cement of
// radius Rb = lambda min(Ri, Rj) glued to both balls, carrying a normal force, a shear force, a
// twisting moment and a bending moment that grow incrementally with the relative motion of the
// two balls, and breaking for good when its peak tensile or shear stress reaches the strength.
//
// Conventions (SPEC 2, 3): i < j; n = (xj - xi)/|xj - xi| points from i to j; the bond acts at
// the contact point xc = xi + (Ri + g/2) n, g = |xj - xi| - Ri - Rj, whether or not the balls
// overlap. Stored quantities are those acting on j: F = -Fbn n + Fbs, Mj = Mbn n + Mbs; i gets
// the opposite force and moment, so Newton's third law holds by construction. The kernel is
// header-inline and allocation-free: the engine calls it for every bond at every step.
//
// Cost of bond_parallel_step (g++ 12 -O2, counted in the generated code): about 330
// floating-point operations (172 scalar and 79 two-wide SSE2 add/sub/mul, the rare break
// branch included), 3 sqrt and 8 divisions on the path without a break; by hand: frame 30,
// two rotate_onto_plane 2 x 75, relative motion 60, increments 20, failure check 20, forces
// and moments 40. Measured: about 55 ns of CPU per call in a loop over 1e5 bonds.
#pragma once
#include <cstdint>

#include "core/contact_frame.hpp"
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

// Which criterion of SPEC 3 broke the bond (tensile is checked first).
enum class BreakMode : std::uint8_t { none, tensile, shear };

// PairKinematics (core/pair_kinematics.hpp): positions at step n, v and w at n - 1/2.

struct BondResult {
  Vec3 Fi, Fj;      // N, bond force on i and on j (Fi = -Fj)
  Vec3 Ti, Tj;      // N m, bond moment on each ball about its own centre
  BreakMode broke;  // none, or the mode in which the bond broke at this step
  double released;  // J, stored energy of the bond when it broke at this step (else 0)
};

inline constexpr double bond_pi = 3.14159265358979323846;

// A stress-free bond between two balls at xi and xj (SPEC 3: "created stress-free").
inline BondState make_bond(const Vec3& xi, const Vec3& xj, double Ri, double Rj,
                           double lambda) {
  BondState s;
  s.Rb = lambda * (Ri < Rj ? Ri : Rj);
  const double Rb2 = s.Rb * s.Rb;
  s.A = bond_pi * Rb2;
  s.I = bond_pi * Rb2 * Rb2 / 4.0;
  s.J = bond_pi * Rb2 * Rb2 / 2.0;
  s.inv_A = 1.0 / s.A;
  s.Rb_by_I = s.Rb / s.I;
  s.Rb_by_J = s.Rb / s.J;
  const Vec3 d = xj - xi;
  s.n = d * (1.0 / d.norm());  // as in bond_parallel_step, so an unmoved pair has the same n
  return s;
}

// Pa: largest normal stress on the bond's rim, tension positive (SPEC 3): Fbn / A + |Mbs| Rb / I.
inline double bond_sigma_max(const BondState& s) {
  return s.Fbn * s.inv_A + s.Mbs.norm() * s.Rb_by_I;
}

// Pa: largest shear stress on the bond's rim (SPEC 3): |Fbs| / A + |Mbn| Rb / J.
inline double bond_tau_max(const BondState& s) {
  const double Mbn_abs = s.Mbn < 0.0 ? -s.Mbn : s.Mbn;
  return s.Fbs.norm() * s.inv_A + Mbn_abs * s.Rb_by_J;
}

// J: elastic energy stored in one bond (SPEC 7, E_bond term); 0 for a broken bond, which
// stores nothing (its energy was booked as released at the step it broke).
inline double bond_energy(const BondParams& p, const BondState& s) {
  if (!s.intact) return 0.0;
  return 0.5 * (s.Fbn * s.Fbn / (p.kn_bar * s.A) + s.Fbs.squaredNorm() / (p.ks_bar * s.A) +
                s.Mbn * s.Mbn / (p.ks_bar * s.J) + s.Mbs.squaredNorm() / (p.kn_bar * s.I));
}

// One step of the bond (SPEC 3). Order: new frame, rotation of the stored shear force and
// bending moment onto it, increments from the relative motion over the step, failure, forces.
// flatten: g++ -O2 otherwise leaves the two rotate_onto_plane calls out of line; inlined they
// can share work (about 10% faster, and value-neutral under -ffp-contract=off).
[[gnu::flatten]] inline BondResult bond_parallel_step(const BondParams& p, BondState& s,
                                                      const PairKinematics& k, double dt) {
  BondResult out{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), BreakMode::none, 0.0};
  if (!s.intact) return out;

  // Frame at step n (SPEC 2). |xj - xi| > 0: bonded balls are never concentric.
  const Vec3 d = k.xj - k.xi;
  const double L = d.norm();  // m
  const Vec3 n = d * (1.0 / L);
  const double g = L - k.Ri - k.Rj;           // m, gap (negative: overlap)
  const Vec3 xc = k.xi + (k.Ri + 0.5 * g) * n;  // m, contact point
  const Vec3 ri = xc - k.xi;                  // m, arm of i
  const Vec3 rj = xc - k.xj;                  // m, arm of j

  // Carry the stored tangential vectors onto the new plane: tilt from s.n to n, then twist by
  // the mean spin of the two balls about n over the step (PFC 4; core/contact_frame.hpp).
  const double twist = 0.5 * (k.wi + k.wj).dot(n) * dt;  // rad
  s.Fbs = rotate_onto_plane(s.Fbs, s.n, n, twist);
  s.Mbs = rotate_onto_plane(s.Mbs, s.n, n, twist);
  s.n = n;

  // Relative motion over the step (SPEC 3), resolved on the frame at the middle of the step:
  // v(n-1/2) dt moved the balls between the frames of steps n-1 and n, and leapfrog gives the
  // mid-step centre line exactly, d_mid = (d(n) + d(n-1))/2 = d - dt/2 (vj - vi). Resolved on
  // the end-of-step frame instead, a rigidly turning bond opens by L (w dt)^2 / 2 per step, the
  // lever arms are half an increment long and the increment misses half the twist: each leaves
  // the ledger's trapezoidal work and the stored energy apart at first order in dt (measured,
  // tests/property/test_ledger_order.cpp). xc_mid - xi = ((Ri - Rj) n_mid + d_mid)/2.
  const Vec3 d_mid = d - (0.5 * dt) * (k.vj - k.vi);       // m
  const Vec3 n_mid = d_mid * (1.0 / d_mid.norm());          // the projection normal
  const Vec3 ri_mid = 0.5 * ((k.Ri - k.Rj) * n_mid + d_mid);  // m, arm of i at mid-step
  const Vec3 rj_mid = ri_mid - d_mid;                       // m, arm of j at mid-step
  const Vec3 V = (k.vj + k.wj.cross(rj_mid)) - (k.vi + k.wi.cross(ri_mid));  // m/s
  const double Vn = V.dot(n_mid);
  const double dUn = Vn * dt;              // m, opening positive
  const Vec3 dTheta = (k.wj - k.wi) * dt;  // rad, relative rotation of j
  const double dTn = dTheta.dot(n_mid);    // rad, twist
  // Sliding and bending lie in the mid plane; carried onto the end plane like the stored
  // vectors: the second half of the twist, then the half tilt by projection (both exact to
  // first order in the turn, which is all second order in the ledger needs).
  auto onto_end_plane = [&](const Vec3& u_mid) {
    const Vec3 u = u_mid + (0.5 * twist) * n.cross(u_mid);
    return Vec3(u - n * n.dot(u));
  };
  const Vec3 dUs = onto_end_plane((V - Vn * n_mid) * dt);  // m, sliding of j
  const Vec3 dTs = onto_end_plane(dTheta - dTn * n_mid);   // rad, bending

  // Increments (SPEC 3): each resists its own motion.
  s.Fbn += (p.kn_bar * s.A) * dUn;
  s.Fbs -= (p.ks_bar * s.A) * dUs;
  s.Mbn -= (p.ks_bar * s.J) * dTn;
  s.Mbs -= (p.kn_bar * s.I) * dTs;

  // Failure (SPEC 3), checked after the update; a bond that fails carries nothing this step.
  if (p.breakable) {
    if (bond_sigma_max(s) >= p.sigma_c) {
      out.broke = BreakMode::tensile;
    } else if (bond_tau_max(s) >= p.tau_c) {
      out.broke = BreakMode::shear;
    }
    if (out.broke != BreakMode::none) {
      // Released energy (SPEC 7), booked as E_bond_released by the caller: the bond's energy
      // at the middle of the step in which it broke, E_new + 1/2 F_new . d (d: this step's
      // increments, F.d = -Fbn dUn + Fbs.dUs + Mbn dTn + Mbs.dTs). The ledger books the balls'
      // work over [n-1, n] trapezoidally and the broken bond applies nothing at n, so this is
      // what the balls did not get back; releasing E_new instead would leave 1/2 F_new . d in
      // the residual at every break, an error of first order in dt. For a pure mode it equals
      // sqrt(E_old E_new); it is within one increment of the energy at the strength.
      out.released = bond_energy(p, s) +
                     0.5 * (-s.Fbn * dUn + s.Fbs.dot(dUs) + s.Mbn * dTn + s.Mbs.dot(dTs));
      s.intact = false;
      return out;
    }
  }

  // Force and moment on j, and their reactions on i (SPEC 3): tension pulls j back towards i.
  const Vec3 F = -s.Fbn * n + s.Fbs;  // N, on j
  const Vec3 Mj = s.Mbn * n + s.Mbs;  // N m, on j
  out.Fj = F;
  out.Fi = -F;
  out.Tj = rj.cross(F) + Mj;
  out.Ti = ri.cross(-F) - Mj;
  return out;
}

}  // namespace crumble
