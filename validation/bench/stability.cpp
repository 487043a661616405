// Numerical stability stress test (issue 7; not a ctest test): runs a contact-only pack and the
// bonded specimen at dt / dt_crit from 0.5 to 2 and reports which stay stable.
//   stability [steps=20000]
// Theory: leapfrog on one spring is stable for omega dt < 2, i.e. dt < 2 sqrt(m/K); SPEC 1's
// dt_crit = min sqrt(m / K_tran) sums every stiffness on a ball, so for a ball held by several
// springs in parallel it is a bound on 1/omega_max, and the stable limit is at or above 2 dt_crit
// when rotation is slower. A run counts as unstable when its kinetic energy becomes non-finite or
// grows to more than 100 times the energy present after the first step plus the boundary work.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "engine/scene_build.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;

namespace {

bool stable_run(const SceneSpec& spec, double ratio, int steps) {
  SceneSpec s = spec;
  Simulation probe = build_simulation(s);
  s.run.dt = ratio * critical_time_step(probe.scene);
  Simulation sim = build_simulation(s);
  try {
    double E0 = 0.0;  // energy present after the first step: kinetic + stored
    for (int n = 0; n < steps; ++n) {
      step(sim);
      if (n == 0) {
        refresh_stored_energy(sim);
        E0 = sim.ledger.kinetic + sim.ledger.strain + sim.ledger.bond + 1e-30;
      }
      if (!(sim.ledger.kinetic <= 100.0 * (E0 + std::abs(sim.ledger.boundary)))) return false;
    }
  } catch (const std::runtime_error&) {
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 20000;
  // Contact-only: 125 frictional balls in a closed box, fast enough to collide often.
  const SceneSpec gas = test::gas_in_box(5, 5e-4, 1.0, 0.5, 0.7, 1e-8, steps);
  // Bonded: 12 agglomerates as generated (overlapping neighbours push apart), fixed walls.
  SceneSpec bonded = test::small_specimen_spec(12, 8.33e-3, true);
  bonded.stages.push_back(test::free_stage(steps));
  std::printf("dt/dt_crit  contact-only  bonded  (%d steps each)\n", steps);
  double last_stable[2] = {0, 0};
  for (double ratio : {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0}) {
    const bool a = stable_run(gas, ratio, steps), b = stable_run(bonded, ratio, steps);
    if (a) last_stable[0] = ratio;
    if (b) last_stable[1] = ratio;
    std::printf("%9.2f  %12s  %6s\n", ratio, a ? "stable" : "UNSTABLE", b ? "stable" : "UNSTABLE");
  }
  std::printf("largest stable ratio: contact-only %.2f, bonded %.2f (single-spring theory: 2)\n",
              last_stable[0], last_stable[1]);
  return 0;
}
