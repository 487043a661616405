// Property tests of the parallel bond (MODEL section 3, src/physics/bond_parallel.hpp) and of
// rotate_onto_plane (core/contact_frame.hpp). The kernel is called directly on generated bonded
// pairs: radii 0.2-0.6 mm, a random orientation, a gap within +-1% of Ri + Rj, small random
// velocities and spins, a random number of leapfrog steps (positions at step n, velocities at
// n - 1/2, so x += v dt before each call). eps below is the double machine epsilon.
#include <gtest/gtest.h>
#include <numbers>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "lanes/bond_parallel_lanes.hpp"
#include "lanes/lane8.hpp"
#include "physics/bond_parallel.hpp"

namespace crumble {
namespace {

constexpr double eps = 0x1.0p-52;
using Mat3 = Eigen::Matrix3d;

// Uniform double in [lo, hi) from 53 random bits. resize(100) keeps the whole range from the
// first case on (rapidcheck otherwise narrows integer ranges for small sizes).
double draw(double lo, double hi) {
  const auto k = *rc::gen::resize(100, rc::gen::inRange<std::int64_t>(0, std::int64_t{1} << 53));
  return lo + (hi - lo) * (static_cast<double>(k) * 0x1.0p-53);
}
Vec3 draw_box(double h) { return Vec3(draw(-h, h), draw(-h, h), draw(-h, h)); }
// Unit vector by inverse stereographic projection (rational, no libm), either hemisphere.
Vec3 draw_unit() {
  const double a = draw(-2.0, 2.0), b = draw(-2.0, 2.0), q = 1.0 + a * a + b * b;
  const double z = (*rc::gen::arbitrary<bool>() ? 1.0 : -1.0) * (1.0 - a * a - b * b);
  return Vec3(2.0 * a / q, 2.0 * b / q, z / q);
}
// Unit vector perpendicular to the unit n, at a random angle about it (rational circle).
Vec3 draw_tangent(const Vec3& n) {
  int m = 0;
  n.cwiseAbs().minCoeff(&m);
  const Vec3 t0 = n.cross(Vec3::Unit(m)).normalized(), t1 = n.cross(t0);
  const double c = draw(-3.0, 3.0), s = *rc::gen::arbitrary<bool>() ? 1.0 : -1.0;
  return s * ((1.0 - c * c) * t0 + 2.0 * c * t1) / (1.0 + c * c);
}
Mat3 draw_rotation() {
  const Eigen::Quaterniond q(1.0, draw(-3.0, 3.0), draw(-3.0, 3.0), draw(-3.0, 3.0));
  return q.normalized().toRotationMatrix();  // any angle up to 2 atan(3 sqrt 3) = 158 deg
}

// A freshly bonded pair (zero velocities) with random material, bond and time step.
struct Pair {
  BondParams p;
  double lambda, dt;
  PairKinematics k;
};
Pair draw_pair(bool breakable) {
  Pair q;
  q.p = {draw(1e11, 1e13), draw(1e11, 1e13), draw(1e7, 1e9), draw(1e7, 1e9), breakable};
  q.lambda = draw(0.3, 1.0);
  q.dt = draw(1e-9, 5e-8);  // s, below the critical step of the smallest ball (about 9e-8 s)
  q.k.Ri = draw(2e-4, 6e-4);
  q.k.Rj = draw(2e-4, 6e-4);
  q.k.xi = draw_box(0.015);
  q.k.xj = q.k.xi + (q.k.Ri + q.k.Rj) * (1.0 + draw(-0.01, 0.01)) * draw_unit();
  q.k.vi = q.k.vj = q.k.wi = q.k.wj = Vec3::Zero();
  return q;
}
BondState bond_of(const Pair& q) { return make_bond(q.k.xi, q.k.xj, q.k.Ri, q.k.Rj, q.lambda); }
// n and xc as the kernel writes them (MODEL (23): xc = xi + (Ri + g/2) n).
Vec3 normal_of(const PairKinematics& k) { const Vec3 d = k.xj - k.xi; return d * (1.0 / d.norm()); }
Vec3 contact_point(const PairKinematics& k) {
  const double L = (k.xj - k.xi).norm();
  return k.xi + (k.Ri + 0.5 * (L - k.Ri - k.Rj)) * normal_of(k);
}
// Contact-point velocity of j relative to i, written as the kernel does (MODEL (13)).
Vec3 rel_velocity(const PairKinematics& k) {
  const Vec3 xc = contact_point(k);
  return (k.vj + k.wj.cross(xc - k.xj)) - (k.vi + k.wi.cross(xc - k.xi));
}
// Random stored forces and moments, in the plane where they must lie.
void preload(BondState& s) {
  s.Fbn = draw(-5.0, 5.0);
  s.Fbs = draw(0.0, 5.0) * draw_tangent(s.n);
  s.Mbn = draw(-1e-3, 1e-3);
  s.Mbs = draw(0.0, 1e-3) * draw_tangent(s.n);
}

struct Motion { Vec3 vi, vj, wi, wj; };
std::vector<Motion> draw_history() {  // m/s up to 0.1 (the paper's platens: 0.05), rad/s up to 200
  std::vector<Motion> h(*rc::gen::inRange(1, 201));
  for (auto& m : h) m = {draw_box(0.1), draw_box(0.1), draw_box(200.0), draw_box(200.0)};
  return h;
}
struct Record { PairKinematics k; BondResult r; BondState s; };
std::vector<Record> run(const Pair& q, const std::vector<Motion>& h) {
  BondState s = bond_of(q);
  PairKinematics k = q.k;
  std::vector<Record> out;
  for (const Motion& m : h) {
    k.vi = m.vi; k.vj = m.vj; k.wi = m.wi; k.wj = m.wj;
    k.xi += q.dt * k.vi;
    k.xj += q.dt * k.vj;
    const BondResult r = bond_parallel_step(q.p, s, k, q.dt);
    out.push_back({k, r, s});
  }
  return out;
}

// Pure relative motions of j (the terms of MODEL (25) one at a time) at fixed positions, on top of a
// common translation u: rate is a speed (m/s) for opening and sliding, a relative spin (rad/s)
// for twist and bending. Spins are split -1/2, +1/2 between i and j, so the mean spin about n
// (the twist of the stored vectors) is exactly zero, and each ball turns about the contact
// point, so the contact points do not slide.
enum class Mode { opening, sliding, twist, bending };
PairKinematics pure_motion(PairKinematics k, Mode mode, double rate, const Vec3& t, const Vec3& u) {
  const Vec3 n = normal_of(k), xc = contact_point(k);
  k.vi = k.vj = u;
  k.wi = k.wj = Vec3::Zero();
  if (mode == Mode::opening) k.vj += rate * n;
  if (mode == Mode::sliding) k.vj += rate * t;
  if (mode == Mode::twist) k.wj = 0.5 * rate * n;
  if (mode == Mode::bending) k.wj = 0.5 * rate * t;
  k.wi = -k.wj;
  k.vi -= k.wi.cross(xc - k.xi);
  k.vj -= k.wj.cross(xc - k.xj);
  return k;
}
Mode draw_mode() { return static_cast<Mode>(*rc::gen::inRange(0, 4)); }

RC_GTEST_PROP(BondParallel, NewtonThirdLawForForceAndMomentAboutAnyPoint, ()) {
  const Pair q = draw_pair(true);
  const Vec3 p = draw_box(0.03);
  for (const Record& e : run(q, draw_history())) {
    const BondResult& r = e.r;
    RC_ASSERT((r.Fi + r.Fj).isZero(0.0));  // Fi = -F exactly: negation does not round
    const Vec3 M = r.Ti + r.Tj + (e.k.xi - p).cross(r.Fi) + (e.k.xj - p).cross(r.Fj);
    // Each arm is a difference of positions of size |x|, rounded to eps |x|, then crossed.
    const double tol = 16 * eps * (r.Fj.norm() * (e.k.xi.norm() + e.k.xj.norm() + 2 * p.norm()) +
                                   r.Tj.norm() + r.Ti.norm());
    RC_ASSERT(M.norm() <= tol);
  }
}

RC_GTEST_PROP(BondParallel, InvariantUnderRigidMotion, ()) {
  const Pair q = draw_pair(false);
  const std::vector<Motion> h = draw_history();
  const Mat3 Q = draw_rotation();
  const Vec3 t = draw_box(0.02);
  Pair q2 = q;
  q2.k.xi = Q * q.k.xi + t;
  q2.k.xj = Q * q.k.xj + t;
  std::vector<Motion> h2 = h;
  for (Motion& m : h2) m = {Q * m.vi, Q * m.vj, Q * m.wi, Q * m.wj};
  const auto a = run(q, h), b = run(q2, h2);
  const BondState s0 = bond_of(q);
  double F_scale = 0.0, M_scale = 0.0;  // bounds on |F|, |Mj|: sums of the increments' sizes
  for (std::size_t i = 0; i < a.size(); ++i) {
    const PairKinematics& k = a[i].k;
    F_scale += (q.p.kn_bar + q.p.ks_bar) * s0.A * rel_velocity(k).norm() * q.dt;
    M_scale += (q.p.ks_bar * s0.J + q.p.kn_bar * s0.I) * (k.wj - k.wi).norm() * q.dt;
    // Positions of size X carry eps X of rounding, which tilts n by ~eps X / L in each step's
    // frame and increments; that error accumulates over the i + 1 steps.
    const double X = std::max(k.xi.norm(), b[i].k.xi.norm()) + q.k.Ri + q.k.Rj;
    const double rel = 32 * (i + 1) * eps * (X / (q.k.Ri + q.k.Rj) + 1.0);
    const double arm = std::max(q.k.Ri, q.k.Rj) * 1.02;
    RC_ASSERT((b[i].r.Fj - Q * a[i].r.Fj).norm() <= rel * F_scale);
    RC_ASSERT((b[i].r.Fi - Q * a[i].r.Fi).norm() <= rel * F_scale);
    RC_ASSERT((b[i].r.Tj - Q * a[i].r.Tj).norm() <= rel * (arm * F_scale + M_scale));
    RC_ASSERT((b[i].r.Ti - Q * a[i].r.Ti).norm() <= rel * (arm * F_scale + M_scale));
    // E is quadratic in the stored quantities: its error is 2 rel times the largest energy.
    const double E_scale = sq(F_scale) / (std::min(q.p.kn_bar, q.p.ks_bar) * s0.A) +
                           sq(M_scale) / std::min(q.p.ks_bar * s0.J, q.p.kn_bar * s0.I);
    RC_ASSERT(std::abs(bond_energy(q.p, b[i].s) - bond_energy(q.p, a[i].s)) <= 2 * rel * E_scale);
  }
}

// The cement disc of two unequal balls is sized by the smaller (MODEL (22)): Rb = lambda
// min(Ri, Rj) whichever ball is i, A = pi Rb^2, I = pi Rb^4 / 4, J = 2 I. Each is one or two
// roundings of the same products: 4 ulp.
TEST(BondParallel, TheSmallerBallSizesTheBond) {
  const double small = 3e-4, large = 5e-4, lambda = 0.5;
  for (const bool small_first : {true, false}) {
    const double Ri = small_first ? small : large, Rj = small_first ? large : small;
    const BondState s = make_bond(Vec3::Zero(), Vec3(Ri + Rj, 0, 0), Ri, Rj, lambda);
    EXPECT_EQ(s.Rb, 1.5e-4);  // 0.5 x 3e-4: halving is exact
    const double Rb2 = 1.5e-4 * 1.5e-4;
    EXPECT_NEAR(s.A, std::numbers::pi * Rb2, 4e-16 * s.A);
    EXPECT_NEAR(s.I, std::numbers::pi * Rb2 * Rb2 / 4.0, 4e-16 * s.I);
    EXPECT_NEAR(s.J, 2.0 * s.I, 4e-16 * s.J);
    EXPECT_NEAR(s.inv_A * s.A, 1.0, 4e-16);
    EXPECT_NEAR(s.Rb_by_I * s.I, s.Rb, 4e-16 * s.Rb);
  }
}

RC_GTEST_PROP(BondParallel, StressFreeAtCreation, ()) {
  const Pair q = draw_pair(true);
  // A common translation: V = vj - vi and wj - wi are exactly zero, so is every increment.
  BondState s = bond_of(q);
  PairKinematics k = q.k;
  k.vi = k.vj = draw_box(0.1);
  const BondResult r = bond_parallel_step(q.p, s, k, q.dt);
  RC_ASSERT(r.Fj.isZero(0.0) && r.Tj.isZero(0.0) && r.Ti.isZero(0.0));
  RC_ASSERT(r.broke == BreakMode::none && bond_energy(q.p, s) == 0.0);
  // A common rigid spin w over a leapfrog step: the centre line turns about its mid-step
  // position d_mid, vj - vi = w x d_mid, and d(n) = d_mid + dt/2 (vj - vi) (the kernel resolves
  // the step on d_mid): V is zero up to rounding.
  k.wi = k.wj = draw_box(200.0);
  const Vec3 d_mid = q.k.xj - q.k.xi;
  k.vj = k.vi + k.wi.cross(d_mid);
  k.xj = k.xi + d_mid + (0.5 * q.dt) * (k.vj - k.vi);
  BondState s2 = make_bond(k.xi, k.xj, q.k.Ri, q.k.Rj, q.lambda);
  const BondResult r2 = bond_parallel_step(q.p, s2, k, q.dt);
  // V is a sum of terms of size |v| and |w| (Ri + Rj), each rounded to an ulp or two; positions
  // of size |x| round to eps |x|, which the spin turns into eps |w| |x| of velocity.
  const double V_size = k.vi.norm() + k.vj.norm() + k.wi.norm() * (q.k.Ri + q.k.Rj + k.xi.norm() + k.xj.norm());
  const double dF = 8 * eps * (q.p.kn_bar + q.p.ks_bar) * s2.A * V_size * q.dt;
  RC_ASSERT(r2.Fj.norm() <= dF);
  RC_ASSERT(s2.Mbn == 0.0 && s2.Mbs.isZero(0.0));  // wj - wi = 0 exactly
}

RC_GTEST_PROP(BondParallel, SmallIncrementsFollowTheStiffnesses, ()) {
  // The drawn pair is the geometry at the middle of the step, where the kernel resolves the
  // motion; leapfrog puts the balls dt/2 further at step n.
  const Pair q = draw_pair(false);
  BondState s = bond_of(q);
  preload(s);
  const BondState s0 = s;
  const Vec3 n = s.n, t = draw_tangent(n);
  const Mode mode = draw_mode();
  const double rate = (mode == Mode::opening || mode == Mode::sliding) ? draw(-0.1, 0.1)
                                                                        : draw(-200.0, 200.0);
  PairKinematics k = pure_motion(q.k, mode, rate, t, draw_box(0.1));
  k.xi += (0.5 * q.dt) * k.vi;
  k.xj += (0.5 * q.dt) * k.vj;
  bond_parallel_step(q.p, s, k, q.dt);
  const double dU = rate * q.dt;  // m or rad, the one prescribed relative motion
  const double kA = q.p.kn_bar * s.A, sA = q.p.ks_bar * s.A;  // N/m
  const double sJ = q.p.ks_bar * s.J, kI = q.p.kn_bar * s.I;  // N m/rad
  // The stored vectors are carried onto the end plane (no mean spin about n: no twist) and the
  // in-plane increments are projected onto it, as the kernel does.
  const Vec3 n_end = normal_of(k);
  auto on_end = [&](const Vec3& u) { return Vec3(u - n_end * n_end.dot(u)); };
  const double Fbn = s0.Fbn + (mode == Mode::opening ? kA * dU : 0.0);
  const Vec3 Fbs = rotate_onto_plane(s0.Fbs, n, n_end, 0.0) + (mode == Mode::sliding ? on_end(-sA * dU * t) : Vec3::Zero());
  const double Mbn = s0.Mbn + (mode == Mode::twist ? -sJ * dU : 0.0);
  const Vec3 Mbs = rotate_onto_plane(s0.Mbs, n, n_end, 0.0) + (mode == Mode::bending ? on_end(-kI * dU * t) : Vec3::Zero());
  // V and dTheta are sums of a few terms, each exact to an ulp or two of the speeds involved
  // (16 eps of the kinematic scale; positions of size X round to eps X, tilting the mid-step
  // frame by eps X / R), and the stored values round to a few ulp of themselves when added to
  // and carried onto the plane (4 eps of old + new).
  const double R = q.k.Ri + q.k.Rj, X = k.xi.norm() + k.xj.norm();
  const double Us = (k.vi.norm() + k.vj.norm() + (k.wi.norm() + k.wj.norm()) * R) * q.dt * (1.0 + X / R);  // m
  const double Ts = (k.wi.norm() + k.wj.norm()) * q.dt * (1.0 + X / R);                                  // rad
  auto tol = [](double K_times_scale, double before, double after) {
    return 16 * eps * K_times_scale + 4 * eps * (before + after);
  };
  RC_ASSERT(std::abs(s.Fbn - Fbn) <= tol(kA * Us, std::abs(s0.Fbn), std::abs(s.Fbn)));
  RC_ASSERT((s.Fbs - Fbs).norm() <= tol(sA * Us, s0.Fbs.norm(), s.Fbs.norm()));
  RC_ASSERT(std::abs(s.Mbn - Mbn) <= tol(sJ * Ts, std::abs(s0.Mbn), std::abs(s.Mbn)));
  RC_ASSERT((s.Mbs - Mbs).norm() <= tol(kI * Ts, s0.Mbs.norm(), s.Mbs.norm()));
}

// Rate (m/s or rad/s) of a pure mode that raises its stress by strength / N_t per step (MODEL (25), (27)):
// d(sigma) = kn_bar dUn (opening), kn_bar Rb dTs (bending); d(tau) = ks_bar dUs, ks_bar Rb dTn.
bool is_tensile(Mode m) { return m == Mode::opening || m == Mode::bending; }
double rate_to_fail(const Pair& q, const BondState& s, Mode m, double N_t) {
  const double r = (is_tensile(m) ? q.p.sigma_c : q.p.tau_c) / N_t;  // Pa per step
  const double K = is_tensile(m) ? q.p.kn_bar : q.p.ks_bar;
  return r / (K * q.dt * (m == Mode::opening || m == Mode::sliding ? 1.0 : s.Rb));
}

// Drives one pure mode at a constant rate and checks the break happens at the first step
// where the stress reaches the strength, in the right mode, and that a broken bond is inert.
// The balls keep their positions while the drive loads the bond, so the drive must move no
// centre relative to the other: bending about the contact point moves the centres of unequal
// balls apart along t x n at (Rj - Ri) w / 2, and over the large rotation to failure (up to
// 0.4 rad) that motion, frozen in place, loads the bond in compression as well. Bending is
// therefore drawn between equal balls; the other modes move no centre relative to the other.
RC_GTEST_PROP(BondParallel, BreaksWhenTheStressFirstReachesTheStrength, ()) {
  const Mode mode = draw_mode();
  Pair q = draw_pair(true);
  if (mode == Mode::bending) {
    const Vec3 n = normal_of(q.k);
    q.k.Rj = q.k.Ri;
    q.k.xj = q.k.xi + (2.0 * q.k.Ri) * (1.0 + draw(-0.01, 0.01)) * n;
  }
  BondState s = bond_of(q);
  const bool tensile = is_tensile(mode);
  const double strength = tensile ? q.p.sigma_c : q.p.tau_c;
  const double N_t = draw(20.0, 2000.0);  // steps to failure
  const double sign = mode == Mode::opening || *rc::gen::arbitrary<bool>() ? 1.0 : -1.0;
  const double rate = sign * rate_to_fail(q, s, mode, N_t);
  const PairKinematics k = pure_motion(q.k, mode, rate, draw_tangent(s.n), draw_box(0.1));
  auto stress = [&](const BondState& b) { return tensile ? bond_sigma_max(b) : bond_tau_max(b); };
  int broke_at = -1;
  for (int step = 1; step <= static_cast<int>(N_t) + 3 && broke_at < 0; ++step) {
    const double before = stress(s);
    const double E_before = bond_energy(q.p, s);
    const BondResult res = bond_parallel_step(q.p, s, k, q.dt);
    if (res.broke == BreakMode::none) {
      RC_ASSERT(s.intact && stress(s) < strength);
      continue;
    }
    broke_at = step;
    RC_ASSERT(res.broke == (tensile ? BreakMode::tensile : BreakMode::shear));
    RC_ASSERT(before < strength && stress(s) >= strength && !s.intact);
    RC_ASSERT(res.Fj.isZero(0.0) && res.Fi.isZero(0.0) && res.Tj.isZero(0.0) && res.Ti.isZero(0.0));
    BondState at_failure = s;
    at_failure.intact = true;
    // A pure mode loads one component linearly, for which the energy at the middle of the step
    // (what the kernel releases) is exactly sqrt(E_old E_new); the sliding mode's tilt of the
    // frame and the rounding of ~N_t increments stay below 1e-9 relative.
    const double E_at_failure = bond_energy(q.p, at_failure);
    RC_ASSERT(res.released > 0.0);
    RC_ASSERT(std::abs(res.released - std::sqrt(E_before * E_at_failure)) <= 1e-9 * E_at_failure);
    RC_ASSERT(bond_energy(q.p, s) == 0.0);
    const BondResult after = bond_parallel_step(q.p, s, k, q.dt);  // a broken bond is inert
    RC_ASSERT(after.Fj.isZero(0.0) && after.broke == BreakMode::none && after.released == 0.0);
  }
  // Summing N_t equal increments rounds by ~N_t eps relative: the step may shift by one.
  RC_ASSERT(broke_at >= static_cast<int>(std::ceil(N_t)) - 1);
  RC_ASSERT(broke_at <= static_cast<int>(std::ceil(N_t)) + 1);
}

RC_GTEST_PROP(BondParallel, UnbreakableBondsNeverBreak, ()) {
  const Pair q = draw_pair(false);
  BondState s = bond_of(q);
  const Mode mode = draw_mode();
  const double N_t = draw(20.0, 300.0);  // steps a breakable bond would last
  const PairKinematics k = pure_motion(q.k, mode, rate_to_fail(q, s, mode, N_t),
                                       draw_tangent(s.n), draw_box(0.1));
  double peak = 0.0;  // largest stress / strength seen
  for (int step = 0; step < 3 * N_t; ++step) {
    const BondResult r = bond_parallel_step(q.p, s, k, q.dt);
    RC_ASSERT(r.broke == BreakMode::none && s.intact && r.released == 0.0);
    RC_ASSERT(r.Fj == -s.Fbn * s.n + s.Fbs);
    peak = std::max({peak, bond_sigma_max(s) / q.p.sigma_c, bond_tau_max(s) / q.p.tau_c});
  }
  RC_ASSERT(peak > 2.0);  // the drive went well past a strength: a breakable bond would break
}

// scenes/bonded_pair_tension.toml: two r = 0.5 mm balls 1 mm apart, lambda 0.5,
// kn_bar 4e12 N/m^3, sigma_c = tau_c = 1e8 Pa, ball j pulled along +x at 0.1 m/s, dt 1e-8 s.
// It must break in tension at Fbn = sigma_c pi (lambda r)^2 = 19.635 N, after 2.5e-5 m.
TEST(BondParallel, TensionSceneBreaksAtTheTensileStrength) {
  const double r = 5e-4, lambda = 0.5, dt = 1e-8;
  const BondParams p{4e12, 4e12, 1e8, 1e8, true};
  PairKinematics k{Vec3::Zero(), Vec3(1e-3, 0, 0), Vec3::Zero(), Vec3(0.1, 0, 0),
                   Vec3::Zero(), Vec3::Zero(), r, r};
  BondState s = make_bond(k.xi, k.xj, r, r, lambda);
  double work = 0.0;  // J, done by the pull on the bond: trapezoid of the bond's tension
  double work_to_mid = 0.0;  // J, the same up to the middle of the last step
  BondResult res{};
  int step = 0;
  while (res.broke == BreakMode::none && step < 40000) {  // 4e-4 s, the scene's duration
    const double Fbn_old = s.Fbn, x_old = k.xj.x();
    k.xj += dt * k.vj;
    res = bond_parallel_step(p, s, k, dt);
    work_to_mid = work + 0.5 * Fbn_old * (k.xj.x() - x_old);
    work += 0.5 * (Fbn_old + s.Fbn) * (k.xj.x() - x_old);
    ++step;
  }
  ASSERT_EQ(res.broke, BreakMode::tensile);
  const double F_c = 1e8 * std::numbers::pi * sq(lambda * r);  // N
  EXPECT_NEAR(s.Fbn, 19.635, 1e-3 * 19.635);  // the scene's stated value (19.635 N), to 0.1%
  EXPECT_NEAR(s.Fbn, F_c, 1e-3 * F_c);        // one step adds 4e-5 of F_c: well inside 0.1%
  // The pull moves j by 1e-9 m a step, 4e-5 of the opening at the break: 1e-4 allows the
  // step on either side of the exact one.
  EXPECT_NEAR(k.xj.x() - 1e-3, 2.5e-5, 1e-4 * 2.5e-5);
  EXPECT_NEAR(step * dt, 2.5e-4, 1e-4 * 2.5e-4);
  // Linear spring: the trapezoidal work is exact, up to 2.5e4 roundings of the sum (1e-10);
  // the bond releases its energy at the middle of the break step.
  EXPECT_NEAR(bond_energy(p, [&] { BondState b = s; b.intact = true; return b; }()), work, 1e-10 * work);
  EXPECT_NEAR(res.released, work_to_mid, 1e-10 * work);
  // 1/2 F^2 / (kn_bar A) with F within 0.1% of F_c: within 0.2%.
  const double E_c = 0.5 * sq(F_c) / (4e12 * std::numbers::pi * sq(lambda * r));  // J
  EXPECT_NEAR(res.released, E_c, 2e-3 * E_c);
}

// Work of the bond on both balls over one leapfrog step: trapezoid of the forces and moments
// at the two ends of the step (old, new) with the velocities of the step (as the ledger, MODEL section 7).
double step_work(const BondResult& o, const BondResult& r, const PairKinematics& k, double dt,
                 double* abs_sum) {
  const Vec3 sums[4] = {o.Fi + r.Fi, o.Ti + r.Ti, o.Fj + r.Fj, o.Tj + r.Tj};
  const Vec3* rates[4] = {&k.vi, &k.wi, &k.vj, &k.wj};
  double W = 0.0;
  for (int c = 0; c < 4; ++c) {
    W += 0.5 * sums[c].dot(*rates[c]) * dt;
    *abs_sum += 0.5 * dt * sums[c].norm() * rates[c]->norm();  // the size before cancellation
  }
  return W;
}

// Exact form of "stored energy = work done on the bond": with no relative translation of the
// centres (vi = vj, so the frame stays put under leapfrog) and no mean spin about n, each
// increment obeys E_new - E_old = -1/2 (F_old + F_new).V dt - 1/2 (M_old + M_new).dTheta
// exactly (MODEL (25) is linear in the increments), and V dt, dTheta are what the balls' velocities
// and spins do. A common spin c in the plane slides the contact point; a relative spin w bends
// and twists the bond.
RC_GTEST_PROP(BondParallel, StoredEnergyEqualsWorkOnTheBondExactly, ()) {
  const Pair q = draw_pair(false);
  BondState s = bond_of(q);
  const Vec3 n = normal_of(q.k);
  BondResult old{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), BreakMode::none, 0.0};
  double W = 0.0, W_abs = 0.0;
  for (int step = *rc::gen::inRange(1, 201); step > 0; --step) {
    PairKinematics k = q.k;
    const Vec3 c = draw(-200.0, 200.0) * draw_tangent(n), w = draw_box(200.0);  // rad/s
    k.wi = c - 0.5 * w;
    k.wj = c + 0.5 * w;
    k.vi = k.vj = draw_box(0.1);
    const BondResult r = bond_parallel_step(q.p, s, k, q.dt);
    W += step_work(old, r, k, q.dt, &W_abs);
    old = r;
  }
  const double E = bond_energy(q.p, s);
  // Each work term is a dot product of rounded quantities (a few ulp of its size), and the
  // energy itself rounds to a few ulp: 64 eps of everything summed.
  RC_ASSERT(std::abs(E + W) <= 64 * eps * (W_abs + E));
}

// The physical path: ball i held at rest, ball j moving and spinning smoothly (leapfrog,
// velocities at half steps). The frame turns and j's lever arm changes during each step, so the
// stored energy and minus the trapezoidal work part by the discretisation only: over a fixed
// duration |E + W| must fall at second order in dt (the kernel resolves each step on its
// mid-step frame; resolved on the end frame it fell at first order).
double elastic_path_gap(double dt, int mode, double* W_abs) {
  const double T = 2e-5;  // s, the duration of the path
  BondParams p{4e12, 3e12, 1e8, 1e8, false};
  PairKinematics k;
  k.Ri = 4e-4;
  k.Rj = 3e-4;
  k.xi = Vec3::Zero();
  k.vi = k.wi = Vec3::Zero();
  k.xj = (k.Ri + k.Rj) * Vec3(0.6, 0.0, 0.8);
  BondState s = make_bond(k.xi, k.xj, k.Ri, k.Rj, 0.5);
  const double Om = 2.0 * std::numbers::pi / T;  // rad/s
  // m/s and rad/s: a drift plus an oscillation of the velocity; a steady spin (mode 0) or a
  // steady plus an oscillating one (mode 1).
  const Vec3 a(0.02, -0.01, 0.03), b(-0.03, 0.04, 0.01);
  const Vec3 c(100.0, -200.0, 50.0), e(-150.0, 120.0, 90.0);
  BondResult old{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), BreakMode::none, 0.0};
  double W = 0.0;
  *W_abs = 0.0;
  const int steps = int(std::lround(T / dt));
  for (int n = 1; n <= steps; ++n) {
    const double t = (n - 0.5) * dt;  // s, the half step the velocities live at
    k.vj = a + std::cos(Om * t) * b;
    k.wj = c + (mode == 0 ? 0.0 : std::sin(Om * t)) * e;
    k.xj += dt * k.vj;
    const BondResult r = bond_parallel_step(p, s, k, dt);
    W += step_work(old, r, k, dt, W_abs);
    old = r;
  }
  return std::abs(bond_energy(p, s) + W);
}

