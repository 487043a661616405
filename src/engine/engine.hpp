// One explicit time step as a short list of free functions (SPEC 1-3, 7).
#pragma once
#include <vector>

#include "energy/energy_ledger.hpp"
#include "engine/scene.hpp"
#include "neighbors/neighbor_grid.hpp"

namespace crumble {

// One broken bond (SPEC 3): written to breaks.csv.
struct BreakRecord {
  std::int64_t step;
  double time;      // s
  Index bond, i, j;
  BreakMode mode;
  Vec3 position;    // m, bond centre
  double energy;    // J, stored energy at the moment it broke
};

// Verlet bookkeeping: positions and wall points at the last rebuild.
struct VerletState {
  double skin = 0.0;                // m
  std::vector<Vec3> x_ref;          // ball positions at the last rebuild
  std::vector<Vec3> wall_ref;       // wall points at the last rebuild
  std::int64_t rebuilds = 0;
  NeighborGrid grid;
  std::vector<std::pair<Index, Index>> scratch;
};

struct Simulation {
  Scene scene;
  EnergyLedger ledger;
  VerletState verlet;
  std::vector<BreakRecord> breaks;  // every break since the run began
  bool restart_ledger = false;      // set by a stage: restart the ledger at the end of this step
};

// Contact parameters of a ball pair under the scene's current stage friction.
LinearContactParams pair_params(const Scene& s, Index i, Index j);
// Re-applies the stage friction to every stored pair (called when a stage begins).
void refresh_pair_friction(Scene& s);

// Rebuilds the candidate pair and ball-wall lists if some ball (or wall) has moved more than
// allowed by the skin since the last rebuild; keeps the stored springs of surviving pairs.
void update_neighbors(Simulation& sim, bool force = false);

// Critical time step of SPEC 1 over the current candidate pairs, bonds and walls, s.
double critical_time_step(const Scene& s);

// Pair, bond and wall forces at step n (positions x(n), velocities v(n-1/2)); books friction
// and released energies.
void compute_forces(Simulation& sim);
// Sets the stored terms E_strain and E_bond of the ledger from the contact and bond states of
// the last compute_forces (they are needed only where a row is written, so the per-step loops
// do not sum them).
void refresh_stored_energy(Simulation& sim);
// Books the works of [n-1, n], moves velocities to n+1/2, positions and walls to n+1.
// Throws std::runtime_error naming the step if the state went non-finite.
void advance(Simulation& sim);
// One free step: neighbours, forces, advance. Stage drivers set wall velocities in between.
void step(Simulation& sim);

// Mean unbalanced force over mean contact force (the isotropic stage's equilibrium measure).
double unbalanced_force_ratio(const Scene& s);

// 64-bit FNV-1a hash over the bits of positions, velocities, spins and bond states.
std::uint64_t state_hash(const Scene& s);

}  // namespace crumble
