// The contact passes of a scene with contact laws (Scene::contact_laws: Hertz-Mindlin pairs or
// dashpots, MODEL sections 2b, 2c): every pair one at a time in pair order, through
// physics/contact_law.hpp. A scene of plain linear contacts takes the lane passes of pair_passes.cpp;
// under a linear law without dashpots both give the same bits.
#include "engine/contact_law_pass.hpp"

namespace crumble {

namespace {

// kg, m* = m_i m_j / (m_i + m_j) of the integrated (density-scaled) masses; a held ball counts as
// infinitely heavy; two held balls give 0 (their dashpots then do nothing).
double reduced_mass(const Scene& s, Index i, Index j) {
  const double a = (s.fixed[i] & kFixTranslation) ? 0.0 : s.inv_m[i];
  const double b = (s.fixed[j] & kFixTranslation) ? 0.0 : s.inv_m[j];
  return a + b > 0.0 ? 1.0 / (a + b) : 0.0;
}

PairKinematics kinematics(const Scene& s, const Pair& p) {
  return {s.x[p.i], s.x[p.j], s.v[p.i], s.v[p.j], s.w[p.i], s.w[p.j], s.r[p.i], s.r[p.j]};
}

void add_to_ledger(EnergyLedger& E, const ContactTerms& T) {
  E.friction += T.slip;
  E.contact_released += T.released;
  E.viscous += T.viscous;
}

}  // namespace

void law_contact_pass(Scene& s, EnergyLedger& E) {
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    Pair& p = s.pairs[k];
    ContactExtra& x = s.pair_extra[k];
    const double R = s.r[p.i] + s.r[p.j];
    ContactTerms T;
    if ((s.x[p.j] - s.x[p.i]).squaredNorm() < R * R) {
      const PairForces F = contact_law_step(s.contact_laws[x.law], p.law, p.state, x, kinematics(s, p),
                                            s.dt, reduced_mass(s, p.i, p.j), T);
      s.f[p.i] += F.Fi; s.f[p.j] += F.Fj;
      s.t[p.i] += F.Ti; s.t[p.j] += F.Tj;
    } else if (p.state.active) {
      release_contact(p.state, x, contact_motion(two_balls(kinematics(s, p)), s.dt).V.vec(), s.dt, T);
    } else {
      continue;
    }
    add_to_ledger(E, T);
  }
}

void law_wall_pass(Scene& s, EnergyLedger& E) {
  for (Wall& W : s.walls) { W.force.setZero(); W.contacts = 0; }
  for (std::size_t k = 0; k < s.wall_pairs.size(); ++k) {
    WallPair& p = s.wall_pairs[k];
    ContactExtra& x = s.wall_pair_extra[k];
    Wall& W = s.walls[std::size_t(p.wall)];
    const Index a = p.ball;
    const double Un = -wall_gap(W, s.x[a], s.r[a]);
    const WallMotion m = wall_motion(W.normal, Un, s.v[a], s.w[a], s.r[a], W.velocity, s.dt);
    ContactTerms T;
    if (Un > 0.0) {
      const double m_star = (s.fixed[a] & kFixTranslation) ? 0.0 : 1.0 / s.inv_m[a];
      const Vec3 F = update_contact(s.contact_laws[x.law], {p.Kn, p.Ks, p.mu}, p.state, x, W.normal,
                                    W.normal, Un, m.V, m.twist, s.dt, s.r[a], m_star, T);
      s.f[a] += F;
      s.t[a] += m.arm.cross(F);
      W.force += F;
      ++W.contacts;
    } else if (p.state.active) {
      release_contact(p.state, x, m.V, s.dt, T);
    } else {
      continue;
    }
    add_to_ledger(E, T);
  }
}

double law_contact_energy(const Scene& s) {
  double strain = 0.0;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const Pair& p = s.pairs[k];
    const ContactExtra& x = s.pair_extra[k];
    if (p.state.active) strain += contact_energy(s.contact_laws[x.law], p.law, p.state, x);
  }
  for (std::size_t k = 0; k < s.wall_pairs.size(); ++k) {
    const WallPair& p = s.wall_pairs[k];
    const ContactExtra& x = s.wall_pair_extra[k];
    if (p.state.active) strain += contact_energy(s.contact_laws[x.law], {p.Kn, p.Ks, p.mu}, p.state, x);
  }
  return strain;
}

}  // namespace crumble
