// Property tests of the contact laws of physics/contact_law.hpp (MODEL sections 2, 2b, 2c): the
// Hertz-Mindlin springs, the dashpots, and the one step that composes them, called directly
// over generated valid states.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>

#include "core/portable_log.hpp"
#include "physics/contact_law.hpp"
#include "support/rc_generators.hpp"

using namespace crumble;

namespace {

using test::in_range;
using test::unit;
using test::vec_in;
bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0; }
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Two glass-like balls of radii 0.2-0.6 mm overlapping by up to 1% of the smaller radius,
// velocities up to 0.1 m/s, spins up to 100 rad/s.
struct Case {
  PairKinematics k;
  ContactLaw law;
  LinearContactParams p;
  double m_star;
};
rc::Gen<Case> hertz_case(bool dashpots) {
  return rc::gen::apply(
      [dashpots](double Ri, double Rj, double rel, Vec3 dir, Vec3 xi, Vec3 vi, Vec3 vj, Vec3 wi, Vec3 wj, double mu,
                 double e, bool no_tension) {
        Case c;
        const Vec3 n = unit(dir);
        const double Un = rel * std::min(Ri, Rj);
        c.k = {xi, xi + (Ri + Rj - Un) * n, vi, vj, wi, wj, Ri, Rj};
        c.law.model = ContactModel::hertz_mindlin;
        c.law.hertz = {effective_young_modulus(7e10, 0.3, 7e10, 0.3), effective_shear_modulus(7e10, 0.3, 7e10, 0.3)};
        c.law.zeta = dashpots ? damping_ratio(e) : 0.0;
        c.law.no_tension = no_tension;
        c.p = {0.0, 0.0, mu};
        c.m_star = 1e-6;
        return c;
      },
      in_range(2e-4, 6e-4), in_range(2e-4, 6e-4), in_range(1e-6, 0.01), vec_in(1.0), vec_in(0.01), vec_in(0.1),
      vec_in(0.1), vec_in(100.0), vec_in(100.0), in_range(0.0, 1.0), in_range(0.05, 1.0), rc::gen::arbitrary<bool>());
}

// One ball-ball step through the composed law: the forces on i and j and their moments.
struct Step {
  Vec3 Fi, Fj, Ti, Tj;
  ContactTerms E;
};
// The engine's step of one pair under a contact law (law_contact_pass calls the same function).
Step law_step(const Case& c, ContactState& s, ContactExtra& x, double dt) {
  Step out;
  const PairForces F = contact_law_step(c.law, c.p, s, x, c.k, dt, c.m_star, out.E);
  out.Fi = F.Fi; out.Fj = F.Fj; out.Ti = F.Ti; out.Tj = F.Tj;
  return out;
}

}  // namespace

// The linear law without dashpots through the composed step is the lane kernel's linear step,
// bit for bit (so a scene with contact laws keeps the linear pairs' numbers).
RC_GTEST_PROP(ContactLaw, LinearWithoutDashpotsIsTheLinearKernel, ()) {
  const Case c0 = *hertz_case(false);
  Case c = c0;
  c.law = ContactLaw{};
  c.p = {2e6, 1.5e6, c0.p.mu};
  const double dt = 1e-6;
  ContactState a, b;
  ContactExtra x;
  for (int n = 0; n < 3; ++n) {  // a new contact, then two steps with the stored spring
    const Step s = law_step(c, a, x, dt);
    const PairForces f = contact_linear_step(c.p, b, c.k, dt);
    RC_ASSERT(same_bits(s.Fj, f.Fj));
    RC_ASSERT(same_bits(s.Ti, f.Ti));
    RC_ASSERT(same_bits(s.Tj, f.Tj));
    RC_ASSERT(same_bits(s.E.slip, f.slip));
    RC_ASSERT(s.E.released == 0.0);
    c.k.xj += dt * c.k.vj;
    c.k.xi += dt * c.k.vi;
  }
}

