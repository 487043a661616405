// Viscous damping of a contact (MODEL section 2c): a normal and a shear dashpot in parallel with
// the springs, set from a coefficient of restitution e, beside (or instead of) local damping.
//   zeta = -ln e / sqrt(ln^2 e + pi^2)                               damping ratio (MODEL (61))
//   linear law:        c = 2 zeta sqrt(m* k)          k = Kn (normal), Ks (shear)
//   Hertz-Mindlin:     c = 2 sqrt(5/6) zeta sqrt(m* S)  S = S_n = 2 E* a, k_t = 8 G* a
// (the second as Tsuji, Tanaka and Ishida 1992 and EDEM/LIGGGHTS write it; m* = m_i m_j /
// (m_i + m_j), N s/m). The dashpot force on j is -c_n (V.n) n - c_s V_t. For the linear law a
// free impact then rebounds with exactly e (if the dashpot may pull); for Hertz-Mindlin e is
// approximate (Chung and Ooi's test 3 measures how close, validation/chung_ooi).
// No tension (LIGGGHTS's limitForce): the total normal force Fn + F_dn is kept >= 0, so the
// dashpot never pulls two separating bodies together. The shear dashpot acts only while the
// contact sticks; a sliding contact carries the Coulomb force alone (as LIGGGHTS and YADE).
#pragma once
#include <cmath>
#include <numbers>

#include "core/portable_log.hpp"

namespace crumble {

// e in (0, 1]: 1 gives 0 (no dashpot).
inline double damping_ratio(double restitution) {
  const double l = portable_log(restitution);
  return -l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

// N s/m. The Hertz-Mindlin form carries the sqrt(5/6) of Tsuji et al.
inline double linear_dashpot(double zeta, double m_star, double k) { return 2.0 * zeta * std::sqrt(m_star * k); }
inline double hertz_dashpot(double zeta, double m_star, double S) {
  return 2.0 * std::sqrt(5.0 / 6.0) * zeta * std::sqrt(m_star * S);
}

// The normal dashpot force on j (N, along n) for the relative normal velocity Vn = V.n (m/s,
// > 0 separating), with the no-tension option applied against the spring force Fn (N).
inline double normal_dashpot_force(double c_n, double Vn, double Fn, bool no_tension) {
  const double F = -c_n * Vn;
  return no_tension && Fn + F < 0.0 ? -Fn : F;
}

}  // namespace crumble
