// Numerical stability stress test (not a ctest test): runs each scene at dt / dt_crit
// from 0.5 to 2 and beyond, and reports which runs stay stable and the largest stable ratio
// (bisected to 0.01 between the last stable and the first unstable grid ratio).
//   stability [steps=20000]
// A run is unstable when the engine's divergence test stops it (engine/divergence.hpp: state
// not finite, a ball moving more than its radius in a step, kinetic energy 100 times the energy
// put in, an overlap growing half a radius, a ball through a wall); the cause is printed.
//
// Theory (validation/README.md, "Numerical stability"): leapfrog on one spring k, mass m, is
// stable for omega dt < 2, dt < 2 sqrt(m/k). Local damping alpha adds alpha |F| against the
// motion; in the growing mode (x and v alternating in sign every step) that is +alpha F, a
// stiffness (1 + alpha) k, so the limit drops to 2 sqrt(m / ((1 + alpha) k)). MODEL (7)'s dt_crit =
// min over balls of sqrt(m / K_tran) and sqrt(I / K_rot), with K summed over all the ball's
// candidate pairs, walls and bonds.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "engine/divergence.hpp"
#include "engine/scene_build.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;

namespace {

struct Outcome {
  bool stable;
  std::string cause;  // of the divergence
  std::int64_t step;  // at which it was detected
};

const char* cause_name(DivergenceCause c) {
  switch (c) {
    case DivergenceCause::non_finite: return "non-finite";
    case DivergenceCause::moved_too_far: return "moved>r";
    case DivergenceCause::energy_growth: return "energy";
    case DivergenceCause::overlap: return "overlap";
    case DivergenceCause::left_box: return "left box";
  }
  return "?";
}

Outcome run_at(const SceneSpec& spec, double ratio, int steps) {
  SceneSpec s = spec;
  s.run.dt.reset();
  s.run.dt_safety = 1.0;
  const double dt_crit = build_simulation(s).scene.dt;
  s.run.dt = ratio * dt_crit;
  Simulation sim = build_simulation(s);
  try {
    for (int n = 0; n < steps; ++n) step(sim);
  } catch (const Diverged& e) {
    return {false, cause_name(e.cause), e.step};
  }
  return {true, "", steps};
}

// A free ball (r = 0.5 mm) bonded to a fixed one across a gap of 0.3 r (beyond the Verlet skin,
// so no contact pair), starting at 0.01 m/s along the bond: a linear spring k = kn_bar A both in
// tension and compression, one degree of freedom (no shear, bending or spin is excited).
SceneSpec bonded_spring(double damping) {
  SceneSpec s;
  s.path = "<bonded spring>";
  s.run.local_damping = damping;
  s.materials.push_back(test::glass(0.0));
  s.bond_materials.push_back({"pb", 4e12, 4e12, 1e8, 1e8, 0.5, false});
  const double r = 5e-4;
  s.balls.push_back(test::ball({0, 0, 0}, r));
  s.balls.back().fixed = Fixity::both;
  s.balls.push_back(test::ball({2.3 * r, 0, 0}, r, {0.01, 0, 0}));
  s.bonds.push_back({0, 1, 0, 0});
  s.stages.push_back(test::free_stage(1));
  return s;
}

// Leapfrog's limit of that spring over its dt_crit: 2 sqrt(m/k) / dt_crit, and with local
// damping alpha 2 sqrt(m / ((1 + alpha) k)) / dt_crit. The bond's shear and bending modes are
// faster (their stiffness over inertia up to 4.4 times k/m) but stay unexcited: the motion is
// exactly along the axis, every cross term is exactly zero.
double spring_theory(const SceneSpec& spec) {
  SceneSpec s = spec;
  s.run.dt_safety = 1.0;
  const Simulation sim = build_simulation(s);
  const double k = s.bond_materials[0].kn * sim.scene.bonds[0].state.A;
  const double m = 1.0 / sim.scene.inv_m[1];
  return 2.0 * std::sqrt(m / ((1.0 + s.run.local_damping) * k)) / sim.scene.dt;
}

// 6^3 frictional balls (radii 0.4-0.5 mm) on a lattice of spacing 0.9 mm in a closed box, about
// half the neighbours starting pressed together: lasting contacts, like a test's (fixed walls, so
// the outcome does not depend on how far walls travel in the run).
SceneSpec dense_pack() {
  SceneSpec s;
  s.path = "<dense pack>";
  s.run.local_damping = 0.7;
  s.materials.push_back(test::glass(0.5));
  std::mt19937_64 rng(1);
  const int n = 6;
  const double r_max = 5e-4, spacing = 1.8 * r_max, L = n * spacing;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        s.balls.push_back(test::ball({(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing},
                                     r_max * (0.8 + 0.2 * double(rng() >> 11) * 0x1.0p-53)));
  const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  for (int k = 0; k < 6; ++k) {
    Array3 p{0, 0, 0}, nrm{0, 0, 0};
    p[std::size_t(k / 2)] = (k % 2) ? L : 0.0;
    nrm[std::size_t(k / 2)] = (k % 2) ? -1.0 : 1.0;
    s.walls.push_back(test::wall(names[k], p, nrm, 0.5));
  }
  s.stages.push_back(test::free_stage(1));
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 20000;
  struct Case {
    const char* name;
    SceneSpec spec;
    double theory;  // predicted largest stable ratio, 0: none
  };
  std::vector<Case> cases;
  cases.push_back({"bonded spring, alpha 0", bonded_spring(0.0), spring_theory(bonded_spring(0.0))});
  cases.push_back({"bonded spring, alpha .7", bonded_spring(0.7), spring_theory(bonded_spring(0.7))});
  // Contact-only: 125 frictional balls colliding in a closed box (short contacts).
  cases.push_back({"gas (contacts)", test::gas_in_box(5, 5e-4, 1.0, 0.5, 0.7, 1e-8, 1), 0.0});
  cases.push_back({"dense pack (contacts)", dense_pack(), 0.0});
  // Bonded: 12 agglomerates as generated (overlapping neighbours push apart), fixed walls.
  SceneSpec bonded = test::small_specimen_spec(12, 8.33e-3, true);
  bonded.stages.push_back(test::free_stage(1));
  cases.push_back({"bonded specimen", bonded, 0.0});

  const std::vector<double> grid = {0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0};
  std::printf("dt/dt_crit, %d steps per run; UNSTABLE(cause@step)\n%-6s", steps, "ratio");
  for (const Case& c : cases) std::printf(" | %-22s", c.name);
  std::printf("\n");
  std::vector<double> last_stable(cases.size(), 0.0), first_unstable(cases.size(), 0.0);
  for (double ratio : grid) {
    std::printf("%-6.2f", ratio);
    for (std::size_t c = 0; c < cases.size(); ++c) {
      const Outcome o = run_at(cases[c].spec, ratio, steps);
      if (o.stable && first_unstable[c] == 0.0) last_stable[c] = ratio;
      if (!o.stable && first_unstable[c] == 0.0) first_unstable[c] = ratio;
      const std::string cell = o.stable ? "stable" : "UNSTABLE(" + o.cause + "@" + std::to_string(o.step) + ")";
      std::printf(" | %-22s", cell.c_str());
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  std::printf("\nlargest stable ratio (bisected to 0.01 below the first unstable grid ratio):\n");
  for (std::size_t c = 0; c < cases.size(); ++c) {
    double lo = last_stable[c], hi = first_unstable[c];
    if (hi > 0.0)
      while (hi - lo > 0.01) {
        const double mid = 0.5 * (lo + hi);
        (run_at(cases[c].spec, mid, steps).stable ? lo : hi) = mid;
      }
    std::printf("  %-22s %s %.3f", cases[c].name, hi > 0.0 ? "" : ">=", lo);
    if (cases[c].theory > 0.0) std::printf("  (theory %.3f)", cases[c].theory);
    std::printf("\n");
  }
  return 0;
}
