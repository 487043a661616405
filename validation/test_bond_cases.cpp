// Validation cases of the parallel bond (MODEL section 3) run through the whole engine: build_simulation
// and step(), leapfrog, damping and the ledger included (validation/README.md section 2 has the
// table). Expected values are derived here from the bond model; none is taken from a run.
//
// Time centring used in the expected values: a prescribed (fixed) ball moves with its given
// velocity, x(n) = x(0) + n v dt, while the bond at step n has taken n + 1 increments (the
// first one, at step 0, uses v(-1/2) = the given velocity). So the bond leads the positions by
// one increment, and a break found at step n means n + 1 increments reached the strength.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/scene_build.hpp"
#include "io/scene_toml.hpp"
#include "oracle/bonded_pair.hpp"
#include "oracle/paper_materials.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;
using namespace crumble::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
// Table 1 of the paper: kn_bar = ks_bar = 4e12 N/m^3, sigma_c = tau_c = 1e8 Pa, lambda 0.5.
constexpr double kKnBar = oracle::kPaper.kn_bar, kKsBar = oracle::kPaper.ks_bar;
constexpr double kSigmaC = oracle::kPaper.sigma_c, kTauC = oracle::kPaper.tau_c;
constexpr double kR = oracle::kPairRadius;        // m, ball radius
constexpr double kRb = oracle::kPaper.lambda * kR;  // m, bond radius lambda r
constexpr double kA = kPi * kRb * kRb;                    // m^2
constexpr double kI = kPi * kRb * kRb * kRb * kRb / 4.0;  // m^4
constexpr double kJ = kPi * kRb * kRb * kRb * kRb / 2.0;  // m^4

void report(const char* quantity, double expected, double observed, double tol) {
  std::printf("VALIDATION | %s | expected %.9g | observed %.9g | rel. error %.3g | tolerance %.3g\n",
              quantity, expected, observed, std::abs(observed - expected) / std::abs(expected), tol);
}

BondMaterialSpec paper_bond(bool breakable) {
  return {"pb", kKnBar, kKsBar, kSigmaC, kTauC, 0.5, breakable};
}

// Two balls of radius kR touching along x, bonded, both prescribed: ball 0 at the origin with
// spin w0, ball 1 at (2r, 0, 0) with velocity v1 and spin w1. dt = 1e-8 s. The scene of the
// oracle's bond cases (src/oracle/bonded_pair.hpp).
SceneSpec prescribed_pair(const Array3& v1, const Array3& w0, const Array3& w1) {
  return read_scene_text(oracle::bonded_pair_scene("# a held bonded pair\n", {v1, w0, w1}, 40000), "<prescribed_pair>");
}

// Steps until the first break (or max_steps); returns the number of steps taken.
std::int64_t run_to_break(Simulation& sim, std::int64_t max_steps) {
  std::int64_t n = 0;
  while (n < max_steps && sim.breaks.empty()) { step(sim); ++n; }
  return n;
}

}  // namespace