TEST(BondParallel, StoredEnergyEqualsWorkAlongAnElasticPathAtSecondOrder) {
  for (int mode = 0; mode < 2; ++mode) {
    double W_abs;
    const double e1 = elastic_path_gap(4e-8, mode, &W_abs), e2 = elastic_path_gap(2e-8, mode, &W_abs),
                 e3 = elastic_path_gap(1e-8, mode, &W_abs);
    std::printf("mode %d: |E + W| = %.3e, %.3e, %.3e of %.3e J: orders %.2f, %.2f\n", mode, e1, e2, e3,
                W_abs, std::log2(e1 / e2), std::log2(e2 / e3));
    // The gap is discretisation, far above rounding (64 eps of the work's size).
    ASSERT_GT(e3, 1e3 * 64 * eps * W_abs);
    // Second order gives 4 per halving, first order 2: 3 tells them apart with room for the
    // higher-order terms.
    EXPECT_GT(e1 / e2, 3.0) << "mode " << mode;
    EXPECT_GT(e2 / e3, 3.0) << "mode " << mode;
  }
}

// Objectivity of the incremental law: a loaded bond carried by a rigid rotation of the pair
// keeps its forces in the rotating frame. The pair turns each step by the Cayley rotation with
// vector u = Omega dt / 2 (angle 2 atan |u|), velocities are chords (x_new - x_old) / dt, both
// spins are Omega. Then the tilt n_old -> n_new followed by the Cayley twist by Omega.n dt is
// exactly that rotation (u.n_old = u.n_new), and the only error is the increment from the
// chord velocity, V = Omega x (d_old - d_new) / 2 = O(|Omega|^2 L dt), which the test sums.
RC_GTEST_PROP(BondParallel, RigidRotationCarriesTheStoredForces, ()) {
  const Pair q = draw_pair(false);
  BondState s = bond_of(q);
  preload(s);
  const Vec3 Omega = draw_box(200.0), pivot = q.k.xi + draw_box(2e-3);
  const Vec3 u = 0.5 * q.dt * Omega;
  const Mat3 Q = Eigen::Quaterniond(1.0, u.x(), u.y(), u.z()).normalized().toRotationMatrix();
  Vec3 Fs_ref = s.Fbs, Ms_ref = s.Mbs;
  const double Fbn0 = s.Fbn, Mbn0 = s.Mbn;
  PairKinematics k = q.k;
  k.wi = k.wj = Omega;
  double V_sum = 0.0;  // m, sum of |V| dt
  const int steps = *rc::gen::inRange(1, 201);
  for (int step = 0; step < steps; ++step) {
    const Vec3 xi = pivot + Q * (k.xi - pivot), xj = pivot + Q * (k.xj - pivot);
    k.vi = (xi - k.xi) / q.dt;
    k.vj = (xj - k.xj) / q.dt;
    k.xi = xi;
    k.xj = xj;
    bond_parallel_step(q.p, s, k, q.dt);
    V_sum += rel_velocity(k).norm() * q.dt;
    Fs_ref = Q * Fs_ref;
    Ms_ref = Q * Ms_ref;
  }
  // Rounding: each step's two rotations (kernel and reference) and the update cost ~16 ulp of
  // the stored value, itself at most the preload plus the increments.
  const double round = 32 * eps * (steps + 1);
  const double dFn = q.p.kn_bar * s.A * V_sum, dFs = q.p.ks_bar * s.A * V_sum;  // N
  const double F0 = std::abs(Fbn0) + Fs_ref.norm() + dFn + dFs;  // N
  const double M0 = std::abs(Mbn0) + Ms_ref.norm();                // N m
  RC_ASSERT(std::abs(s.Fbn - Fbn0) <= dFn + round * F0);
  RC_ASSERT((s.Fbs - Fs_ref).norm() <= dFs + round * F0);
  RC_ASSERT(std::abs(s.Mbn - Mbn0) <= round * M0);  // wj - wi = 0 exactly: no moment increment
  RC_ASSERT((s.Mbs - Ms_ref).norm() <= round * M0);
}