// F = -dU/dx for Hertz's normal spring: the central difference of U_n = 2/5 Fn Un over
// h = 1e-4 Un matches Fn to 1e-7 (the difference's O(h^2) error is 3/8 (h/Un)^2 ~ 4e-9 of Fn).
RC_GTEST_PROP(ContactLaw, HertzNormalForceIsTheEnergyGradient, ()) {
  const double R = *in_range(1e-5, 0.1), Un = *in_range(1e-9, 1e-2) * R, E = *in_range(1e9, 4e11);
  const HertzMindlinParams p{E, E / 3.0};
  const double h = 1e-4 * Un;
  auto U = [&](double u) { return hertz_normal_energy(hertz_mindlin(p, R, u).Fn, u); };
  const double dU = (U(Un + h) - U(Un - h)) / (2.0 * h);
  RC_ASSERT(std::abs(dU / hertz_mindlin(p, R, Un).Fn - 1.0) < 1e-7);
  // and S_n is dFn/dUn (same difference, the error 1/8 (h/Un)^2)
  const double dF = (hertz_mindlin(p, R, Un + h).Fn - hertz_mindlin(p, R, Un - h).Fn) / (2.0 * h);
  RC_ASSERT(std::abs(dF / hertz_mindlin(p, R, Un).S_n - 1.0) < 1e-7);
}

// Mindlin's tangential stiffness against Hertz's normal one, from the moduli alone: for two
// bodies of one material (E, nu), E* = E / (2 (1 - nu^2)) and G* = E / (4 (1 + nu)(2 - nu)), so
// k_t / S_n = 8 G* a / (2 E* a) = 2 (1 - nu) / (2 - nu) at every overlap (Mindlin 1949). Both
// sides are a handful of roundings from the moduli: 1e-14 relative.
RC_GTEST_PROP(ContactLaw, MindlinStiffnessIsTheHertzStiffnessTimesTheModuliRatio, ()) {
  const double E = *in_range(1e6, 4e11), nu = *in_range(0.0, 0.49);
  const double R = *in_range(1e-5, 0.1), Un = *in_range(1e-9, 1e-2) * R;
  const HertzMindlinParams p{effective_young_modulus(E, nu, E, nu), effective_shear_modulus(E, nu, E, nu)};
  RC_ASSERT(std::abs(p.E_star / (E / (2.0 * (1.0 - nu * nu))) - 1.0) < 1e-14);
  RC_ASSERT(std::abs(p.G_star / (E / (4.0 * (1.0 + nu) * (2.0 - nu))) - 1.0) < 1e-14);
  const HertzMindlinStiffness h = hertz_mindlin(p, R, Un);
  RC_ASSERT(std::abs(h.k_t / h.S_n / (2.0 * (1.0 - nu) / (2.0 - nu)) - 1.0) < 1e-14);
  // and the contact radius is sqrt(R* Un): S_n = 2 E* sqrt(R* Un)
  RC_ASSERT(std::abs(h.S_n / (2.0 * p.E_star * std::sqrt(R * Un)) - 1.0) < 1e-14);
}

// Newton's third law and the balance of moments: the forces on i and j are opposite and the
// total moment about the origin, x_i x F_i + T_i + x_j x F_j + T_j, vanishes to rounding
// (1e-9 of |x| |F|: the arms are 1e-2 m, the moments cancel between terms of that size).
RC_GTEST_PROP(ContactLaw, HertzMindlinForcesAreOppositeAndTheirMomentsBalance, (bool dashpots)) {
  const Case c = *hertz_case(dashpots);
  ContactState s;
  ContactExtra x;
  law_step(c, s, x, 1e-7);
  const Step r = law_step(c, s, x, 1e-7);
  RC_ASSERT(same_bits(r.Fi, Vec3(-r.Fj)));
  const Vec3 M = c.k.xi.cross(r.Fi) + r.Ti + c.k.xj.cross(r.Fj) + r.Tj;
  const double scale = (c.k.xi.norm() + c.k.xj.norm() + 1e-3) * r.Fj.norm() + 1e-30;
  RC_ASSERT(M.norm() <= 1e-9 * scale);
}