// Case 1: scenes/bonded_pair_tension.toml as shipped. Ball 1 is pulled along the bond at
// V = 0.1 m/s; the opening grows by V dt = 1e-9 m per step and sigma = Fbn / A = kn_bar U_n
// reaches sigma_c = 1e8 Pa at U_n = sigma_c / kn_bar = 2.5e-5 m, i.e. after 25000 increments.
TEST(BondCases, TensilePairFromScene) {
  const SceneSpec spec = read_scene(CRUMBLE_SOURCE_DIR "/scenes/bonded_pair_tension.toml");
  Simulation sim = build_simulation(spec);
  const double V = spec.balls[1].velocity[0], dt = *spec.run.dt;  // 0.1 m/s, 1e-8 s
  const double Fbn_c = kSigmaC * kA;                // N, 19.635
  const double Un_c = kSigmaC / kKnBar;             // m, 2.5e-5
  const double E_c = Fbn_c * Fbn_c / (2.0 * kKnBar * kA);  // J
  const std::int64_t n_expected = std::llround(Un_c / (V * dt)) - 1;  // 24999, see the header
  const std::int64_t total = std::llround(*spec.stages[0].duration / dt);
  sim.restart_ledger = true;  // takes effect at the end of step 0
  run_to_break(sim, total);
  ASSERT_EQ(sim.breaks.size(), 1u);
  const BreakRecord& b = sim.breaks[0];
  const BondState& bs = sim.scene.bonds[0].state;
  const double opening = (sim.scene.x[1] - sim.scene.x[0]).norm() - 2.0 * kR;  // at x(n + 1)

  // 25000 equal increments summed in floating point may land a hair either side of sigma_c.
  report("tension: break step", double(n_expected), double(b.step), 1.0 / double(n_expected));
  EXPECT_NEAR(double(b.step), double(n_expected), 1.0);
  EXPECT_EQ(b.mode, BreakMode::tensile);
  EXPECT_EQ(b.bond, 0);
  // The bond's force at failure is within one increment kn_bar A V dt (4e-5 of Fbn_c) above.
  report("tension: Fbn at break sigma_c pi (lambda r)^2 [N]", Fbn_c, bs.Fbn, 1e-4);
  EXPECT_NEAR(bs.Fbn, Fbn_c, 1e-4 * Fbn_c);
  // Geometric opening after the break step's advance, x(n + 1): the crossing step +-1 (4e-5).
  report("tension: opening at break sigma_c / kn_bar [m]", Un_c, opening, 1e-4);
  EXPECT_NEAR(opening, Un_c, 1e-4 * Un_c);
  // Energy is quadratic in Fbn: twice the force's 4e-5, rounded up.
  report("tension: released energy Fbn^2 / (2 kn_bar A) [J]", E_c, b.energy, 1e-4);
  EXPECT_NEAR(b.energy, E_c, 1e-4 * E_c);
  EXPECT_DOUBLE_EQ(sim.ledger.bond_released, b.energy);
  EXPECT_NEAR(b.time, double(b.step) * dt, 1e-9 * b.time);  // dt accumulated n times
  // The bond centre is taken at x(n); the positions read here are x(n + 1), V dt further.
  EXPECT_NEAR(b.position.x(), 0.5 * (sim.scene.x[0].x() + sim.scene.x[1].x()), V * dt);

  // Ledger (MODEL section 7), restarted after step 0 so the prescribed ball's constant kinetic energy
  // cancels. Up to step n-1 the trapezoidal work of the holding agent equals the bond energy
  // exactly (linear spring); the break step books 1/2 (Fbn(n-1) + 0) V dt of work and the bond
  // releases its energy at the middle of that step, so the balance closes to rounding.
  const double scale = E_c;
  refresh_stored_energy(sim);
  report("tension: energy residual (0 expected) / E_c", 1.0, 1.0 + sim.ledger.residual() / scale, 1e-9);
  // Rounding of sums of 25000 terms that reach 2.5e-4 J: ~1e-15 J.
  EXPECT_NEAR(sim.ledger.residual(), 0.0, 1e-9 * scale);

  // After the break the balls are apart (no contact) and nothing acts between them.
  double f_max = 0.0;
  for (std::int64_t n = b.step + 1; n < total; ++n) {
    step(sim);
    f_max = std::max({f_max, sim.scene.f[0].norm(), sim.scene.f[1].norm(),
                      sim.scene.t[0].norm(), sim.scene.t[1].norm()});
  }
  EXPECT_EQ(f_max, 0.0);
  EXPECT_FALSE(bs.intact);
  EXPECT_EQ(sim.breaks.size(), 1u);
}

