// One contact step under the law a material pair chose in the scene (MODEL sections 2, 2b, 2c):
// the linear or the Hertz-Mindlin springs, each with or without dashpots. A scene whose contacts
// are all linear without dashpots runs the lane kernels of lanes/contact_linear_lanes.hpp instead;
// with a linear law and no dashpots this step does the same operations, so both give the same
// bits (tests/property/test_contact_law.cpp).
#pragma once
#include <algorithm>
#include <cstdint>

#include "physics/contact_hertz_mindlin.hpp"
#include "physics/contact_linear.hpp"
#include "physics/dashpot.hpp"

namespace crumble {

enum class ContactModel : std::uint8_t { linear, hertz_mindlin };

// A material pair's contact law. The linear law's stiffnesses and every law's friction stay in
// the pair's LinearContactParams (Kn, Ks in series; mu under the current stage).
struct ContactLaw {
  ContactModel model = ContactModel::linear;
  HertzMindlinParams hertz{};  // Pa, for hertz_mindlin
  double zeta = 0.0;           // damping ratio of the dashpots (MODEL (61)), 0: none
  bool no_tension = false;     // keep the total normal force >= 0
};

// What a contact under a ContactLaw keeps beyond ContactState (whose Fn is the spring's force).
struct ContactExtra {
  std::uint32_t law = 0;    // index into Scene::contact_laws
  double Un = 0.0;          // m, overlap at the last update
  double k_t = 0.0;         // N/m, shear stiffness at the last update (0: not in contact)
  double Fdn = 0.0;         // N, normal dashpot force on j at the last update, along n
  Vec3 Fds = Vec3::Zero();  // N, shear dashpot force on j at the last update
};

// The energy terms one contact step books, J.
struct ContactTerms {
  double slip = 0.0;      // friction (MODEL (19))
  double released = 0.0;  // shear-spring energy given up as the contact shrinks (MODEL (60))
  double viscous = 0.0;   // dashpot work (MODEL (63))
};

// The step of a touching contact: overlap Un > 0, normals n (end) and n_mid (mid-step),
// relative contact-point velocity V (m/s) over [n-1, n], spin `twist` about n (rad), dt (s),
// effective radius R* (m) and mass m* (kg, for the dashpots). Returns the force on j.
inline Vec3 update_contact(const ContactLaw& law, const LinearContactParams& p, ContactState& s,
                           ContactExtra& x, const Vec3& n, const Vec3& n_mid, double Un,
                           const Vec3& V, double twist, double dt, double R_star, double m_star,
                           ContactTerms& E) {
  const bool hertz = law.model == ContactModel::hertz_mindlin;
  double Fn = p.Kn * Un, S_n = p.Kn, k_t = p.Ks;  // MODEL (12) or (58)
  if (hertz) {
    const HertzMindlinStiffness h = hertz_mindlin(law.hertz, R_star, Un);
    Fn = h.Fn; S_n = h.S_n; k_t = h.k_t;
  }
  const V3<double> n3(n);
  const Vec3 dUs = shear_increment(n3, V3<double>(n_mid), V3<double>(V), twist, dt).vec();
  const Vec3 Fs_rot = s.active ? rotate_onto_plane(s.Fs, s.n, n, twist) : Vec3::Zero();
  const ShearRescale held = rescale_shear(Fs_rot, s.active ? x.k_t : 0.0, k_t);  // MODEL (60), first terms
  const bool dashpots = law.zeta > 0.0;
  const double Vn = V.dot(n_mid);  // m/s, > 0 separating
  double Fdn = 0.0;
  if (dashpots) {
    const double c_n = hertz ? hertz_dashpot(law.zeta, m_star, S_n) : linear_dashpot(law.zeta, m_star, S_n);
    Fdn = normal_dashpot_force(c_n, Vn, Fn, law.no_tension);
  }
  // Coulomb on the total normal force; a dashpot pulling harder than the spring pushes leaves
  // no friction (a negative limit would turn the shear force round).
  const double limit = dashpots ? p.mu * std::max(0.0, Fn + Fdn) : p.mu * Fn;
  const CoulombShear<double> shear = coulomb_shear(k_t, limit, V3<double>(dUs), V3<double>(held.Fs));
  Vec3 F = Fn * n + shear.Fs.vec();
  Vec3 Fds = Vec3::Zero();
  if (dashpots) {
    if (!shear.slips) {
      // The shear dashpot, cut to what the Coulomb limit leaves beside the spring, so that
      // |Fs + F_ds| <= mu max(0, Fn + F_dn) always (MODEL (63)).
      const double c_s = hertz ? hertz_dashpot(law.zeta, m_star, k_t) : linear_dashpot(law.zeta, m_star, k_t);
      Fds = -c_s * (dUs / dt);
      const double room = limit - shear.Fs.vec().norm(), F = Fds.norm();
      if (F > room) Fds *= room > 0.0 ? room / F : 0.0;
    }
    // MODEL (63): the trapezoidal work of the dashpots over [n-1, n], the last step's shear
    // dashpot carried onto the new plane as the spring is.
    const Vec3 Fds_last = s.active ? rotate_onto_plane(x.Fds, s.n, n, twist) : Vec3::Zero();
    E.viscous = -0.5 * ((x.Fdn + Fdn) * Vn * dt + (Fds_last + Fds).dot(dUs));
    F += Fdn * n + Fds;
  }
  E.slip = shear.slip;
  // MODEL (60): what the rescale took from the spring, less what the unscaled force (the one the
  // balls felt at n-1, which the ledger's trapezoid pairs with theirs at n) did beyond the
  // rescaled one over this step's increment. 0 when nothing was rescaled.
  E.released = held.released - 0.5 * (Fs_rot - held.Fs).dot(dUs);
  s.Fs = shear.Fs.vec(); s.n = n; s.Fn = Fn; s.active = true;
  x.Un = Un; x.k_t = k_t; x.Fdn = Fdn; x.Fds = Fds;
  return F;
}

// One touching pair's step (update_contact) and what it does to the two balls: the force F on
// j and -F on i, both acting at the contact point xc, so each ball's moment is (xc - x) x its
// force and the pair exerts no net force or moment (Newton's third law). m_star: kg, as above.
inline PairForces contact_law_step(const ContactLaw& law, const LinearContactParams& p,
                                   ContactState& s, ContactExtra& x, const PairKinematics& k,
                                   double dt, double m_star, ContactTerms& E) {
  const ContactMotion<double> m = contact_motion(two_balls(k), dt);
  const Vec3 F = update_contact(law, p, s, x, m.n.vec(), m.n_mid.vec(), m.Un, m.V.vec(), m.twist,
                                dt, effective_radius(k.Ri, k.Rj), m_star, E);
  const Vec3 xc = m.xc.vec();
  return {-F, F, (xc - k.xi).cross(-F), (xc - k.xj).cross(F), E.slip};
}

// A contact that stopped touching at this step: the shear spring's energy is released (MODEL
// (20)), the dashpots' last half trapezoid over [n-1, n] booked with the relative velocity of
// this step (Vn along the old normal, Vt its shear part), and the state reset.
inline void release_contact(ContactState& s, ContactExtra& x, const Vec3& V, double dt, ContactTerms& E) {
  E.released = 0.5 * s.Fs.squaredNorm() / x.k_t;
  const Vec3 Vt = V - s.n * V.dot(s.n);
  E.viscous = -0.5 * (x.Fdn * V.dot(s.n) + x.Fds.dot(Vt)) * dt;
  s = ContactState{};
  const std::uint32_t law = x.law;
  x = ContactExtra{};
  x.law = law;
}

// Stored elastic energy, J: MODEL (54) for the linear law, (59) for Hertz-Mindlin.
inline double contact_energy(const ContactLaw& law, const LinearContactParams& p, const ContactState& s,
                             const ContactExtra& x) {
  if (law.model == ContactModel::linear) return contact_energy(p, s);
  return hertz_normal_energy(s.Fn, x.Un) + 0.5 * s.Fs.squaredNorm() / x.k_t;
}

}  // namespace crumble
