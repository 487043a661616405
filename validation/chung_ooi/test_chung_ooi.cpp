// Chung and Ooi's benchmark tests at particle impact level ("Benchmark tests for verifying
// discrete element modelling codes at particle impact level", Granular Matter 13, 2011), run with
// the Hertz-Mindlin contact (MODEL section 2b) and its dashpots (section 2c). Each test states
// its reference, the criterion, and prints one VALIDATION row per quantity into the ctest log;
// validation/chung_ooi/README.md has the table and where each reference value comes from.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "chung_ooi_cases.hpp"

using namespace crumble;
using namespace crumble::chung_ooi;

namespace {

void report(const std::string& quantity, double expected, double observed, double tol, bool relative = true) {
  const double err = relative ? std::abs(observed - expected) / std::abs(expected) : std::abs(observed - expected);
  std::printf("VALIDATION | %s | expected %.6g | observed %.6g | %s error %.3g | tolerance %.3g\n", quantity.c_str(),
              expected, observed, relative ? "rel." : "abs.", err, tol);
}

// Tests 1 and 2: the largest overlap (m), force (N) and the contact duration (s) within 0.5%.
void expect_hertz_impact(const std::string& name, double overlap, double force, double duration, const Seen& seen) {
  report(name + ": largest overlap (m)", overlap, seen.overlap, 5e-3);
  report(name + ": largest force (N)", force, seen.force, 5e-3);
  report(name + ": contact duration (s)", duration, seen.duration, 5e-3);
  EXPECT_NEAR(seen.overlap / overlap, 1.0, 5e-3) << name;
  EXPECT_NEAR(seen.force / force, 1.0, 5e-3) << name;
  EXPECT_NEAR(seen.duration / duration, 1.0, 5e-3) << name;
}

// J, the kinetic energy of a solid sphere of mass m (kg) and radius R (m) at speed v and spin w.
double sphere_energy(double m, double R, double v, double w) { return 0.5 * m * v * v + 0.5 * 0.4 * m * R * R * w * w; }

// The books of a finished impact close (MODEL (56)): friction, the dashpots (the shear one
// included, MODEL (62)-(63)) and the released shear spring account for what the spheres lost.
// The residual is O(dt^2) over 2000 steps a contact, measured up to 7e-8 of the energy the
// spheres brought (test 6); 1e-6 fails the first-order error of MODEL (60) without its last
// term, 1.1e-5 to 2.3e-5 in tests 4 and 6.
void expect_books_close(Seen& seen, double E0, const std::string& name) {
  refresh_stored_energy(seen.sim);
  const EnergyLedger& E = seen.sim.ledger;
  std::printf("%s: friction %.4g J, viscous %.4g J, released %.4g J, residual %.3g of %.4g J\n", name.c_str(),
              E.friction, E.viscous, E.contact_released, E.residual(), E0);
  EXPECT_LT(std::abs(E.residual()), 1e-6 * E0) << name;
}

}  // namespace

// Test 1: two identical spheres, R = 10 mm, meet head-on at 10 m/s each, elastic (no dashpot).
// Reference: Hertz's closed form, which the paper's Table 3 lists (glass 274.1 um, 10697 N,
// 40.3 us; limestone 368.3 um, 7108 N, 54.2 us). Criterion, set before the run: within 0.5%
// (the four printed digits, and a contact time resolved in 2000 steps: one step is 0.05%).
TEST(ChungOoi, Test1ElasticNormalImpactOfTwoSpheres) {
  struct Case { Material m; double overlap, force, duration; };
  for (const Case& c : {Case{kGlass, 274.1e-6, 10697.0, 40.3e-6}, Case{kLimestone, 368.3e-6, 7108.0, 54.2e-6}}) {
    const double R = 0.010, v = 10.0;
    const double E_star = c.m.E / (2.0 * (1.0 - c.m.nu * c.m.nu));
    const double m = sphere_mass(c.m, R);
    const HertzImpact h = hertz_impact(E_star, R / 2.0, m / 2.0, 2.0 * v);
    const SceneSpec spec = impact_scene(material(c.m, 0.35), {ball({0, 0, 0}, R, {v, 0, 0}), ball({2 * R, 0, 0}, R, {-v, 0, 0})},
                                        h.duration / 2000.0);
    const Seen seen = run_impact(build_simulation(spec), false, 10000);
    const std::string name = std::string("test 1, ") + c.m.name;
    expect_hertz_impact(name, c.overlap, c.force, c.duration, seen);
    // Elastic: the balls leave with their speed (the ledger's residual is what is left of it).
    EXPECT_NEAR(seen.sim.scene.v[1].x() / v, 1.0, 1e-6) << name << ": rebound speed (no dashpot, no slip: only the "
                                                          "O(dt^2) error of the nonlinear spring's trapezoid)";
  }
}

