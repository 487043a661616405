// The paper's protocol on a small specimen (MODEL sections 4, 5, 7): servo walls, the isotropic and
// triaxial stages, the energy ledger with every term non-zero, unbreakable bonds, and stage
// friction. One isotropic state is prepared once and shared by the shearing tests.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/scene_build.hpp"
#include "protocol/stages.hpp"
#include "protocol/wall_servo.hpp"
#include "support/ledger_rows.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;

namespace {

// 12 agglomerates at the paper's number density (edge 30 mm x (12/562)^(1/3) = 8.33 mm), the
// paper's materials, compressed to 1 MPa so that bonds break early in shearing.
SceneSpec small_specimen(bool breakable) {
  SceneSpec s = test::small_specimen_spec(12, 8.33e-3, breakable, 3);
  StageSpec iso = test::isotropic_prep_stage(1.0e6);
  s.stages.push_back(iso);
  s.output.history_every = 200;
  return s;
}

StageSpec shear_stage(double mu, double strain) {
  StageSpec st;
  st.name = "shear";
  st.kind = StageKind::triaxial;
  st.confining_stress = 1.0e6;
  st.friction = mu;
  st.axial_strain = strain;
  return st;
}

// The isotropic state, prepared once per specimen kind.
const Simulation& isotropic_state(bool breakable) {
  static Simulation prepared[2];
  static bool done[2] = {false, false};
  if (!done[breakable]) {
    const SceneSpec spec = small_specimen(breakable);
    prepared[breakable] = build_simulation(spec);
    run_stages(prepared[breakable], spec, {});
    done[breakable] = true;
  }
  return prepared[breakable];
}

struct ShearRun {
  Simulation sim;
  std::vector<Row> rows;
  std::vector<StageResult> result;
};

ShearRun shear(bool breakable, double mu, double strain, double dt_safety = 0.8) {
  ShearRun run{isotropic_state(breakable), {}, {}};
  SceneSpec spec = small_specimen(breakable);
  spec.run.dt_safety = dt_safety;
  spec.stages = {shear_stage(mu, strain)};
  RunHooks hooks;
  hooks.row = [&](const Simulation&, const Row& r) { run.rows.push_back(r); };
  run.result = run_stages(run.sim, spec, hooks);
  refresh_stored_energy(run.sim);
  return run;
}

}  // namespace

TEST(WallServo, SpeedLawAndCap) {
  const ServoParams p{4e5, 0.5, 0.1};
  // G = alpha A / (Kn Nc dt): one step moves the wall so that Nc springs change the wall force
  // by alpha times the error.
  const double A = 1e-4, Kn = 2e6, dt = 1e-7;
  const int Nc = 10;
  const double v = servo_speed(p, 3.99e5, A, Kn, Nc, dt);  // 1 kPa short: 0.025 m/s
  EXPECT_NEAR(v * dt * Kn * Nc, 0.5 * 1e3 * A, 1e-15);  // a few roundings of 0.05 N
  EXPECT_EQ(servo_speed(p, 0.0, A, Kn, Nc, dt), 0.1);    // capped
  EXPECT_EQ(servo_speed(p, 1e9, A, Kn, Nc, dt), -0.1);
  EXPECT_EQ(servo_speed(p, 0.0, A, Kn, 0, dt), 0.1);       // no contact: at the cap
}

// Step response: from the generated specimen the six walls reach 1 MPa within the stage's
// tolerance, and no wall ever moves faster than the cap.
TEST(Protocol, IsotropicServoConvergesWithinCap) {
  const SceneSpec spec = small_specimen(true);
  Simulation sim = build_simulation(spec);
  double fastest = 0.0;
  RunHooks hooks;
  SceneSpec every_step = spec;
  every_step.output.history_every = 1;
  hooks.row = [&](const Simulation& s, const Row&) {
    for (const Wall& W : s.scene.walls) fastest = std::max(fastest, W.velocity_prev.norm());
  };
  const std::vector<StageResult> r = run_stages(sim, every_step, hooks);
  const BoxStress b = box_stress(sim.scene, sim.scene.dt);
  for (double sw : b.sigma_wall) EXPECT_NEAR(sw, 1e6, 0.005 * 1e6);  // the stage's tolerance
  EXPECT_LE(fastest, spec.stages[0].servo_max_speed);
  EXPECT_LE(unbalanced_force_ratio(sim.scene), spec.stages[0].unbalanced_ratio);
  std::printf("isotropic: %lld steps, fastest wall %.4g m/s (cap %.3g)\n", (long long)r[0].steps,
              fastest, spec.stages[0].servo_max_speed);
}

