// The Hertz-Mindlin contact (MODEL section 2b): Hertz's normal force between elastic spheres and
// Mindlin's no-slip tangential stiffness, with Coulomb slip (physics/coulomb_slip.hpp), in the
// form LIGGGHTS and EDEM use ("Hertz-Mindlin (no slip)"), the stored shear force scaled down
// with the contact radius while the contact shrinks (Thornton, Cummins and Cleary 2013,
// "An investigation of the comparative behaviour of alternative contact force models during
// inelastic collisions", Eq. 18b), so that a shrinking contact never creates energy.
#pragma once
#include <cmath>

#include "core/vec.hpp"

namespace crumble {

struct HertzMindlinParams {
  double E_star;  // Pa, 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j (MODEL (58))
  double G_star;  // Pa, 1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j, G = E / (2 (1 + nu))
};

// A rigid body (E = inf) adds nothing to either sum.
inline double effective_young_modulus(double E_i, double nu_i, double E_j, double nu_j) {
  return 1.0 / ((1.0 - nu_i * nu_i) / E_i + (1.0 - nu_j * nu_j) / E_j);
}
inline double effective_shear_modulus(double E_i, double nu_i, double E_j, double nu_j) {
  return 1.0 / (2.0 * (2.0 - nu_i) * (1.0 + nu_i) / E_i + 2.0 * (2.0 - nu_j) * (1.0 + nu_j) / E_j);
}
// R* = R_i R_j / (R_i + R_j), m; a plane counts as R_j = inf (R* = R_i).
inline double effective_radius(double R_i, double R_j) { return R_i * R_j / (R_i + R_j); }

// The contact of overlap Un (m) between bodies of effective radius R* (m), MODEL (58):
//   a = sqrt(R* Un)               contact radius, m
//   Fn = 4/3 E* a Un              normal force, N  (= 4/3 E* sqrt(R*) Un^{3/2})
//   S_n = dFn/dUn = 2 E* a        tangent normal stiffness, N/m
//   k_t = 8 G* a                  Mindlin's tangential stiffness, N/m
struct HertzMindlinStiffness {
  double Fn, S_n, k_t;
};
inline HertzMindlinStiffness hertz_mindlin(const HertzMindlinParams& p, double R_star, double Un) {
  const double a = std::sqrt(R_star * Un);
  return {(4.0 / 3.0) * p.E_star * a * Un, 2.0 * p.E_star * a, 8.0 * p.G_star * a};
}

// Stored normal energy, J: U_n = integral of Fn dUn = 8/15 E* sqrt(R*) Un^{5/2} = 2/5 Fn Un.
inline double hertz_normal_energy(double Fn, double Un) { return 0.4 * Fn * Un; }

// The stored shear force Fs_rot (N, already on the new plane) when the tangential stiffness goes
// from k_old to k_new (N/m) with the overlap. A shrinking contact scales it by
// k_new/k_old = a_new/a_old (Thornton et al. 2013, Eq. 18b); a growing one keeps it. Either way
// the spring's energy |Fs|^2 / (2 k_t) falls or stays, and `released` (J, >= 0) is what it
// gave up: the first two terms of MODEL (60), never created (update_contact books the third).
struct ShearRescale {
  Vec3 Fs;          // N
  double released;  // J
};
inline ShearRescale rescale_shear(const Vec3& Fs_rot, double k_old, double k_new) {
  if (!(k_old > 0.0)) return {Fs_rot, 0.0};  // a new contact: nothing stored
  const Vec3 Fs = k_new < k_old ? Vec3((k_new / k_old) * Fs_rot) : Fs_rot;
  const double F2_old = Fs_rot.squaredNorm(), F2_new = Fs.squaredNorm();
  return {Fs, 0.5 * F2_old / k_old - 0.5 * F2_new / k_new};
}

}  // namespace crumble