// Test 2: a sphere, R = 0.1 m, hits a rigid plane at 0.2 m/s, elastic. Reference: the paper's
// Table 3 for the Al alloy (49.7 um, 11370 N, 731.6 us) and the Mg alloy force (7233 N, the
// value digitised by the Kratos DEM benchmarks); Hertz's closed form for the Mg alloy's overlap
// and duration. Criterion: within 0.5%, as test 1.
TEST(ChungOoi, Test2ElasticNormalImpactOnARigidPlane) {
  struct Case { Material m; double overlap, force, duration; };
  const double R = 0.1, v = 0.2;
  const double m_mg = sphere_mass(kMgAlloy, R);
  const HertzImpact mg = hertz_impact(kMgAlloy.E / (1.0 - kMgAlloy.nu * kMgAlloy.nu), R, m_mg, v);
  for (const Case& c : {Case{kAlAlloy2, 49.7e-6, 11370.0, 731.6e-6}, Case{kMgAlloy, mg.overlap, 7233.0, mg.duration}}) {
    SceneSpec spec = impact_scene(material(c.m, 0.0), {ball({0, 0, R}, R, {0, 0, -v})}, c.duration / 2000.0);
    spec.walls = {rigid_floor(0.0, std::nullopt)};
    const Seen seen = run_impact(build_simulation(spec), true, 10000);
    const std::string name = std::string("test 2, ") + c.m.name;
    expect_hertz_impact(name, c.overlap, c.force, c.duration, seen);
  }
}

// Test 3: a sphere, R = 2.5 mm, hits a rigid plane at 3.9 m/s with an input coefficient of
// restitution e. Reference: the rebound speed ratio equals e. The Hertz-Mindlin dashpot of
// Tsuji et al. (MODEL (62)) is the commonly used approximation of that; criterion: |e_out - e|
// <= 2e-3 for e from 0.2 to 1, the dashpot allowed to pull (as in the relation's derivation).
// (Set at 0.03 before the first run, which showed 1e-4; 2e-3 keeps room for the relation's own
// approximation and still fails a dashpot without Tsuji's sqrt(5/6), off by 0.03.)
TEST(ChungOoi, Test3NormalImpactWithARestitutionCoefficient) {
  for (const Material& m : {kAlOxide, kCastIron})
    for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
      const double R = 0.0025, v = 3.9;
      const double mass = sphere_mass(m, R);
      const HertzImpact h = hertz_impact(m.E / (1.0 - m.nu * m.nu), R, mass, v);
      SceneSpec spec = impact_scene(material(m, 0.0, e), {ball({0, 0, R}, R, {0, 0, -v})}, h.duration / 2000.0);
      spec.walls = {rigid_floor(0.0, std::nullopt)};
      Seen seen = run_impact(build_simulation(spec), true, 20000);
      const double e_out = seen.sim.scene.v[0].z() / v;
      // The ledger closes: the dashpots' work (MODEL (63)) is what the rebound lost, the
      // residual below 1e-5 of the impact energy (the trapezoid of a nonlinear spring and
      // dashpot over 2000 steps: O(dt^2) per contact).
      refresh_stored_energy(seen.sim);
      const double E0 = 0.5 * mass * v * v;
      EXPECT_NEAR(seen.sim.ledger.viscous, E0 * (1.0 - e_out * e_out), 1e-5 * E0) << m.name << " e = " << e;
      EXPECT_LT(std::abs(seen.sim.ledger.residual()), 1e-5 * E0) << m.name << " e = " << e;
      report(std::string("test 3, ") + m.name + ": rebound ratio at e = " + std::to_string(e).substr(0, 3), e, e_out,
             2e-3, false);
      EXPECT_NEAR(e_out, e, 2e-3) << m.name << " e = " << e;
    }
}

