// PFC 4 linear contact model (SPEC 2): normal spring Kn, incremental shear spring Ks with
// Coulomb slip. Pure functions: the engine calls them per pair per step, tests call them
// directly. Sign convention: forces returned are those ON j (ball-ball) or ON the ball (wall);
// i (or the wall) receives the opposite, so Newton's third law holds by construction.
#pragma once
#include <algorithm>
#include <cmath>

#include "core/contact_frame.hpp"
#include "core/pair_kinematics.hpp"

namespace crumble {

struct LinearContactParams {
  double Kn;  // N/m, the two bodies' normal stiffnesses in series
  double Ks;  // N/m, shear stiffnesses in series
  double mu;  // Coulomb coefficient, min(mu_i, mu_j) or the stage's value
};

// Stiffness of two springs in series (4e6 and 4e6 give 2e6 N/m).
inline double in_series(double k_a, double k_b) { return k_a * k_b / (k_a + k_b); }

// Stored state of one contact, kept across steps and neighbour-list rebuilds.
struct ContactState {
  Vec3 Fs = Vec3::Zero();  // N, shear force on j, in the contact plane
  Vec3 n = Vec3::Zero();   // unit normal i->j at the last update
  double Fn = 0.0;         // N, normal force at the last update (compressive, >= 0)
  bool active = false;     // overlapping at the last update
};

struct LinearLawResult {
  double Fn;    // N, >= 0
  Vec3 Fs;      // N, new shear force on j
  double slip;  // J, friction dissipation of this step (>= 0)
};

// The force law alone. Un: overlap (> 0); dUs: shear displacement increment of j relative to i
// in the new plane (m); Fs_rot: the stored shear force already carried onto the new plane.
// Friction dissipation (SPEC 7): with the slip part dUs_slip = dUs - dUs_elastic and
// dUs_elastic = -(Fs_new - Fs_rot)/Ks, E_f = -1/2 (Fs_rot + Fs_new) . dUs_slip, which closes
// the energy balance exactly for the trapezoidal work of the shear force. It can come out
// negative only in a step whose shear increment exceeds both the old and the new sliding
// limit (a contact a step old reversing); such a step books 0 and its O(dt^2) mismatch stays
// in the energy residual, so friction never adds energy.
inline LinearLawResult linear_contact_law(const LinearContactParams& p, double Un,
                                          const Vec3& dUs, const Vec3& Fs_rot) {
  LinearLawResult out{p.Kn * Un, Fs_rot - p.Ks * dUs, 0.0};
  const double limit = p.mu * out.Fn;
  const double F2 = out.Fs.squaredNorm();
  if (F2 > limit * limit) {
    const Vec3 Fs_new = out.Fs * (limit / std::sqrt(F2));
    const Vec3 dUs_slip = dUs + (Fs_new - Fs_rot) / p.Ks;
    out.slip = std::max(0.0, -0.5 * (Fs_rot + Fs_new).dot(dUs_slip));
    out.Fs = Fs_new;
  }
  return out;
}

// The stored state's update shared by ball-ball and ball-wall contacts: carry Fs onto the new
// plane (tilt, then the mean spin `twist` about n), apply the law to the sliding part of the
// relative contact-point velocity V over dt. Returns the force on j (or on the ball).
// V is the motion over [n-1, n], so it is resolved on the mid-step plane (normal n_mid) and the
// sliding then carried onto the end plane n like Fs: the second half of the twist, the half
// tilt by projection (exact to first order in the turn). Resolved on the end plane, the
// increment misses half the twist and the ledger's trapezoidal work and the stored energy
// part at first order in dt (measured, tests/property/test_ledger_order.cpp).
inline Vec3 update_contact(const LinearContactParams& p, ContactState& s, const Vec3& n,
                           const Vec3& n_mid, double Un, const Vec3& V, double twist, double dt,
                           double& slip) {
  const Vec3 dUs_mid = (V - V.dot(n_mid) * n_mid) * dt;      // m, in the mid-step plane
  const Vec3 dUs_twisted = dUs_mid + (0.5 * twist) * n.cross(dUs_mid);
  const Vec3 dUs = dUs_twisted - n * n.dot(dUs_twisted);     // m, in the end plane
  const Vec3 Fs_rot = s.active ? rotate_onto_plane(s.Fs, s.n, n, twist) : Vec3::Zero();
  const LinearLawResult law = linear_contact_law(p, Un, dUs, Fs_rot);
  s.Fs = law.Fs;
  s.n = n;
  s.Fn = law.Fn;
  s.active = true;
  slip = law.slip;
  return law.Fn * n + law.Fs;
}

struct PairForces {
  Vec3 Fi, Fj;  // N
  Vec3 Ti, Tj;  // N m, about each ball's own centre
  double slip;  // J, friction dissipation of this step
};

// Ball-ball contact for one step, called only while the balls overlap (Un > 0).
// n = (xj - xi)/|xj - xi|, xc = xi + (Ri - Un/2) n, V = velocity of j's contact point relative
// to i's; the stored shear force is rotated onto the new plane before the increment.
inline PairForces contact_linear_step(const LinearContactParams& p, ContactState& s,
                                      const PairKinematics& k, double dt) {
  const Vec3 d = k.xj - k.xi;
  const double dist = d.norm();
  const Vec3 n = d / dist;
  const double Un = k.Ri + k.Rj - dist;
  const Vec3 xc = k.xi + (k.Ri - 0.5 * Un) * n;
  // Mid-step geometry (leapfrog: d(n-1) = d - dt (vj - vi) exactly); xc - xi = ((Ri - Rj) n + d)/2.
  const Vec3 d_mid = d - (0.5 * dt) * (k.vj - k.vi);        // m
  const Vec3 n_mid = d_mid * (1.0 / d_mid.norm());           // the projection normal
  const Vec3 ri_mid = 0.5 * ((k.Ri - k.Rj) * n_mid + d_mid);  // m, arm of i at mid-step
  const Vec3 V = (k.vj + k.wj.cross(ri_mid - d_mid)) - (k.vi + k.wi.cross(ri_mid));
  double slip;
  const Vec3 F = update_contact(p, s, n, n_mid, Un, V, 0.5 * (k.wi + k.wj).dot(n) * dt, dt, slip);
  return {-F, F, (xc - k.xi).cross(-F), (xc - k.xj).cross(F), slip};
}

struct WallForce {
  Vec3 F;       // N, on the ball (the wall gets -F)
  Vec3 T;       // N m, on the ball about its centre
  double slip;  // J
};

// Ball against a rigid plane moving at v_wall; n is the wall's inward unit normal (wall ->
// ball) and Un = R - (x - point).n > 0. The same law, with the wall as body i.
inline WallForce contact_wall_step(const LinearContactParams& p, ContactState& s,
                                   const Vec3& n, double Un, const Vec3& v,
                                   const Vec3& w, double R, const Vec3& v_wall, double dt) {
  const Vec3 arm = -(R - 0.5 * Un) * n;  // from the ball centre to the contact point
  // The plane does not turn; the arm at mid-step, with Un(n-1) = Un + dt (v - v_wall).n.
  const Vec3 arm_mid = -(R - 0.5 * (Un + 0.5 * dt * (v - v_wall).dot(n))) * n;
  const Vec3 V = (v + w.cross(arm_mid)) - v_wall;
  double slip;
  const Vec3 F = update_contact(p, s, n, n, Un, V, 0.5 * w.dot(n) * dt, dt, slip);
  return {F, arm.cross(F), slip};
}

// Stored elastic energy of a contact (SPEC 7 E_strain term), J.
inline double contact_energy(const LinearContactParams& p, const ContactState& s) {
  return 0.5 * (s.Fn * s.Fn / p.Kn + s.Fs.squaredNorm() / p.Ks);
}

}  // namespace crumble
