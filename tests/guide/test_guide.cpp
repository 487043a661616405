// The answers of docs/GUIDE.md's exercises, checked twice: each answer line of the guide
// ("Answer KEY: VALUE UNIT") against the closed form computed here from the model
// (docs/MODEL.md), and the closed form against a crumble run of the exercise's scene. An edit
// of the guide that gets a number wrong fails here, and so does a change of the code that
// moves a result away from the model.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "engine/scene_build.hpp"
#include "io/scene_toml.hpp"
#include "protocol/stages.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;
using namespace crumble::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
// The guide prints 4 significant digits: half a unit of the 4th digit is at most 5e-4 relative.
constexpr double kPrinted = 5e-4;

// The value after "Answer KEY: " on the one line of docs/GUIDE.md that starts with it.
double guide_answer(const std::string& key) {
  std::ifstream in(CRUMBLE_SOURCE_DIR "/docs/GUIDE.md");
  const std::string tag = "Answer " + key + ": ";
  double value = NAN;
  int found = 0;
  for (std::string line; std::getline(in, line);)
    if (line.rfind(tag, 0) == 0) {
      value = std::stod(line.substr(tag.size()));
      ++found;
    }
  EXPECT_EQ(found, 1) << "lines starting with '" << tag << "' in docs/GUIDE.md";
  return value;
}

double sphere_mass(double rho, double r) { return rho * 4.0 / 3.0 * kPi * r * r * r; }  // kg

// The paper's parallel bond (Table 1) between balls of radius 0.5 mm: lambda 0.5.
constexpr double kKnBar = 4.0e12, kSigmaC = 1.0e8;  // N/m^3, Pa
constexpr double kRball = 5.0e-4;                   // m
constexpr double kRb = 0.5 * kRball;                // m
constexpr double kA = kPi * kRb * kRb;              // m^2

// scenes/bonded_pair_tension.toml run through its stages, every row kept as the last one.
struct PullRun {
  Simulation sim;
  Row last;
};
const PullRun& pull_run() {
  static const PullRun run = [] {
    const SceneSpec spec = read_scene(CRUMBLE_SOURCE_DIR "/scenes/bonded_pair_tension.toml");
    PullRun r{build_simulation(spec), {}};
    RunHooks hooks;
    hooks.row = [&](const Simulation&, const Row& row) { r.last = row; };
    run_stages(r.sim, spec, hooks);
    return r;
  }();
  return run;
}

}  // namespace

// E1: the contact time of the head-on impact with ball kn doubled, counted as the student does,
// from the history rows with dE_strain > 0.
TEST(Guide, E1ContactTimeWhenKnDoubles) {
  const double m_eff = sphere_mass(2600.0, 1e-3) / 2.0;  // kg
  const double Kn = in_series(8e6, 8e6);                 // N/m
  const double t_c = kPi * std::sqrt(m_eff / Kn);        // s
  EXPECT_NEAR(guide_answer("E1"), t_c, kPrinted * t_c);

  const SceneSpec spec = read_scene(CRUMBLE_SOURCE_DIR "/scenes/two_ball_impact.toml",
                                    {"material.glass.kn=8e6", "output.history_every=1"});
  Simulation sim = build_simulation(spec);
  std::int64_t rows_in_contact = 0;
  RunHooks hooks;
  hooks.row = [&](const Simulation&, const Row& row) { rows_in_contact += row.E.strain > 0.0; };
  run_stages(sim, spec, hooks);
  // Contact starts and ends inside a step each: the count is known to 2 steps.
  EXPECT_NEAR(double(rows_in_contact) * sim.scene.dt, t_c, 2.0 * sim.scene.dt);
}

// E2: 25,000 increments of V dt = 1e-9 m bring sigma = kn_bar dUn to sigma_c; the first is
// taken at step 0, so the break is at step 24,999.
TEST(Guide, E2TensileBreakStep) {
  const double V = 0.1, dt = 1e-8;  // m/s, s: the scene's pull speed and time step
  const std::int64_t n = std::llround(kSigmaC / kKnBar / (V * dt)) - 1;
  EXPECT_EQ(guide_answer("E2"), double(n));
  const PullRun& run = pull_run();
  ASSERT_EQ(run.sim.breaks.size(), 1u);
  EXPECT_EQ(run.sim.breaks[0].mode, BreakMode::tensile);
  // 25,000 equal increments summed in floating point may land a hair either side of sigma_c.
  EXPECT_NEAR(double(run.sim.breaks[0].step), double(n), 1.0);
}