// Test 4: a sphere, R = 2.5 mm, hits a rigid plane at 3.9 m/s, incident angle theta from the
// normal, mu = 0.092, e = 0.98, the dashpot without tension (as test 6). Reference: in gross sliding (tan theta > 3.5 mu (1 + e)) the
// impulse of Coulomb friction gives the tangential ratio e_t = 1 - mu (1 + e) / tan theta and
// the spin w' = 5/2 mu (1 + e) v_n / R, with e the normal ratio the run itself shows (the
// paper's curves follow these above 35 degrees). Criterion, set before the run: within 1% at
// 45 to 85 degrees (the Mindlin spring's short stick at the start of each contact is what
// the impulse picture leaves out).
TEST(ChungOoi, Test4ObliqueImpactInGrossSliding) {
  for (const Material& m : {kAlOxide, kAlAlloy})
    for (double deg : {45.0, 55.0, 65.0, 75.0, 85.0}) {
      const double R = 0.0025, v = 3.9, mu = 0.092, theta = deg * std::numbers::pi / 180.0;
      const double vt = v * std::sin(theta), vn = v * std::cos(theta);
      const double mass = sphere_mass(m, R);
      const HertzImpact h = hertz_impact(m.E / (1.0 - m.nu * m.nu), R, mass, vn);
      SceneSpec spec = impact_scene(material(m, mu, 0.98, true), {ball({0, 0, R}, R, {vt, 0, -vn})}, h.duration / 2000.0);
      spec.walls = {rigid_floor(mu, std::nullopt)};
      Seen seen = run_impact(build_simulation(spec), true, 20000);
      const Vec3& v1 = seen.sim.scene.v[0];
      const Vec3& w1 = seen.sim.scene.w[0];
      const double e = v1.z() / vn;
      const double et_expected = 1.0 - mu * (1.0 + e) / std::tan(theta);
      const double w_expected = 2.5 * mu * (1.0 + e) * vn / R;
      const std::string name = std::string("test 4, ") + m.name + " at " + std::to_string(int(deg)) + " deg";
      expect_books_close(seen, sphere_energy(mass, R, v, 0.0), name);
      report(name + ": tangential ratio v_t'/v_t", et_expected, v1.x() / vt, 1e-2);
      report(name + ": spin (rad/s)", w_expected, w1.y(), 1e-2);
      EXPECT_NEAR(v1.x() / vt / et_expected, 1.0, 1e-2) << name;
      EXPECT_NEAR(w1.y() / w_expected, 1.0, 1e-2) << name;
    }
}

// Test 5: a sphere, R = 10 um, hits a rigid plane at v_n = 5 m/s with the tangential velocity
// v_t = x mu v_n, mu = 0.3, elastic; steel and polyethylene. Reference: gross sliding throughout,
// which holds for sure while the contact point still moves forward as the bodies part,
// x > 3.5 (1 + e) = 7. Then the friction impulse is mu times the normal impulse P_n = m (1 + e) v_n:
//   v_t' = v_t - mu (1 + e) v_n,
// and the spin's impulse is the friction force times the arm from the centre to the contact point,
// R - Un/2; over Hertz's elastic impact int Un Fn dt = c Un_max P_n, c = B(7/5, 1/2)/2 = 0.8176
// (y'' = -5/4 y^{3/2}: int y^{5/2} ds / int y^{3/2} ds), so
//   R w' = -5/2 mu (1 + e) v_n k,  k = 1 - c Un_max / (2R)
// (the rigid body's -5/2 mu (1 + e) v_n less 0.26% for steel and 1.09% for polyethylene, whose
// overlap reaches 2.7% of R; this arm is test 4's 0.16%). In the paper's normalisation
// (V_s' = v_t' + R w', the contact point's velocity):
//   spin = R w' / (mu V_n) = -5/2 (1 + e) k,   recoil = V_s' / (mu V_n') = (x - (1 + e)(1 + 5/2 k)) / e,
// e the run's normal ratio (1 up to the trapezoid's O(dt^2): no dashpot). Criterion, set before the
// run: both impulses within 1e-3, i.e. the spin within 1e-3 relative and the recoil within
// 3.5 (1 + e)/e x 1e-3 = 7e-3 absolute, at x = 8, 10, 13, 16, 20. The contact slides from its first
// step (the spring's trial force outgrows mu Fn when 2 (1 - nu)/(2 - nu) x > 1), so the normal and
// the friction impulse are sums over the same steps, and only the arm's quadrature and the O(dt^2)
// of 2000 steps are left to differ.
TEST(ChungOoi, Test5ObliqueImpactAtConstantNormalVelocityInGrossSliding) {
  const double c = std::tgamma(1.4) * std::tgamma(0.5) / std::tgamma(1.9) / 2.0;
  for (const Material& m : {kSteel, kPolyethylene})
    for (double x : {8.0, 10.0, 13.0, 16.0, 20.0}) {
      const Test5 r = run_test5(m, x);
      const double k = 1.0 - c * r.overlap / (2.0 * 1e-5);
      const double spin_expected = -2.5 * (1.0 + r.e) * k;
      const double recoil_expected = (x - (1.0 + r.e) * (1.0 + 2.5 * k)) / r.e;
      const double recoil_tol = 3.5 * (1.0 + r.e) / r.e * 1e-3;
      const std::string name = std::string("test 5, ") + m.name + " at V_t/(mu V_n) = " + std::to_string(int(x));
      report(name + ": spin R w'/(mu V_n)", spin_expected, r.spin, 1e-3);
      report(name + ": recoil V_s'/(mu V_n')", recoil_expected, r.recoil, recoil_tol, false);
      EXPECT_NEAR(r.spin / spin_expected, 1.0, 1e-3) << name;
      EXPECT_NEAR(r.recoil, recoil_expected, recoil_tol) << name;
    }
}