// Invariance under rigid motion: the same pair turned by Q, moved by d and given a common
// velocity u (with the spin of the turn's frame zero) gives the turned forces, to rounding
// (1e-9 relative: the positions, 1e-2 m, carry the overlap, 1e-6 m, in their last digits).
RC_GTEST_PROP(ContactLaw, HertzMindlinIsInvariantUnderRigidMotion, (bool dashpots)) {
  const Case c = *hertz_case(dashpots);
  // An overlap of 1e-3 of the radius at least: smaller ones sit in the last digits of |x_j - x_i|.
  RC_PRE(c.k.Ri + c.k.Rj - (c.k.xj - c.k.xi).norm() > 1e-3 * std::min(c.k.Ri, c.k.Rj));
  const Vec3 axis = unit(*vec_in(1.0)), d = *vec_in(0.01), u = *vec_in(0.1);
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(*in_range(-3.0, 3.0), axis).toRotationMatrix();
  Case t = c;
  t.k.xi = Q * c.k.xi + d; t.k.xj = Q * c.k.xj + d;
  t.k.vi = Q * c.k.vi + u; t.k.vj = Q * c.k.vj + u;
  t.k.wi = Q * c.k.wi; t.k.wj = Q * c.k.wj;
  ContactState s, st;
  ContactExtra x, xt;
  for (int n = 0; n < 2; ++n) {
    const Step a = law_step(c, s, x, 1e-7), b = law_step(t, st, xt, 1e-7);
    RC_ASSERT((Q * a.Fj - b.Fj).norm() <= 1e-9 * a.Fj.norm() + 1e-30);
    RC_ASSERT((Q * a.Tj - b.Tj).norm() <= 1e-9 * a.Tj.norm() + 1e-9 * a.Fj.norm() * c.k.Rj);
  }
}

// No energy from the tangential spring: over any sequence of overlaps (growing and shrinking)
// and shear increments, every step's stored-energy change plus its friction and released
// energies is at least the trapezoidal work the balls put into the spring, with the force they
// felt at n-1 (before any rescale, MODEL (60)),
//   U(n) - U(n-1) + E_f + E_released >= -1/2 (Fs_old + Fs_new) . dUs,
// with equality unless a reversing step booked no friction (MODEL (19)); E_f >= 0, and
// E_released >= 0 unless the step's increment exceeds the spring's stretch (MODEL (60)); all to
// 1e-12 of the stored energy scale: the rounding of sums of terms of that size.
RC_GTEST_PROP(ContactLaw, HertzMindlinNeverCreatesEnergy, ()) {
  const HertzMindlinParams p{effective_young_modulus(7e10, 0.3, 7e10, 0.3), effective_shear_modulus(7e10, 0.3, 7e10, 0.3)};
  ContactLaw law;
  law.model = ContactModel::hertz_mindlin;
  law.hertz = p;
  const LinearContactParams q{0.0, 0.0, *in_range(0.05, 1.0)};
  const double R = 1e-3, dt = 1e-7;
  const Vec3 n(0, 0, 1);
  ContactState s;
  ContactExtra x;
  const int steps = *rc::gen::inRange(2, 40);
  double Un = *in_range(1e-7, 1e-5);
  for (int k = 0; k < steps; ++k) {
    Un = std::max(1e-9, Un * *in_range(0.7, 1.3));
    const Vec3 V = *vec_in(0.05);
    const Vec3 Vt(V.x(), V.y(), 0.0);
    const Vec3 Fs_old = s.Fs;
    const double k_old = x.k_t;
    ContactTerms E;
    update_contact(law, q, s, x, n, n, Un, Vt, 0.0, dt, R, 1.0, E);
    // The shear part of contact_energy (the normal part, larger by 1e4, would round it away).
    const double U_new = 0.5 * s.Fs.squaredNorm() / x.k_t;
    const double U_old_shear = k_old > 0.0 ? 0.5 * Fs_old.squaredNorm() / k_old : 0.0;
    const double work = -0.5 * (Fs_old + s.Fs).dot(Vt * dt);
    const double scale = 1e-12 * (U_old_shear + U_new + std::abs(work)) + 1e-30;
    RC_ASSERT(E.slip >= 0.0);
    if (k_old == 0.0 || Fs_old.dot(Vt * dt) <= Fs_old.squaredNorm() / k_old) RC_ASSERT(E.released >= -scale);
    RC_ASSERT(U_new - U_old_shear + E.slip + E.released >= work - scale);
    // and the friction booked is the balance's remainder whenever that is not negative (MODEL
    // (19): a reversing step books none), so booking too much friction fails here.
    const double exact = work - (U_new - U_old_shear) - E.released;
    if (exact >= 0.0) RC_ASSERT(std::abs(E.slip - exact) <= scale);
  }
}

