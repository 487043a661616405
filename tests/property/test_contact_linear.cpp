// Property tests of the linear contact law (MODEL section 2) and local damping (MODEL (4)), calling the
// kernels directly over generated valid states.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Geometry>
#include <cstring>

#include "lanes/contact_linear_lanes.hpp"
#include "lanes/lane8.hpp"
#include "physics/contact_linear.hpp"
#include "physics/damping_local.hpp"
#include "support/rc_generators.hpp"

using namespace crumble;

namespace {

using test::in_range;
using test::unit;
using test::vec_in;

// A valid overlapping pair: radii 0.2-0.6 mm, overlap up to 2% of the smaller radius,
// velocities up to 0.1 m/s, spins up to 100 rad/s (v at n-1/2).
struct PairCase {
  PairKinematics k;
  LinearContactParams p;
  ContactState s;  // a valid stored state: |Fs| <= mu Fn, in the plane of s.n
};

rc::Gen<PairCase> pair_case() {
  return rc::gen::apply(
      [](double Ri, double Rj, double rel_overlap, Vec3 dir, Vec3 xi, Vec3 vi, Vec3 vj, Vec3 wi,
         Vec3 wj, double mu, double fs_frac, Vec3 fs_dir, bool stored) {
        PairCase c;
        const Vec3 n = unit(dir);
        const double Un = rel_overlap * std::min(Ri, Rj);
        c.k = {xi, xi + (Ri + Rj - Un) * n, vi, vj, wi, wj, Ri, Rj};
        c.p = {2e6, 2e6, mu};
        if (stored) {
          c.s.active = true;
          c.s.n = n;
          c.s.Fn = c.p.Kn * Un;
          const Vec3 t = fs_dir - fs_dir.dot(n) * n;
          c.s.Fs = t.norm() > 1e-6 ? Vec3(t.normalized() * fs_frac * mu * c.s.Fn) : Vec3::Zero();
        }
        return c;
      },
      in_range(2e-4, 6e-4), in_range(2e-4, 6e-4), in_range(1e-6, 0.02), vec_in(1.0),
      vec_in(0.01), vec_in(0.1), vec_in(0.1), vec_in(100.0), vec_in(100.0), in_range(0.0, 1.0),
      in_range(0.0, 1.0), vec_in(1.0), rc::gen::arbitrary<bool>());
}

constexpr double kDt = 5e-8;  // s, a typical step of the paper's specimen

Eigen::Matrix3d rotation(const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, unit(axis)).toRotationMatrix();
}

// The force law alone on one contact, in Vec3 terms.
struct Law {
  double Fn;
  Vec3 Fs;
  double slip;
};
Law linear_law(const LinearContactParams& p, double Un, const Vec3& dUs, const Vec3& Fs_rot) {
  const LinearLaw<double> r =
      linear_contact_law(p.Kn, p.Ks, p.mu, Un, V3<double>(dUs), V3<double>(Fs_rot));
  return {r.Fn, r.Fs.vec(), r.slip};
}

}  // namespace

RC_GTEST_PROP(ContactLinear, NewtonThirdLawForForceAndTorqueAboutAnyPoint, ()) {
  PairCase c = *pair_case();
  const Vec3 p = *vec_in(0.1);
  const PairForces F = contact_linear_step(c.p, c.s, c.k, kDt);
  const double scale = F.Fj.norm() + 1e-30;
  // Rounding of sums of products of magnitude |F| and |x| ~ 0.1 m: 1e-12 relative.
  RC_ASSERT((F.Fi + F.Fj).norm() <= 1e-12 * scale);
  const Vec3 total = F.Ti + F.Tj + (c.k.xi - p).cross(F.Fi) + (c.k.xj - p).cross(F.Fj);
  RC_ASSERT(total.norm() <= 1e-12 * scale * (0.2 + p.norm()));
}