// Test 7: two identical spheres, R = 0.1 m, meet head-on at 0.2 m/s each, spinning at +w and -w
// about the same axis, so that their surfaces at the contact move together: mu = 0.4, e = 0.5.
// Reference (by symmetry): no tangential velocity after the impact, and the spins unchanged.
// Criterion: both to 1e-12 of the initial surface speed (there is no relative slip at all, so
// only rounding may show).
TEST(ChungOoi, Test7TwoSpinningSpheresWithoutRelativeSlip) {
  for (double w : {0.175, 2.0, 22.9}) {
    const double R = 0.1, v = 0.2;
    const double mass = sphere_mass(kAlAlloy, R);
    const HertzImpact h = hertz_impact(kAlAlloy.E / (2.0 * (1.0 - kAlAlloy.nu * kAlAlloy.nu)), R / 2, mass / 2, 2 * v);
    const SceneSpec spec = impact_scene(material(kAlAlloy, 0.4, 0.5),
                                        {ball({0, 0, 0}, R, {v, 0, 0}, {0, 0, w}), ball({2 * R, 0, 0}, R, {-v, 0, 0}, {0, 0, -w})},
                                        h.duration / 2000.0);
    Seen seen = run_impact(build_simulation(spec), false, 20000);
    const Scene& s = seen.sim.scene;
    const std::string name = "test 7 at w = " + std::to_string(w);
    expect_books_close(seen, 2.0 * sphere_energy(sphere_mass(kAlAlloy, R), R, v, w), name);
    report(name + ": tangential velocity (m/s)", 0.0, s.v[0].y(), 1e-12 * w * R, false);
    report(name + ": spin (rad/s)", w, s.w[0].z(), 1e-12);
    EXPECT_NEAR(s.v[0].y(), 0.0, 1e-12 * w * R) << name;
    EXPECT_NEAR(s.v[1].y(), 0.0, 1e-12 * w * R) << name;
    EXPECT_NEAR(s.w[0].z() / w, 1.0, 1e-12) << name;
    EXPECT_NEAR(s.w[1].z() / -w, 1.0, 1e-12) << name;
    EXPECT_LT(s.v[1].x(), 0.9 * v) << name << ": the dashpot took energy (e = 0.5)";
  }
}