// Coulomb's limit holds for the whole tangential force, dashpot included: |F_t| <= mu F_n of
// the force on j (to 1e-12 of |F|, the rounding of its split into normal and tangential parts),
// and no tangential force at all where the dashpot pulls harder than the spring pushes.
RC_GTEST_PROP(ContactLaw, TheTangentialForceStaysWithinCoulombsLimit, ()) {
  const Case c = *hertz_case(true);
  ContactState s;
  ContactExtra x;
  for (int n = 0; n < 3; ++n) {
    const Step r = law_step(c, s, x, 1e-7);
    const Vec3 nrm = s.n;
    const double Fn = r.Fj.dot(nrm);
    const double Ft = (r.Fj - Fn * nrm).norm();
    RC_ASSERT(Ft <= c.p.mu * std::max(0.0, Fn) + 1e-12 * r.Fj.norm() + 1e-300);
  }
}

// The dashpots with no tension never pull: the total normal force stays >= 0; without the
// option the dashpot is the plain -c_n Vn.
RC_GTEST_PROP(ContactLaw, NoTensionDashpotNeverPulls, ()) {
  const double c = *in_range(0.0, 10.0), Vn = *in_range(-1.0, 1.0), Fn = *in_range(0.0, 1.0);
  RC_ASSERT(Fn + normal_dashpot_force(c, Vn, Fn, true) >= 0.0);
  RC_ASSERT(normal_dashpot_force(c, Vn, Fn, false) == -c * Vn);
}

// damping_ratio (MODEL (61)) is -ln e / sqrt(ln^2 e + pi^2): 1 gives 0, and it falls as e rises.
TEST(ContactLaw, DampingRatioOfTheRestitution) {
  EXPECT_EQ(damping_ratio(1.0), 0.0);
  // The same expression with ln 0.5, its square and pi^2 as decimal constants: a few ulp of 0.22.
  EXPECT_NEAR(damping_ratio(0.5), 0.6931471805599453 / std::sqrt(0.4804530139182014 + 9.869604401089358), 1e-15);
  double last = 1.0;
  for (double e = 0.05; e <= 1.0; e += 0.05) {
    EXPECT_LT(damping_ratio(e), last);
    last = damping_ratio(e);
  }
}

// portable_log is within 2 ulp of the correctly rounded logarithm (glibc's log is within one,
// so 3 ulp of each other) over 1e-300 to 1e300, and exact at 1 and at powers of two's k ln 2.
RC_GTEST_PROP(ContactLaw, PortableLogIsTheLogarithm, ()) {
  const double x = std::pow(10.0, *in_range(-300.0, 300.0));
  const double a = portable_log(x), b = std::log(x);
  RC_ASSERT(std::abs(a - b) <= 3.0 * std::abs(std::nextafter(b, 2.0 * b) - b) + 1e-300);
}
TEST(ContactLaw, PortableLogEdges) {
  EXPECT_EQ(portable_log(1.0), 0.0);
  EXPECT_TRUE(std::isinf(portable_log(0.0)) && portable_log(0.0) < 0.0);
  EXPECT_TRUE(std::isnan(portable_log(-1.0)));
}