// Case 3: ball 1 slides across the bond (along y) at V = 0.1 m/s without rotating. dTheta = 0,
// so no moment arises. The contact point of j moves with V; the part of V in the bond plane
// is V cos(phi), tan(phi) = y / (2r), so the shear displacement after a transverse travel y is
// s = int cos(phi) dy = 2r asinh(y / 2r), and the normal component opens the bond by
// int sin(phi) dy = sqrt(4r^2 + y^2) - 2r (the geometric opening). Break: |Fbs| / A = ks_bar s
// reaches tau_c at s_c = tau_c / ks_bar = 2.5e-5 m, i.e. y_c = 2r sinh(s_c / 2r), 1.04e-4
// beyond s_c; sigma there is kn_bar (sqrt(4r^2 + y_c^2) - 2r) = 1.25e6 Pa << sigma_c.
TEST(BondCases, PureShear) {
  const double V = 0.1, dt = 1.0e-8;
  Simulation sim = build_simulation(prescribed_pair({0, V, 0}, {0, 0, 0}, {0, 0, 0}));
  const double s_c = kTauC / kKsBar;
  const double y_c = 2.0 * kR * std::sinh(s_c / (2.0 * kR));
  const double sigma_c_exp = kKnBar * (std::sqrt(4.0 * kR * kR + y_c * y_c) - 2.0 * kR);
  run_to_break(sim, 40000);
  ASSERT_EQ(sim.breaks.size(), 1u);
  const BreakRecord& b = sim.breaks[0];
  const BondState& bs = sim.scene.bonds[0].state;
  EXPECT_EQ(b.mode, BreakMode::shear);
  // The bond has taken b.step + 1 increments of V dt of transverse travel (header).
  const double y = double(b.step + 1) * V * dt;
  // One increment V dt is 4e-5 of y_c (the crossing step); the 1.04e-4 curvature term is not.
  report("shear: transverse travel at break 2r sinh(tau_c / (2r ks_bar)) [m]", y_c, y, 4e-5);
  EXPECT_NEAR(y, y_c, 1.01 * V * dt);
  // |Fbs| is within one increment ks_bar A V dt (4e-5) of tau_c A.
  report("shear: |Fbs| at break tau_c A [N]", kTauC * kA, bs.Fbs.norm(), 4e-5);
  EXPECT_NEAR(bs.Fbs.norm(), kTauC * kA, 4e-5 * kTauC * kA);
  // sigma is quadratic in y: twice the travel's 4e-5, plus the normal's one-step lag, < 2e-4.
  const double sigma = bond_sigma_max(bs);
  report("shear: sigma_max at break kn_bar (sqrt(4r^2 + y^2) - 2r) [Pa]", sigma_c_exp, sigma, 2e-4);
  EXPECT_NEAR(sigma, sigma_c_exp, 2e-4 * sigma_c_exp);
  EXPECT_LT(sigma, 0.02 * kSigmaC);
  // No relative rotation: the moments stay exactly zero (zero increments, zero rotated).
  EXPECT_EQ(bs.Mbs.norm(), 0.0);
  EXPECT_EQ(bs.Mbn, 0.0);
  const double E = 0.5 * (sq(kTauC * kA) / (kKsBar * kA) + sq(sigma_c_exp * kA) / (kKnBar * kA));
  report("shear: released energy [J]", E, b.energy, 1e-4);  // quadratic in |Fbs|: 2 x 4e-5
  EXPECT_NEAR(b.energy, E, 1e-4 * E);
}

// Case 4: pure bending. Both balls spin about z in opposite senses, w1 = -w0 = (0, 0, W),
// W = 200 rad/s, and do not translate. Their contact-point velocities w x (xc - x) are both
// -W r y-hat, so the contact point does not slide (Fbs = 0) and n stays put (Fbn = 0); the
// relative rotation grows by 2 W dt = 4e-6 rad per step and |Mbs| = kn_bar I Theta. Break when
// |Mbs| Rb / I = sigma_c, at Theta_c = sigma_c / (kn_bar Rb) = 0.1 rad (25000 increments).
TEST(BondCases, PureBendingCounterRotation) {
  const double W = 200.0, dt = 1.0e-8;
  Simulation sim = build_simulation(prescribed_pair({0, 0, 0}, {0, 0, -W}, {0, 0, W}));
  const double theta_c = kSigmaC / (kKnBar * kRb);
  const double M_c = kSigmaC * kI / kRb;  // N m
  run_to_break(sim, 40000);
  ASSERT_EQ(sim.breaks.size(), 1u);
  const BreakRecord& b = sim.breaks[0];
  const BondState& bs = sim.scene.bonds[0].state;
  EXPECT_EQ(b.mode, BreakMode::tensile);
  const std::int64_t n_expected = std::llround(theta_c / (2.0 * W * dt)) - 1;
  report("bending: break step", double(n_expected), double(b.step), 1.0 / double(n_expected));
  EXPECT_NEAR(double(b.step), double(n_expected), 1.0);  // rounding of the summed increments
  const double theta = double(b.step + 1) * 2.0 * W * dt;
  report("bending: relative rotation at break sigma_c / (kn_bar Rb) [rad]", theta_c, theta, 4e-5);
  EXPECT_NEAR(theta, theta_c, 1.01 * 2.0 * W * dt);  // the crossing step
  report("bending: |Mbs| at break sigma_c I / Rb [N m]", M_c, bs.Mbs.norm(), 4e-5);
  EXPECT_NEAR(bs.Mbs.norm(), M_c, 4e-5 * M_c);  // one increment kn_bar I 2 W dt
  EXPECT_NEAR(bs.Mbs.z(), -bs.Mbs.norm(), 1e-12 * M_c);  // it resists +z rotation of j
  // Nothing slides or opens: the two contact-point velocities cancel up to rounding of w x r.
  EXPECT_LT(bs.Fbs.norm(), 1e-12 * kTauC * kA);
  EXPECT_LT(std::abs(bs.Fbn), 1e-12 * kSigmaC * kA);
  const double E = M_c * M_c / (2.0 * kKnBar * kI);
  report("bending: released energy |Mbs|^2 / (2 kn_bar I) [J]", E, b.energy, 1e-4);
  EXPECT_NEAR(b.energy, E, 1e-4 * E);  // quadratic: 2 x 4e-5
}

