// run_scene: reads a scene file, builds the simulation, runs its stages and prints what the
// run ended with (the stages, the fragments, the energy ledger and the state hash).
//   run_scene SCENE.toml [KEY=VALUE ...]   (KEY=VALUE: as `crumble run --set`)
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "breakage/fragments.hpp"
#include "engine/scene_build.hpp"
#include "io/scene_toml.hpp"
#include "protocol/stages.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: run_scene SCENE.toml [KEY=VALUE ...]\n");
    return 2;
  }
  try {
    const std::vector<std::string> sets(argv + 2, argv + argc);
    const crumble::SceneSpec spec = crumble::read_scene(argv[1], sets);
    crumble::Simulation sim = crumble::build_simulation(spec);
    std::printf("scene %s: %zu balls, %zu bonds, %zu walls\n", argv[1], sim.scene.size(),
                sim.scene.bonds.size(), sim.scene.walls.size());

    // The row hook sees every history row (the rows `crumble run` writes to history.csv).
    long long rows = 0;
    crumble::Row last;
    crumble::RunHooks hooks;
    hooks.row = [&](const crumble::Simulation&, const crumble::Row& r) {
      ++rows;
      last = r;
    };
    for (const crumble::StageResult& r : crumble::run_stages(sim, spec, hooks))
      std::printf("stage %s: %lld steps, %lld of %lld bonds broke\n", r.name.c_str(),
                  (long long)r.steps, (long long)r.bonds_broken, (long long)r.bonds_intact_at_start);
    std::printf("rows %lld, last at step %lld (stage %s)\n", rows, (long long)last.step,
                last.stage.c_str());

    // Fragments: connected components of the intact bonds, sizes D in m, masses in kg.
    const crumble::Fragments f = crumble::scene_fragments(sim.scene);
    std::printf("fragments %zu\n", f.list.size());
    for (const crumble::Fragment& g : f.list)
      std::printf("  fragment %d: %d balls, mass %.6g kg, D %.6g m\n", g.label, g.balls, g.mass, g.D);

    // The ledger of the last stage, J: works in, stored changes and dissipations out.
    const crumble::EnergyLedger& E = sim.ledger;
    std::printf("energy boundary %.17g body %.17g friction %.17g damping %.17g\n", E.boundary,
                E.body, E.friction, E.damping);
    std::printf("energy bond_released %.17g residual %.17g\n", E.bond_released, E.residual());
    std::printf("state_hash %016llx\n", (unsigned long long)crumble::state_hash(sim.scene));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "run_scene: %s\n", e.what());
    return 1;
  }
}