RC_GTEST_PROP(ContactLinear, InvariantUnderRigidMotion, ()) {
  PairCase c = *pair_case();
  const Eigen::Matrix3d R = rotation(*vec_in(1.0), *in_range(-3.0, 3.0));
  const Vec3 shift = *vec_in(0.05);
  PairCase m = c;
  m.k.xi = R * c.k.xi + shift; m.k.xj = R * c.k.xj + shift;
  m.k.vi = R * c.k.vi; m.k.vj = R * c.k.vj;
  m.k.wi = R * c.k.wi; m.k.wj = R * c.k.wj;
  m.s.n = R * c.s.n; m.s.Fs = R * c.s.Fs;
  const PairForces a = contact_linear_step(c.p, c.s, c.k, kDt);
  const PairForces b = contact_linear_step(m.p, m.s, m.k, kDt);
  const double scale = a.Fj.norm() + 1e-30;
  // Positions up to 0.06 m carry ~1e-17 m absolute rounding into an overlap of >= 2e-10 m, so
  // forces agree to ~1e-6 relative at the smallest overlaps generated; 1e-5 bounds it.
  RC_ASSERT((R * a.Fj - b.Fj).norm() <= 1e-5 * scale);
  // The moments: that force error times an arm under the largest radius, 6e-4 m (1e-3 m here).
  RC_ASSERT((R * a.Tj - b.Tj).norm() <= 1e-5 * scale * 1e-3);
  // The slip likewise; 1e-25 J is a floor for a step that books none in one frame and a rounding
  // residue in the other.
  RC_ASSERT(std::abs(a.slip - b.slip) <= 1e-5 * (std::abs(a.slip) + 1e-30) + 1e-25);
}

RC_GTEST_PROP(ContactLinear, ZeroForceAtZeroOverlap, ()) {
  const PairCase c = *pair_case();
  const Law r = linear_law(c.p, 0.0, *vec_in(1e-6), c.s.Fs);
  RC_ASSERT(r.Fn == 0.0);
  RC_ASSERT(r.Fs.norm() == 0.0);  // the Coulomb cap is mu * 0
}

RC_GTEST_PROP(ContactLinear, ShearForceWithinCoulombLimitAfterEveryUpdate, ()) {
  PairCase c = *pair_case();
  const int steps = *rc::gen::inRange(1, 50);
  for (int n = 0; n < steps; ++n) {
    contact_linear_step(c.p, c.s, c.k, kDt);
    // The cap scales Fs by limit/|Fs|: one rounding of relative size 1e-15.
    RC_ASSERT(c.s.Fs.norm() <= c.p.mu * c.s.Fn * (1.0 + 1e-14));
    // Fs is projected onto the plane of n at every step: what is left along n is the rounding
    // of that projection, ~1e-16 of |Fs|; 1e-12 bounds it with room for the rotation's.
    RC_ASSERT(std::abs(c.s.Fs.dot(c.s.n)) <= 1e-12 * (c.s.Fs.norm() + 1e-30));
    c.k.xj += kDt * c.k.vj;
    c.k.xi += kDt * c.k.vi;
    if ((c.k.xj - c.k.xi).norm() >= c.k.Ri + c.k.Rj) break;
  }
}

RC_GTEST_PROP(ContactLinear, NormalForceIsMinusGradientOfEnergy, ()) {
  const PairCase c = *pair_case();
  const Vec3 n = (c.k.xj - c.k.xi).normalized();
  const double d = (c.k.xj - c.k.xi).norm();
  const double h = 0.5 * (c.k.Ri + c.k.Rj - d);  // U is quadratic: any h below the overlap is exact
  auto energy_at = [&](double dist) {
    PairKinematics k = c.k;
    k.xj = k.xi + dist * n;
    k.vi = k.vj = k.wi = k.wj = Vec3::Zero();
    ContactState s;  // fresh: no shear force, the energy is that of the normal spring alone
    contact_linear_step(c.p, s, k, kDt);
    return contact_energy(c.p, s);
  };
  PairKinematics k = c.k;
  k.vi = k.vj = k.wi = k.wj = Vec3::Zero();
  ContactState s;
  const PairForces F = contact_linear_step(c.p, s, k, kDt);
  const double dUdd = (energy_at(d + h) - energy_at(d - h)) / (2.0 * h);
  // The central difference of a quadratic is exact; what remains is the overlap's rounding as
  // a difference of distances ~1e-3 m (2e-19 m) against overlaps down to 2e-10 m: 1e-6.
  RC_ASSERT(std::abs(F.Fj.dot(n) + dUdd) <= 1e-6 * std::abs(F.Fj.dot(n)));
}