// Test 6: a sphere, R = 0.1 m, Al alloy, hits a rigid plane at v_n = 0.2 m/s without tangential
// velocity, spinning at w so that its surface moves at V_s = R w = v_n tan(theta); mu = 0.4,
// e = 0.5, the dashpot without tension (as the DEM codes of the paper: the impulse picture
// takes Coulomb's limit on the net normal impulse). Reference: in gross sliding (x = 3.5 mu (1 + e) v_n / V_s < 1) the contact point's
// tangential ratio is beta = -V_s'/V_s = x - 1 (e: the run's normal ratio), as the paper's
// curves for both materials above tan(theta) = 2.1. Criterion: beta within 2e-3 at 70 to 85
// degrees, as test 8: the arm R - Un/2 moves beta by less than 5e-4 (Un/R < 2e-3) and 2e-3 leaves
// room for the O(dt^2) of 2000 steps per contact (first set at 0.01 before any run; measured
// within 9e-5).
TEST(ChungOoi, Test6SpinningSphereOnARigidPlaneInGrossSliding) {
  for (double deg : {70.0, 75.0, 80.0, 85.0}) {
    const double R = 0.1, vn = 0.2, mu = 0.4, tan_theta = std::tan(deg * std::numbers::pi / 180.0);
    const double w = vn * tan_theta / R;
    const double mass = sphere_mass(kAlAlloy, R);
    const HertzImpact h = hertz_impact(kAlAlloy.E / (1.0 - kAlAlloy.nu * kAlAlloy.nu), R, mass, vn);
    SceneSpec spec = impact_scene(material(kAlAlloy, mu, 0.5, true), {ball({0, 0, R}, R, {0, 0, -vn}, {0, w, 0})},
                                  h.duration / 2000.0);
    spec.walls = {rigid_floor(mu, std::nullopt)};
    Seen seen = run_impact(build_simulation(spec), true, 20000);
    const Vec3& v1 = seen.sim.scene.v[0];
    const Vec3& w1 = seen.sim.scene.w[0];
    const double e = v1.z() / vn;
    const double Vs = -R * w, Vs_after = v1.x() - R * w1.y();  // contact point, x (arm -R z)
    const double beta_expected = 3.5 * mu * (1.0 + e) * vn / (R * w) - 1.0;
    const std::string name = "test 6 at " + std::to_string(int(deg)) + " deg";
    expect_books_close(seen, sphere_energy(mass, R, vn, w), name);
    report(name + ": beta = -V_s'/V_s", beta_expected, -Vs_after / Vs, 2e-3, false);
    EXPECT_NEAR(-Vs_after / Vs, beta_expected, 2e-3) << name;
  }
}

// Test 8: sphere 1, R = 0.1 m, moves at v_n = 0.2 m/s onto sphere 2, R = 0.5 m, 1000 times as dense
// and at rest, spinning so that its surface at the contact moves at V_s = R w = v_n tan(theta);
// mu = 0.4, e = 0.5 without tension (as test 6); Al alloy and nylon; case A: sphere 2 also 1000
// times as stiff, case B: of sphere 1's elastic constants. Reference: in gross sliding the
// friction impulse mu P_n (P_n = m* (1 + e) v_n) acts on both spheres, whose contact points it
// moves at 1/m_i + R_i^2/I_i = 3.5/m_i per unit impulse, so their relative tangential velocity
// changes by 3.5 mu P_n / m* = 3.5 mu (1 + e) v_n whatever the masses: beta = -V_s'/V_s = x - 1
// with x = 3.5 mu (1 + e) v_n / V_s (e: the run's normal ratio), as test 6, in both cases.
// Criterion, set before the run: beta within 2e-3 at 70 to 85 degrees (x = 0.18 to 0.76). The
// contact slides from its first step (k_t V_s > mu S_n v_n for the springs, sqrt(k_t/S_n) V_s >
// mu v_n for the dashpots), so the friction impulse is mu times the net normal impulse step by
// step; the arm R - Un/2 moves beta by less than 5e-4 (Un/R < 2e-3) and 2e-3 leaves room for the
// O(dt^2) of 2000 steps.
TEST(ChungOoi, Test8SpinningSphereOnALargerSphereInGrossSliding) {
  for (const Material& m : {kAlAlloy, kNylon})
    for (bool case_a : {true, false})
      for (double deg : {70.0, 75.0, 80.0, 85.0}) {
        const Test8 r = run_test8(m, case_a, deg);
        const std::string name = std::string("test 8, ") + m.name + (case_a ? ", case A" : ", case B") + " at " +
                                 std::to_string(int(deg)) + " deg";
        report(name + ": beta = -V_s'/V_s", r.x - 1.0, r.beta, 2e-3, false);
        EXPECT_NEAR(r.beta, r.x - 1.0, 2e-3) << name;
      }
}