// Case 4b: only ball 1 spins about its own centre, w1 = (0, 0, W), W = 200 rad/s. Its contact
// point now slides: w1 x (xc - x1) = -W r y-hat, so |Fbs| = ks_bar A r Theta next to
// |Mbs| = kn_bar I Theta, i.e. tau = ks_bar r Theta and sigma = kn_bar Rb Theta. With r = 2 Rb
// and ks_bar = kn_bar shear wins: break in shear at Theta_s = tau_c / (ks_bar r) = 0.05 rad,
// with sigma = kn_bar Rb Theta_s = 5e7 Pa. The arms w x (xc - x) of MODEL (13) decide the mode.
TEST(BondCases, OwnCentreSpinBreaksInShear) {
  const double W = 200.0, dt = 1.0e-8;
  Simulation sim = build_simulation(prescribed_pair({0, 0, 0}, {0, 0, 0}, {0, 0, W}));
  const double theta_s = kTauC / (kKsBar * kR);
  run_to_break(sim, 40000);
  ASSERT_EQ(sim.breaks.size(), 1u);
  const BreakRecord& b = sim.breaks[0];
  const BondState& bs = sim.scene.bonds[0].state;
  EXPECT_EQ(b.mode, BreakMode::shear);
  const double theta = double(b.step + 1) * W * dt;
  report("spin of j: rotation at shear break tau_c / (ks_bar r) [rad]", theta_s, theta, 4e-5);
  EXPECT_NEAR(theta, theta_s, 1.01 * W * dt);  // the crossing step
  const double sigma_exp = kKnBar * kRb * theta_s;
  report("spin of j: sigma_max at break kn_bar Rb Theta_s [Pa]", sigma_exp, bond_sigma_max(bs), 4e-5);
  EXPECT_NEAR(bond_sigma_max(bs), sigma_exp, 4e-5 * sigma_exp);  // one increment
  EXPECT_LT(bond_sigma_max(bs), kSigmaC);
  report("spin of j: |Fbs| at break tau_c A [N]", kTauC * kA, bs.Fbs.norm(), 4e-5);
  EXPECT_NEAR(bs.Fbs.norm(), kTauC * kA, 4e-5 * kTauC * kA);  // one increment
}