RC_GTEST_PROP(ContactLinear, FrictionNeverAddsEnergyAndClosesTheShearBalance, ()) {
  const PairCase c = *pair_case();
  const double Un = *in_range(0.0, 2e-6);
  const Vec3 raw = *vec_in(2e-6);
  const Vec3 n = c.s.active ? c.s.n : Vec3(1, 0, 0);
  const Vec3 dUs = raw - raw.dot(n) * n;
  const Vec3 Fs_old = c.s.Fs - c.s.Fs.dot(n) * n;
  const Law r = linear_law(c.p, Un, dUs, Fs_old);
  RC_ASSERT(r.slip >= 0.0);
  // Exact balance (MODEL (19)): the trapezoidal work of the shear force on the increment equals the
  // change of the shear spring energy plus the slip dissipation, whenever the booked slip is
  // the exact one (it is clipped at 0 only in the reversal case documented in the kernel).
  const double work = -0.5 * (Fs_old + r.Fs).dot(dUs);
  const double dE = (r.Fs.squaredNorm() - Fs_old.squaredNorm()) / (2.0 * c.p.Ks);
  const double exact = work - dE;
  if (exact >= 0.0) {
    // Sums of terms of size up to |F| |dUs|; rounding 1e-12 relative of the largest term.
    const double scale = (Fs_old.norm() + r.Fs.norm()) * dUs.norm() + Fs_old.squaredNorm() / c.p.Ks;
    RC_ASSERT(std::abs(r.slip - exact) <= 1e-12 * scale + 1e-30);
  }
}

// A ball against a wall (contact_wall_step, MODEL section 2 with the wall as body i): the same
// scene turned by Q gives the turned force and moment, and moving ball and wall by a common
// velocity changes nothing but rounding (the law sees only the relative motion). Fresh
// contacts, then one more step with the stored spring. Rounding: velocities up to 0.2 m/s carry
// ~3e-17 m/s into the relative velocity, a shear increment of ~3e-24 m at dt = 1e-7 s, against
// a normal force Kn Un >= 0.8 uN: 1e-9 of |F| bounds both.
RC_GTEST_PROP(ContactWall, TurnsWithTheSceneAndSeesOnlyTheRelativeMotion, ()) {
  const double R = *in_range(2e-4, 6e-4), Un = *in_range(1e-6, 0.02) * R;
  const Vec3 n = unit(*vec_in(1.0)), v = *vec_in(0.1), w = *vec_in(100.0), vw = *vec_in(0.1), u = *vec_in(0.1);
  const LinearContactParams p{2e6, 2e6, *in_range(0.0, 1.0)};
  const Eigen::Matrix3d Q = rotation(*vec_in(1.0), *in_range(-3.0, 3.0));
  ContactState a, b, c;
  for (int k = 0; k < 2; ++k) {
    const WallForce A = contact_wall_step(p, a, n, Un, v, w, R, vw, kDt);
    const WallForce B = contact_wall_step(p, b, Q * n, Un, Q * v, Q * w, R, Q * vw, kDt);
    const WallForce C = contact_wall_step(p, c, n, Un, v + u, w, R, vw + u, kDt);
    const double F = A.F.norm();
    RC_ASSERT((Q * A.F - B.F).norm() <= 1e-9 * F);
    RC_ASSERT((Q * A.T - B.T).norm() <= 1e-9 * F * R);  // moments: arms under R
    RC_ASSERT((A.F - C.F).norm() <= 1e-9 * F);
    RC_ASSERT((A.T - C.T).norm() <= 1e-9 * F * R);
    // The force acts at the contact point on the normal through the centre: no moment about n.
    RC_ASSERT(std::abs(A.T.dot(n)) <= 1e-12 * F * R);
  }
}