// E3: one fragment of D0 = 4 r becomes two of D = 2 r (equal masses): MODEL (46) and (48).
TEST(Guide, E3TwoFragmentBreakageIndices) {
  const double du = 74e-6, D0 = 4.0 * kRball, D = 2.0 * kRball;  // m
  const double linear = (D0 - D) / (D0 - du);
  const double hardin = (std::log10(D0 / du) - std::log10(D / du)) / std::log10(D0 / du);
  EXPECT_NEAR(guide_answer("E3 linear"), linear, kPrinted * linear);
  EXPECT_NEAR(guide_answer("E3 Hardin"), hardin, kPrinted * hardin);
  const Row& last = pull_run().last;
  EXPECT_EQ(last.fragments, 2);
  // The run's D0 is taken after step 0, V dt = 1 nm longer: the indices move by ~3e-7.
  EXPECT_NEAR(last.breakage_index, linear, 1e-6);
  EXPECT_NEAR(last.breakage_index_hardin, hardin, 1e-6);
}

// E4: a bonded pair, ball 0 held, ball 1 free and moving along the bond across a 0.2 mm gap
// (no contact): leapfrog on k = kn_bar A is stable while dt < 2 sqrt(m / k); crumble's dt_crit
// is the smaller of sqrt(m / K_t) and sqrt(I / K_r), MODEL (6)-(7).
TEST(Guide, E4LargestStableStepOfABondedPair) {
  const double m = sphere_mass(2600.0, kRball), I_ball = 0.4 * m * kRball * kRball;
  const double k = kKnBar * kA;                                     // N/m
  const double I_b = kPi * std::pow(kRb, 4) / 4.0, J = 2.0 * I_b;  // m^4
  const double K_r = kKnBar * (J + I_b) + kKnBar * kA * kRball * kRball;  // N m/rad, ks_bar = kn_bar
  const double dt_max = 2.0 * std::sqrt(m / k);
  const double dt_crit = std::min(std::sqrt(m / k), std::sqrt(I_ball / K_r));
  EXPECT_NEAR(guide_answer("E4"), dt_max, kPrinted * dt_max);
  EXPECT_NEAR(guide_answer("E4 dt_crit"), dt_crit, kPrinted * dt_crit);

  auto pair_at = [&](double dt) {
    SceneSpec s;
    s.path = "<guide E4>";
    s.run.dt = dt;
    s.run.local_damping = 0.0;
    s.materials.push_back(glass(0.5));
    s.bond_materials.push_back({"pb", kKnBar, kKnBar, kSigmaC, kSigmaC, 0.5, true});
    s.balls.push_back(ball({0, 0, 0}, kRball));
    s.balls[0].fixed = Fixity::both;
    s.balls.push_back(ball({2.0 * kRball + 2e-4, 0, 0}, kRball, {0.01, 0, 0}));
    s.bonds.push_back({0, 1, 0, 0});
    s.stages.push_back(free_stage(20000));
    return build_simulation(s);
  };
  Simulation below = pair_at(0.98 * dt_max);
  // Built from the same sums of MODEL (6): a few roundings apart.
  EXPECT_NEAR(critical_time_step(below.scene), dt_crit, 1e-12 * dt_crit);
  const double x0 = below.scene.x[1].x();
  double swing = 0.0;  // m, largest distance of ball 1 from its start
  for (int n = 0; n < 20000; ++n) {
    step(below);
    swing = std::max(swing, std::abs(below.scene.x[1].x() - x0));
  }
  // Amplitude v / omega = 1.3e-8 m, amplified near the limit by 1 / sqrt(1 - (omega dt / 2)^2)
  // = 5: bounded far below 1 um. An unstable run would have left by ~1e17 times that.
  EXPECT_LT(swing, 1e-6);
  Simulation above = pair_at(1.02 * dt_max);
  EXPECT_THROW(for (int n = 0; n < 20000; ++n) step(above), Diverged);
}

// E5: the pull's energy balance from the last history row: the holding agent's work is the
// bond's energy at failure, sigma_c^2 A / (2 kn_bar), all of it released at the break.
TEST(Guide, E5PullEnergyBalance) {
  const double E_c = kSigmaC * kSigmaC * kA / (2.0 * kKnBar);  // J
  EXPECT_NEAR(guide_answer("E5"), E_c, kPrinted * E_c);
  const EnergyLedger& E = pull_run().last.E;
  // The break falls within one increment of 25,000 of the strength: 2 / 25,000 in energy.
  EXPECT_NEAR(E.boundary, E_c, 1e-4 * E_c);
  EXPECT_NEAR(E.bond_released, E_c, 1e-4 * E_c);
  EXPECT_EQ(E.bond, 0.0);
  EXPECT_EQ(E.friction + E.damping + E.contact_released, 0.0);
  // Rounding of sums of 25,000 terms that reach 2.5e-4 J: ~1e-15 J.
  EXPECT_NEAR(E.residual(), 0.0, 1e-9 * E_c);
}