// Case 5: pure twist. Ball 1 spins about the bond axis, w1 = (2W, 0, 0), W = 200 rad/s; its
// contact point lies on the axis, so nothing slides. |Mbn| = ks_bar J Theta and the bond
// breaks in shear when |Mbn| Rb / J = tau_c, at Theta_t = tau_c / (ks_bar Rb) = 0.1 rad.
TEST(BondCases, PureTwist) {
  const double W = 200.0, dt = 1.0e-8;
  Simulation sim = build_simulation(prescribed_pair({0, 0, 0}, {0, 0, 0}, {2.0 * W, 0, 0}));
  const double theta_t = kTauC / (kKsBar * kRb);
  const double M_t = kTauC * kJ / kRb;  // N m
  run_to_break(sim, 40000);
  ASSERT_EQ(sim.breaks.size(), 1u);
  const BreakRecord& b = sim.breaks[0];
  const BondState& bs = sim.scene.bonds[0].state;
  EXPECT_EQ(b.mode, BreakMode::shear);
  const double theta = double(b.step + 1) * 2.0 * W * dt;
  report("twist: rotation at break tau_c / (ks_bar Rb) [rad]", theta_t, theta, 4e-5);
  EXPECT_NEAR(theta, theta_t, 1.01 * 2.0 * W * dt);  // the crossing step
  report("twist: |Mbn| at break tau_c J / Rb [N m]", M_t, std::abs(bs.Mbn), 4e-5);
  EXPECT_NEAR(std::abs(bs.Mbn), M_t, 4e-5 * M_t);  // one increment
  EXPECT_LT(bs.Mbn, 0.0);  // it resists the +x twist of j
  EXPECT_EQ(bs.Fbs.norm(), 0.0);  // w x r with w parallel to r is exactly zero
  EXPECT_EQ(bs.Mbs.norm(), 0.0);
  const double E = M_t * M_t / (2.0 * kKsBar * kJ);
  report("twist: released energy Mbn^2 / (2 ks_bar J) [J]", E, b.energy, 1e-4);
  EXPECT_NEAR(b.energy, E, 1e-4 * E);  // quadratic: 2 x 4e-5
}

// Case 2: a bonded chain as a cantilever. N balls of radius r along x at pitch p = 2r + g0
// (g0 = 1e-6 r: a gap, so that no linear contact ever acts and the bonds alone carry the load;
// MODEL (23) lets a bond act across a gap), unbreakable bonds (lambda 0.5), ball 0 fixed, a tip
// load P along y on ball N-1, local damping 0.7 to reach the static state, no gravity.
// Exact discrete answer (rigid balls, small rotations): with M = N-1 bonds and the arm
// a = p/2 from each centre to the contact point, bond k (between balls k and k+1, at
// x_c = (2k+1) a) carries the shear P and the bending moment P (x_tip - x_c) = P a (2m-1),
// m = M-k. Its rotation jump is P a (2m-1) / (kn_bar I) and its contact-point slip
// P / (ks_bar A); each jump turns everything beyond it, so
//   delta = sum_m P a (2m-1) * a (2m-1) / (kn_bar I) + M P / (ks_bar A)
//         = P a^2 (4 M^3 - M) / (3 kn_bar I) + M P / (ks_bar A),
//   theta_tip = sum_m P a (2m-1) / (kn_bar I) = P a M^2 / (kn_bar I).
// Continuum (Euler-Bernoulli, Potyondy & Cundall's E = kn_bar (RA + RB) = 2 r kn_bar, L = M p):
// delta_EB = P L^3 / (3 E I); the discrete bending part is delta_EB (1 - 1/(4 M^2)) (the
// midpoint rule of int M(x) x dx), so the two meet as 1/M^2. theta_tip = P L^2 / (2 E I) holds
// exactly (for g0 = 0).
namespace {

struct CantileverResult {
  double delta, theta;   // m, rad: tip deflection and rotation
  double root_moment;    // N m, |Mbs| of the bond at the fixed ball
  double unbalanced;     // largest |F| / P or |T| / (P a) over the free balls at the end
  std::int64_t steps;
  int contacts;          // linear contacts ever active (must stay 0)
};

CantileverResult run_cantilever(int N, double P, double g0) {
  SceneSpec s;
  s.path = "<cantilever>";
  s.run.local_damping = 0.7;  // PFC's default; it vanishes with the unbalanced force
  s.materials.push_back(glass(0.5));
  s.bond_materials.push_back(paper_bond(false));
  const double p = 2.0 * kR + g0, a = 0.5 * p;
  for (int k = 0; k < N; ++k) {
    s.balls.push_back(ball({k * p, 0, 0}, kR));
    if (k > 0) s.bonds.push_back({k - 1, k, 0, 0});
  }
  s.balls[0].fixed = Fixity::both;
  s.balls[std::size_t(N - 1)].force = {0, P, 0};
  s.stages.push_back(free_stage(1));
  Simulation sim = build_simulation(s);
  CantileverResult out{0, 0, 0, 0, 0, 0};
  const std::int64_t check_every = 1000, max_steps = 20000000;
  double theta = 0.0;
  for (std::int64_t n = 1; n <= max_steps; ++n) {
    step(sim);
    theta += sim.scene.dt * sim.scene.w[std::size_t(N - 1)].z();  // spheres keep no orientation
    for (const Pair& q : sim.scene.pairs) out.contacts += q.state.active ? 1 : 0;
    if (n % check_every != 0) continue;
    double worst = 0.0;
    for (std::size_t k = 1; k < sim.scene.size(); ++k) {
      worst = std::max(worst, (sim.scene.f[k] + sim.scene.f_applied[k]).norm() / P);
      worst = std::max(worst, sim.scene.t[k].norm() / (P * a));
    }
    out.unbalanced = worst;
    out.steps = n;
    if (worst < 1e-11) break;  // static to 1e-11 of the load: far below the tolerance below
  }
  out.delta = sim.scene.x[std::size_t(N - 1)].y();
  out.theta = theta;
  out.root_moment = sim.scene.bonds[0].state.Mbs.norm();
  return out;
}

}  // namespace

