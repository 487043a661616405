// One explicit time step (MODEL sections 1-3, 7): the neighbour lists, the forces, the update.
// The parts: verlet_list.cpp, forces.cpp and integrate.cpp (their kernels in one table per
// instruction set, kernels.hpp and kernels.cpp; the checks in divergence_checks.cpp);
// time_step.cpp and state_hash.cpp beside them.
#include "engine/engine.hpp"

namespace crumble {

void step(Simulation& sim) {
  update_neighbors(sim);
  compute_forces(sim);
  advance(sim);
}

}  // namespace crumble