// Every term of the ledger is exercised (bonds break, contacts slip and separate, walls work,
// damping dissipates) and the balance closes to 1e-3 of the boundary work at every row. On halving dt
// twice the residual falls at second order: with the increments of bonds and contacts
// resolved on the mid-step frame (tests/property/test_ledger_order.cpp isolates each mechanism);
// resolved on the end-of-step frame it fell at first order (ratios 1.62, 1.99).
TEST(Protocol, EnergyLedgerClosesWhileCrushing) {
  double residual[3];
  for (int level = 0; level < 3; ++level) {
    const ShearRun run = shear(true, 0.8, 0.03, 0.8 / double(1 << level));
    const EnergyLedger& E = run.sim.ledger;
    std::printf("crushing, dt_safety %.2f: E_boundary %.4e J, friction %.3e, damping %.3e, "
                "bond released %.3e, contact released %.3e, residual %.3e (%.2e of E_boundary), %lld breaks\n",
                0.8 / double(1 << level), E.boundary, E.friction, E.damping, E.bond_released,
                E.contact_released, E.residual(), E.residual() / E.boundary,
                (long long)run.result[0].bonds_broken);
    EXPECT_GT(E.friction, 0.0);
    EXPECT_GT(E.damping, 0.0);
    EXPECT_GT(E.bond_released, 0.0);
    EXPECT_GT(E.contact_released, 0.0);
    EXPECT_GT(E.boundary, 0.0);
    // The floor: |residual| under 1e-3 of the boundary work at every row: about five times the
    // largest row measured (1.6e-4 to 1.8e-4 at the two coarser steps, in the first rows, where
    // contact onset and the first breaks weigh most against a still small E_boundary); 1e-12 J
    // covers rows where both are ~0.
    for (const Row& row : run.rows) EXPECT_LE(std::abs(row.E.residual()), 1e-3 * std::abs(row.E.boundary) + 1e-12);
    std::printf("largest |residual| / |E_boundary| of a row %.3g\n", test::largest_residual_ratio(run.rows));
    residual[level] = std::abs(E.residual());
  }
  const double order[2] = {std::log2(residual[0] / residual[1]), std::log2(residual[1] / residual[2])};
  std::printf("residual ratios on halving dt: %.2f, %.2f (4 = second order), orders %.2f, %.2f\n",
              residual[0] / residual[1], residual[1] / residual[2], order[0], order[1]);
  // Second order, not first: a crushing run is chaotic (trajectories, breaks and contact
  // events differ between the three runs), so each order scatters about 2; 1.7 still fails the
  // first-order residual (orders 0.7 and 1.0 before the mid-step frame).
  EXPECT_GT(order[0], 1.7);
  EXPECT_GT(order[1], 1.7);
}

// MODEL section 5: during shearing sigma_3 (the mean of the four lateral walls) stays at the
// confining stress. The servo is proportional, so the lateral walls lag the specimen's dilation
// by v Kn Nc dt / (alpha A) (0.1-0.2% at 0.03 m/s), more where the needed speed nears the cap.
TEST(Protocol, LateralStressFollowsTheConfiningStress) {
  const ShearRun run = shear(true, 0.4, 0.03);
  double mean = 0.0, worst = 0.0;
  for (const Row& r : run.rows) {
    const double dev = std::abs(r.sigma_3 - 1e6) / 1e6;
    mean += dev / double(run.rows.size());
    worst = std::max(worst, dev);
  }
  std::printf("sigma_3 during shearing (mu 0.4, to 3%%): mean |sigma_3 - target| / target %.3g%%, "
              "worst row %.3g%% (%zu rows)\n", 100.0 * mean, 100.0 * worst, run.rows.size());
  EXPECT_LT(mean, 0.01);   // 1%, on the mean over the rows (measured 0.05%)
  EXPECT_LT(worst, 0.01);  // and at every row here (measured 0.42%)
}

// breakable = false: no bond breaks; fragments stay whole, so B_b = 0 and B_r only reflects
// elastic deformation of the agglomerates.
TEST(Protocol, UnbreakableBondsNeverBreak) {
  const ShearRun run = shear(false, 0.8, 0.03);
  for (const Row& r : run.rows) {
    EXPECT_EQ(r.bond_broken_ratio, 0.0);
    EXPECT_EQ(r.fragments, 12);
    // D changes only by elastic strain: bonds at most at sigma_c / kn_bar = 2.5e-5 m of opening
    // (5% of r) and contact overlaps of similar size, against D = 10 r: |B_r| < 1e-2.
    EXPECT_LT(std::abs(r.breakage_index), 1e-2);
  }
  EXPECT_EQ(run.sim.breaks.size(), 0u);
}

// Stage friction reaches the contacts: from the same isotropic state, mu = 0.8 carries a larger
// deviatoric stress at 2% axial strain than mu = 0.2 (more friction, more shear resistance).
TEST(Protocol, StageFrictionChangesStrength) {
  const ShearRun lo = shear(true, 0.2, 0.02), hi = shear(true, 0.8, 0.02);
  auto mean_q = [](const ShearRun& r) {  // mean over the last quarter of the rows: less noise
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 3 * r.rows.size() / 4; k < r.rows.size(); ++k, ++n) sum += r.rows[k].q;
    return sum / double(n);
  };
  std::printf("q near 2%% axial strain: mu 0.2 -> %.4g Pa, mu 0.8 -> %.4g Pa\n", mean_q(lo), mean_q(hi));
  EXPECT_GT(mean_q(hi), mean_q(lo));
}

// An isotropic stage that cannot reach its criteria fails loudly and says how far it got.
TEST(Protocol, IsotropicStageFailsWithProgressReport) {
  SceneSpec spec = small_specimen(true);
  spec.stages[0].max_steps = 500;
  Simulation sim = build_simulation(spec);
  try {
    run_stages(sim, spec, {});
    FAIL() << "the stage should not reach equilibrium in 500 steps";
  } catch (const StageFailure& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("did not reach equilibrium within max_steps = 500"), std::string::npos) << what;
    EXPECT_NE(what.find("unbalanced ratio"), std::string::npos) << what;
    EXPECT_NE(what.find("raise max_steps"), std::string::npos) << what;
  }
}