// The wall's normal spring: F . n = Kn Un on a fresh contact, minus the gradient of its
// energy 1/2 Kn Un^2 (exact in binary up to the one product).
RC_GTEST_PROP(ContactWall, NormalForceIsKnTimesTheOverlap, ()) {
  const double R = *in_range(2e-4, 6e-4), Un = *in_range(1e-6, 0.02) * R;
  const Vec3 n = unit(*vec_in(1.0));
  const LinearContactParams p{2e6, 2e6, 0.5};
  ContactState s;
  const WallForce F = contact_wall_step(p, s, n, Un, Vec3::Zero(), Vec3::Zero(), R, Vec3::Zero(), kDt);
  RC_ASSERT(std::abs(F.F.dot(n) - p.Kn * Un) <= 1e-15 * p.Kn * Un);  // the dot of a unit vector
  RC_ASSERT(std::abs(contact_energy(p, s) - 0.5 * p.Kn * Un * Un) <= 1e-15 * p.Kn * Un * Un);
}

RC_GTEST_PROP(DampingLocal, NeverAddsEnergy, ()) {
  const double alpha = *in_range(0.0, 0.99);
  const Vec3 F = *vec_in(10.0), v = *vec_in(1.0);
  const Vec3 d = local_damping(alpha, F, v);
  RC_ASSERT(d.dot(v) <= 0.0);
  for (int k = 0; k < 3; ++k) RC_ASSERT(std::abs(d[k]) == alpha * std::abs(F[k]) || v[k] == 0.0);
}

// The branch-free form is the formula of MODEL (4), -alpha |F_k| sign(v_k), bit for bit, zeros of v
// (either sign) included.
RC_GTEST_PROP(DampingLocal, IsMinusAlphaAbsFTimesTheSignOfV, ()) {
  const double alpha = *in_range(0.0, 0.99);
  const Vec3 F = *vec_in(10.0);
  Vec3 v = *vec_in(1.0);
  for (int k = 0; k < 3; ++k) {
    const int kind = *rc::gen::inRange(0, 4);  // some components exactly +0 or -0
    if (kind == 0) v[k] = 0.0;
    if (kind == 1) v[k] = -0.0;
  }
  const Vec3 d = local_damping(alpha, F, v);
  for (int k = 0; k < 3; ++k) {
    const double spec = v[k] > 0.0 ? -alpha * std::abs(F[k]) : v[k] < 0.0 ? alpha * std::abs(F[k]) : 0.0;
    RC_ASSERT(std::memcmp(&d[k], &spec, sizeof(double)) == 0);
  }
}

