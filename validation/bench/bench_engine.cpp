// Benchmark (not a test): ns per ball-step of the whole engine step (neighbours, contacts,
// bonds, walls, integration, ledger) on a dense pack of frictional balls pressed by walls.
//   bench_engine [n_per_edge=31] [steps=1000] [repeats=5] [press=0.01] [energy=1]
// 31^3 = 29,791 balls of radius 0.4-0.5 mm on a cubic lattice of spacing 0.9 mm, friction 0.5, damping
// 0.7, the six walls closing at 0.05 m/s each; prints every repeat and the median. energy=0 runs
// with [output] energy = false (no dissipation bookkeeping: the ledger's cost by difference).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "engine/scene_build.hpp"

using namespace crumble;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 31;
  const int steps = argc > 2 ? std::atoi(argv[2]) : 1000;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  const double press_fraction = argc > 4 ? std::atof(argv[4]) : 0.01;  // of the box edge
  SceneSpec spec;
  spec.output.energy = argc > 5 ? std::atoi(argv[5]) != 0 : true;
  spec.path = "<dense pack>";
  spec.run.dt_safety = 0.8;
  spec.run.local_damping = 0.7;
  spec.materials.push_back({"ball", 2600.0, 4e6, 4e6, 0.5});
  std::mt19937_64 rng(1);
  // Lattice spacing 1.8 r_max with radii 0.8-1.0 r_max: about half the neighbours start in
  // contact, so the pack is dense from the first step.
  const double r_max = 5e-4, spacing = 1.8 * r_max, L = n * spacing;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        BallSpec b;
        b.material = 0;
        b.position = {(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing};
        b.radius = r_max * (0.8 + 0.2 * double(rng() >> 11) * 0x1.0p-53);
        spec.balls.push_back(b);
      }
  const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  for (int k = 0; k < 6; ++k) {
    WallSpec w;
    w.name = names[k];
    w.point = {0, 0, 0};
    w.normal = {0, 0, 0};
    w.point[std::size_t(k / 2)] = (k % 2) ? L : 0.0;
    w.normal[std::size_t(k / 2)] = (k % 2) ? -1.0 : 1.0;
    w.velocity = {w.normal[0] * 0.05, w.normal[1] * 0.05, w.normal[2] * 0.05};
    w.kn = w.ks = 4e6;
    spec.walls.push_back(w);
  }
  Simulation sim = build_simulation(spec);
  // Press until the pack is dense: each wall moves in by press_fraction of the box.
  const int press = int(press_fraction * L / 0.05 / sim.scene.dt);
  for (int s = 0; s < press; ++s) step(sim);
  std::size_t active = 0;
  for (const Pair& p : sim.scene.pairs) active += p.state.active;
  std::printf("balls %zu, dt %.3g s, after %d pressing steps: %zu contacts (%.2f per ball), %zu candidate pairs\n",
              sim.scene.size(), sim.scene.dt, press, active, 2.0 * double(active) / double(sim.scene.size()),
              sim.scene.pairs.size());
  std::vector<double> ns;
  for (int rep = 0; rep < repeats; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s) step(sim);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ns.push_back(sec * 1e9 / (double(steps) * double(sim.scene.size())));
    std::printf("repeat %d: %.1f ns per ball-step\n", rep, ns.back());
  }
  std::sort(ns.begin(), ns.end());
  std::printf("median %.1f ns per ball-step (%d repeats of %d steps, %lld neighbour rebuilds in all)\n",
              ns[ns.size() / 2], repeats, steps, (long long)sim.verlet.rebuilds);
  return 0;
}