// The engine steps bonds W at a time (bond_parallel_steps, lanes/bond_parallel_lanes.hpp: W = 2 with SSE2,
// 4 with AVX). W random bonds with random preloads (some over half their strength, so that
// breaks happen in any lane, at different steps, and a broken one then rides along) and
// random motions: every state and result must be the bits of W separate bond_parallel_step
// calls.
bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0; }
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }
bool same_bits(const BondState& a, const BondState& b) {
  return same_bits(a.Fbn, b.Fbn) && same_bits(a.Fbs, b.Fbs) && same_bits(a.Mbn, b.Mbn) &&
         same_bits(a.Mbs, b.Mbs) && same_bits(a.n, b.n) && a.intact == b.intact;
}
bool same_bits(const BondResult& a, const BondResult& b) {
  return same_bits(a.Fi, b.Fi) && same_bits(a.Fj, b.Fj) && same_bits(a.Ti, b.Ti) &&
         same_bits(a.Tj, b.Tj) && a.broke == b.broke && same_bits(a.released, b.released);
}
// W bonds on lanes against W single steps; step(p, s, k, dt, out) runs the lanes.
template <int W, class Step>
void check_lanes_are_single_steps(Step&& step) {
  Pair q[W];
  q[0] = draw_pair(*rc::gen::arbitrary<bool>());
  for (int a = 1; a < W; ++a) {
    q[a] = draw_pair(true);
    q[a].dt = q[0].dt;  // one time step for all, as in the engine
  }
  BondState lane[W], single[W];
  PairKinematics k[W];
  const BondParams* p[W];
  BondState* s[W];
  for (int a = 0; a < W; ++a) {
    lane[a] = bond_of(q[a]);
    preload(lane[a]);
    lane[a].Fbn *= draw(0.0, 0.9) * q[a].p.sigma_c * lane[a].A / 5.0;  // up to 0.9 of sigma_c
    single[a] = lane[a];
    k[a] = q[a].k;
    p[a] = &q[a].p;
    s[a] = &lane[a];
  }
  const std::vector<Motion> h = draw_history();
  bool broke[W] = {};
  for (std::size_t n = 0; n < h.size(); ++n) {
    for (int a = 0; a < W; ++a) {
      const Motion& m = h[(n + std::size_t(a) * 7) % h.size()];  // different motions
      k[a].vi = m.vi; k[a].vj = m.vj; k[a].wi = m.wi; k[a].wj = m.wj;
      k[a].xi += q[a].dt * k[a].vi;
      k[a].xj += q[a].dt * k[a].vj;
    }
    BondResult lanes_out[W];
    step(p, s, k, q[0].dt, lanes_out);
    for (int a = 0; a < W; ++a) {
      const BondResult one = bond_parallel_step(q[a].p, single[a], k[a], q[0].dt);
      RC_ASSERT(same_bits(lanes_out[a], one));
      RC_ASSERT(same_bits(lane[a], single[a]));
      broke[a] = broke[a] || one.broke != BreakMode::none;
    }
  }
  RC_CLASSIFY(broke[0], "lane 0 broke");
  RC_CLASSIFY(broke[W - 1], "last lane broke");
}
RC_GTEST_PROP(BondParallel, TwoLanesAreTwoSingleSteps, ()) {
  check_lanes_are_single_steps<2>([](const BondParams* const* p, BondState* const* s,
                                     const PairKinematics* k, double dt, BondResult* out) {
    bond_parallel_steps<Lane2>(p, s, two_balls<Lane2>([&](int a) -> const PairKinematics& { return k[a]; }), dt,
                               [&](int a, const BondResult& r) { out[a] = r; });
  });
}
// The AVX kernel needs an AVX caller that inlines it (lanes/lane4.hpp).
[[CRUMBLE_AVX, gnu::flatten]] void bond_steps4(const BondParams* const* p, BondState* const* s,
                                                const PairKinematics* k, double dt, BondResult* out) {
  bond_parallel_steps<Lane4>(p, s, two_balls<Lane4>([&](int a) -> const PairKinematics& { return k[a]; }), dt,
                             [&](int a, const BondResult& r) { out[a] = r; });
}
RC_GTEST_PROP(BondParallel, FourLanesAreFourSingleSteps, ()) {
  // The engine runs four lanes exactly on CPUs with AVX (engine.hpp, kernels); every x86-64 CPU
  // since 2011 has it, so a CPU without it fails here rather than skip the check.
  RC_ASSERT(cpu_has_avx());
  check_lanes_are_single_steps<4>(bond_steps4);
}
[[CRUMBLE_AVX512, gnu::flatten]] void bond_steps8(const BondParams* const* p, BondState* const* s,
                                                   const PairKinematics* k, double dt, BondResult* out) {
  bond_parallel_steps<Lane8>(p, s, two_balls<Lane8>([&](int a) -> const PairKinematics& { return k[a]; }), dt,
                             [&](int a, const BondResult& r) { out[a] = r; });
}
TEST(BondParallel, EightLanesAreEightSingleSteps) {
  // The engine runs eight lanes only on CPUs with AVX-512F and VL (engine.hpp, kernels); on
  // another CPU no engine path runs them and there is nothing to compare.
  if (!cpu_has_avx512vl()) GTEST_SKIP() << "no AVX-512VL: the engine never runs eight lanes here";
  EXPECT_TRUE(rc::check("eight lanes are eight single steps", [] { check_lanes_are_single_steps<8>(bond_steps8); }));
}