// The engine steps overlapping pairs W at a time (contact_linear_steps, lanes/contact_linear_lanes.hpp: W = 2
// with SSE2, 4 with AVX): every state and result must be the bits of W separate
// contact_linear_step calls, over steps in which any pair may be fresh or stored, stick or slip.
bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0; }
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }
bool same_bits(const ContactState& a, const ContactState& b) {
  return same_bits(a.Fs, b.Fs) && same_bits(a.n, b.n) && same_bits(a.Fn, b.Fn) && a.active == b.active;
}
bool same_bits(const PairForces& a, const PairForces& b) {
  return same_bits(a.Fi, b.Fi) && same_bits(a.Fj, b.Fj) && same_bits(a.Ti, b.Ti) &&
         same_bits(a.Tj, b.Tj) && same_bits(a.slip, b.slip);
}
// W pairs on lanes against W single steps; step(p, s, k, out) runs the lanes.
template <int W, class Step>
void check_lanes_are_single_steps(Step&& step) {
  PairCase c[W];
  ContactState single[W];
  const LinearContactParams* p[W];
  ContactState* s[W];
  PairKinematics k[W];
  for (int a = 0; a < W; ++a) {
    c[a] = *pair_case();
    single[a] = c[a].s;
    p[a] = &c[a].p;
    s[a] = &c[a].s;
  }
  const int steps = *rc::gen::inRange(1, 50);
  bool slipped = false;
  for (int n = 0; n < steps; ++n) {
    for (int a = 0; a < W; ++a) k[a] = c[a].k;
    PairForces lanes_out[W];
    step(p, s, k, lanes_out);
    for (int a = 0; a < W; ++a) {
      const PairForces one = contact_linear_step(c[a].p, single[a], c[a].k, kDt);
      RC_ASSERT(same_bits(lanes_out[a], one));
      RC_ASSERT(same_bits(c[a].s, single[a]));
      slipped = slipped || one.slip > 0.0;
    }
    for (PairCase& q : c) {
      q.k.xj += kDt * q.k.vj;
      q.k.xi += kDt * q.k.vi;
    }
  }
  RC_CLASSIFY(slipped, "a lane slipped");
}
RC_GTEST_PROP(ContactLinear, TwoLanesAreTwoSingleSteps, ()) {
  check_lanes_are_single_steps<2>([](const LinearContactParams* const* p, ContactState* const* s,
                                     const PairKinematics* k, PairForces* out) {
    contact_linear_steps<Lane2>(p, s, two_balls<Lane2>([&](int a) -> const PairKinematics& { return k[a]; }), kDt,
                                [&](int a, const PairForces& F) { out[a] = F; });
  });
}
// The AVX kernel needs an AVX caller that inlines it (lanes/lane4.hpp).
[[CRUMBLE_AVX, gnu::flatten]] void contact_steps4(const LinearContactParams* const* p, ContactState* const* s,
                                                   const PairKinematics* k, PairForces* out) {
  contact_linear_steps<Lane4>(p, s, two_balls<Lane4>([&](int a) -> const PairKinematics& { return k[a]; }), kDt,
                              [&](int a, const PairForces& F) { out[a] = F; });
}
RC_GTEST_PROP(ContactLinear, FourLanesAreFourSingleSteps, ()) {
  // The engine runs four lanes exactly on CPUs with AVX (engine.hpp, kernels); every x86-64 CPU
  // since 2011 has it, so a CPU without it fails here rather than skip the check.
  RC_ASSERT(cpu_has_avx());
  check_lanes_are_single_steps<4>(contact_steps4);
}
[[CRUMBLE_AVX512, gnu::flatten]] void contact_steps8(const LinearContactParams* const* p, ContactState* const* s,
                                                      const PairKinematics* k, PairForces* out) {
  contact_linear_steps<Lane8>(p, s, two_balls<Lane8>([&](int a) -> const PairKinematics& { return k[a]; }), kDt,
                              [&](int a, const PairForces& F) { out[a] = F; });
}
TEST(ContactLinear, EightLanesAreEightSingleSteps) {
  // The engine runs eight lanes only on CPUs with AVX-512F and VL (engine.hpp, kernels).
  if (!cpu_has_avx512vl()) GTEST_SKIP() << "no AVX-512VL: the engine never runs eight lanes here";
  EXPECT_TRUE(rc::check("eight lanes are eight single steps", [] { check_lanes_are_single_steps<8>(contact_steps8); }));
}

TEST(ContactLinear, SeriesStiffness) {
  EXPECT_EQ(in_series(4e6, 4e6), 2e6);  // MODEL (11)'s example, exact in binary
}