TEST(BondCases, CantileverTipDeflection) {
  const double P = 1.0e-5;       // N: theta_tip <= 1.5e-4 rad for N = 20, small deflection
  const double g0 = 1.0e-6 * kR;  // m
  const double p = 2.0 * kR + g0, a = 0.5 * p, E = kKnBar * 2.0 * kR;
  for (int N : {5, 10, 20}) {
    const double M = N - 1.0, L = M * p;
    const double bend = P * a * a * (4.0 * M * M * M - M) / (3.0 * kKnBar * kI);
    const double shear = M * P / (kKsBar * kA);
    const double delta_exact = bend + shear;
    const double theta_exact = P * a * M * M / (kKnBar * kI);
    const double delta_EB = P * L * L * L / (3.0 * E * kI);
    const CantileverResult r = run_cantilever(N, P, g0);
    std::printf("VALIDATION | cantilever N=%d: settled after %lld steps, unbalanced %.2g P, "
                "shear part %.3g of delta\n", N, (long long)r.steps, r.unbalanced, shear / delta_exact);
    EXPECT_LT(r.unbalanced, 1e-11);  // the run reached the static state
    EXPECT_EQ(r.contacts, 0);        // the bonds alone carried the load
    char q[160];
    // What the discrete solution leaves out: terms of second order in the rotations, of
    // relative size theta_tip^2 (2e-8 at N = 20; 10 theta^2 allows any O(1) coefficient), and
    // the settling residual, 1e-11 of the load per ball, below 1e-9 of delta for 20 balls.
    const double tol = 10.0 * theta_exact * theta_exact + 1e-9;
    std::snprintf(q, sizeof q, "cantilever N=%d: tip deflection, exact discrete chain [m]", N);
    report(q, delta_exact, r.delta, tol);
    EXPECT_NEAR(r.delta, delta_exact, tol * delta_exact);
    std::snprintf(q, sizeof q, "cantilever N=%d: tip rotation P a M^2 / (kn_bar I) [rad]", N);
    report(q, theta_exact, r.theta, tol);
    EXPECT_NEAR(r.theta, theta_exact, tol * theta_exact);
    // Statics alone: the root bond carries P (x_tip - x_c) = P a (2M - 1).
    std::snprintf(q, sizeof q, "cantilever N=%d: root bending moment P a (2M-1) [N m]", N);
    report(q, P * a * (2.0 * M - 1.0), r.root_moment, tol);
    EXPECT_NEAR(r.root_moment, P * a * (2.0 * M - 1.0), tol * P * a * (2.0 * M - 1.0));
    // Continuum beam theory, reported beside the exact chain: the gap is 1/(4 M^2) minus the
    // shear part, so it must shrink as N grows and stay within 1/(4 M^2) + shear / delta.
    const double gap = (delta_exact - delta_EB) / delta_EB;
    std::printf("VALIDATION | cantilever N=%d: Euler-Bernoulli P L^3/(3EI) %.6g m, exact chain "
                "%.6g m, engine %.6g m, chain vs beam %+.4g, engine vs beam %+.4g\n",
                N, delta_EB, delta_exact, r.delta, gap, (r.delta - delta_EB) / delta_EB);
    EXPECT_LT(std::abs((r.delta - delta_EB) / delta_EB), 1.0 / (4.0 * M * M) + shear / delta_exact);
  }
}