// The lanes give rotate_onto_plane's bits too, including a flip beyond 120 degrees (no tilt).
RC_GTEST_PROP(RotateOntoPlane, TwoLanesAreTwoSingleRotations, ()) {
  Vec3 v[2], n_old[2], n_new[2];
  double twist[2];
  for (int a = 0; a < 2; ++a) {
    n_old[a] = draw_unit();
    n_new[a] = *rc::gen::arbitrary<bool>() ? draw_unit() : (n_old[a] + draw(0.0, 1.0) * draw_unit()).normalized();
    v[a] = draw(0.0, 10.0) * draw_tangent(n_old[a]);
    twist[a] = draw(-0.2, 0.2);
  }
  const V3<Lane2> r = rotate_onto_plane(lanes(v[0], v[1]), lanes(n_old[0], n_old[1]),
                                        lanes(n_new[0], n_new[1]), Lane2::of(twist[0], twist[1]));
  RC_ASSERT(same_bits(lane0(r), rotate_onto_plane(v[0], n_old[0], n_new[0], twist[0])));
  RC_ASSERT(same_bits(lane1(r), rotate_onto_plane(v[1], n_old[1], n_new[1], twist[1])));
}

// rotate_onto_plane (core/contact_frame.hpp): a proper rotation taking the old plane onto the
// new one: it keeps lengths and angles, maps the old normal's orientation onto the new one.
RC_GTEST_PROP(RotateOntoPlane, IsARotationOntoTheNewPlane, ()) {
  const Vec3 n_old = draw_unit();
  const Vec3 n_new = (n_old + draw(0.0, 1.0) * draw_unit()).normalized();  // within 90 deg
  const double twist = draw(-0.2, 0.2);
  const Vec3 v1 = draw(0.0, 10.0) * draw_tangent(n_old);
  const Vec3 v2 = draw(0.0, 10.0) * draw_tangent(n_old);
  const Vec3 r1 = rotate_onto_plane(v1, n_old, n_new, twist);
  const Vec3 r2 = rotate_onto_plane(v2, n_old, n_new, twist);
  // A handful of roundings in the Rodrigues and Cayley steps: 16 ulp of the lengths involved.
  const double tol = 16 * eps * (v1.norm() + 1.0) * (v2.norm() + 1.0);
  RC_ASSERT(std::abs(r1.norm() - v1.norm()) <= tol);
  RC_ASSERT(std::abs(r1.dot(n_new)) <= tol);
  RC_ASSERT(std::abs(r1.dot(r2) - v1.dot(v2)) <= tol);
  RC_ASSERT((r1.cross(r2) - v1.cross(v2).dot(n_old) * n_new).norm() <= 2 * tol);
}

RC_GTEST_PROP(RotateOntoPlane, IsTheIdentityWithoutTurnAndATwistAboutTheNormal, ()) {
  const Vec3 n = draw_unit();
  const Vec3 v = draw(0.1, 10.0) * draw_tangent(n);
  // n.n = 1 to 2 ulp, so the identity is exact to a few ulp of |v|.
  RC_ASSERT((rotate_onto_plane(v, n, n, 0.0) - v).norm() <= 4 * eps * v.norm());
  // A pure twist is right-handed about n by 2 atan(theta / 2) = theta - theta^3 / 12 + ...
  const double theta = draw(-0.2, 0.2);
  const Vec3 r = rotate_onto_plane(v, n, n, theta);
  const double sin_phi = v.cross(r).dot(n) / v.squaredNorm();
  // Cayley vs exact angle: |sin(2 atan(theta/2)) - sin(theta)| <= |theta|^3 / 12 (+ rounding).
  RC_ASSERT(std::abs(sin_phi - std::sin(theta)) <= std::abs(sq(theta) * theta) / 12 + 16 * eps);
  RC_ASSERT(std::abs(r.norm() - v.norm()) <= 16 * eps * v.norm());
}

}  // namespace
}  // namespace crumble
