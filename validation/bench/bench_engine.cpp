// Benchmark (not a test): ns per ball-step of the whole engine step (neighbours, contacts,
// bonds, walls, integration, energy ledger), wall-clock and CPU time of this thread.
//   bench_engine scene FILE [steps=400] [repeats=3] [frames_every=0]
//       a scene file (e.g. the peer scene of peer_scene/make.sh), stepped with step() after
//       10 untimed warm-up steps; frames_every > 0 writes a VTK frame (balls, bonds, walls and
//       fragments, as `crumble run` does) every that many steps, its cost included, with the
//       contact network when the scene's [output] frame_contacts is true.
//   bench_engine pack [n_per_edge=31] [steps=300] [repeats=3] [press=0.003] [frames_every=0]
//       n^3 frictional balls of radius 0.4-0.5 mm on a cubic lattice of spacing 0.9 mm, friction
//       0.5, damping 0.7, pressed by the six walls (closing at 0.05 m/s each) by `press` of the
//       box edge before timing: a dense compressed pack.
//   bench_engine scaling [steps=200] [repeats=3]
//       the pack at n = 10, 20, 31, 46 (1,000, 8,000, 29,791, 97,336 balls).
//   bench_engine state SCENE FILE [steps=400] [repeats=3] [key=value ...]
//       a saved state (a prepared specimen of `crumble run --prepare`, or a run's
//       checkpoint.bin) continued through the scene's stages as `crumble run --from` (or
//       `--resume`) does, stage driver and history rows included, no files written; the
//       key=value pairs are the run's --set overrides (a prepared state is checked against
//       them). E.g. the compressed paper specimen while it is sheared.
//   bench_engine peak
//       the core's measured peak for the kernels' instruction sets (no FMA under
//       -ffp-contract=off): independent two-wide SSE2, four-wide AVX and eight-wide AVX-512
//       adds and multiplies, flops per ns of CPU.
// Every mode takes --instruction-set=sse2|avx|avx512 first (before the mode): the instruction set of
// the pair and ball kernels (engine.hpp, kernels; default: the fastest the CPU runs), same
// bits either way.
// Each repeat continues the same run; the median of the repeats is printed. On a shared
// machine the CPU time (CLOCK_THREAD_CPUTIME_ID) is the steadier figure; compare codes only
// side by side.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "lanes/lane8.hpp"
#include "engine/scene_build.hpp"
#include "io/checkpoint.hpp"
#include "io/prepared.hpp"
#include "io/scene_toml.hpp"
#include "protocol/measure.hpp"
#ifdef CRUMBLE_HAVE_VTK
#include "io/scene_frames.hpp"
#endif

using namespace crumble;

namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The instruction set of the timed steps (--instruction-set=, default the fastest).
InstructionSet timed_instruction_set = fastest_instruction_set();

struct Timing {
  double wall_ns, cpu_ns;  // medians, ns per ball-step
};

// Steps `sim` repeats x steps times; returns the medians and prints every repeat.
Timing time_steps(Simulation& sim, int steps, int repeats, int frames_every, const char* label,
                  bool contacts = false) {
  use_instruction_set(sim, timed_instruction_set);
#ifdef CRUMBLE_HAVE_VTK
  std::unique_ptr<FrameSeries> frames;
  const std::string dir = (std::filesystem::temp_directory_path() / "crumble_bench_frames").string();
  if (frames_every > 0) frames = std::make_unique<FrameSeries>(dir, contacts);
#else
  if (frames_every > 0) {
    std::fprintf(stderr, "bench_engine: built without VTK, frames_every must be 0\n");
    std::exit(2);
  }
#endif
  const double per = 1e9 / (double(steps) * double(sim.scene.size()));
  std::vector<double> wall, cpu;
  for (int rep = 0; rep < repeats; ++rep) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = cpu_seconds();
    for (int s = 0; s < steps; ++s) {
      step(sim);
#ifdef CRUMBLE_HAVE_VTK
      if (frames && (s + 1) % frames_every == 0) frames->write(sim.scene, scene_fragments(sim.scene));
#endif
    }
    cpu.push_back((cpu_seconds() - c0) * per);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count() * per);
    std::printf("%s repeat %d: %.1f ns per ball-step wall, %.1f cpu\n", label, rep, wall.back(), cpu.back());
  }
#ifdef CRUMBLE_HAVE_VTK
  if (frames) std::filesystem::remove_all(dir);
#endif
  return {median(wall), median(cpu)};
}

Simulation dense_pack(int n, double press_fraction) {
  SceneSpec spec;
  spec.path = "<dense pack>";
  spec.run.dt_safety = 0.8;
  spec.run.local_damping = 0.7;
  MaterialSpec ball;
  ball.name = "ball";
  ball.density = 2600.0;
  ball.kn = ball.ks = 4e6;
  ball.friction = 0.5;
  spec.materials.push_back(ball);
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
  return sim;
}

// The scene's size and its contacts, with those between balls of one agglomerate apart: the
// contact pass's share of pairs the bond pass also steps (bonded neighbours touch).
void describe(const Simulation& sim) {
  std::size_t active = 0, active_inside = 0, inside = 0;
  for (const Pair& p : sim.scene.pairs) {
    active += p.state.active;
    active_inside += p.state.active && p.same_agglomerate;
    inside += p.same_agglomerate;
  }
  std::printf("balls %zu, bonds %zu, dt %.3g s: %zu contacts (%.2f per ball, %zu inside one agglomerate), "
              "%zu candidate pairs (%zu inside one agglomerate)\n",
              sim.scene.size(), sim.scene.bonds.size(), sim.scene.dt, active,
              2.0 * double(active) / double(sim.scene.size()), active_inside, sim.scene.pairs.size(), inside);
}

// Flops per ns of CPU time reached by 6 independent chains of two-wide adds and 6 of
// multiplies (14 of the 16 SSE registers; enough to hide a 3-cycle latency on two add and two
// multiply pipes); the best of 5 tries.
// Independent adds and multiplies on the lane type L (Lane2: SSE2, Lane4: AVX), flops per ns.
template <class L>
double peak_flops_per_ns() {
  // Named variables, not an array: each chain must live in its own register.
  L a0(1.0), a1(1.1), a2(1.2), a3(1.3), a4(1.4), a5(1.5);
  L m0(1.0), m1(0.9), m2(0.8), m3(0.7), m4(0.6), m5(0.5);
  const L inc(1e-9), mul(1.0 + 1e-12);
  const long iters = 50000000;
  double best = 0.0;
  for (int t = 0; t < 5; ++t) {
    const double c0 = cpu_seconds();
    for (long i = 0; i < iters; ++i) {
      a0 = a0 + inc; m0 = m0 * mul;
      a1 = a1 + inc; m1 = m1 * mul;
      a2 = a2 + inc; m2 = m2 * mul;
      a3 = a3 + inc; m3 = m3 * mul;
      a4 = a4 + inc; m4 = m4 * mul;
      a5 = a5 + inc; m5 = m5 * mul;
    }
    const double sec = cpu_seconds() - c0;
    best = std::max(best, double(iters) * 12 * L::width / sec * 1e-9);  // 12 W-wide ops per iteration
  }
  const Unpacked<L> sum(((a0 + a1) + (a2 + a3)) + ((a4 + a5) + ((m0 + m1) + ((m2 + m3) + (m4 + m5)))));
  std::printf("(checksum %.3f)\n", sum.lane[0]);
  return best;
}
[[gnu::flatten]] double peak_sse2() { return peak_flops_per_ns<Lane2>(); }
[[CRUMBLE_AVX, gnu::flatten]] double peak_avx() { return peak_flops_per_ns<Lane4>(); }
[[CRUMBLE_AVX512, gnu::flatten]] double peak_avx512() { return peak_flops_per_ns<Lane8>(); }

// Continues a saved state through the scene's stages (`crumble run --from FILE` for a
// prepared specimen, `--resume` for a checkpoint) and times repeats x steps of it, the stage
// driver included; stops after them (or where the stages end).
void time_saved_state(const std::string& scene, const std::string& file, int steps, int repeats,
                      const std::vector<std::string>& sets) {
  const SceneSpec spec = read_scene(scene, sets);
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "bench_engine: cannot read %s\n", file.c_str());
    std::exit(2);
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  Checkpoint c = parse_checkpoint(bytes.str(), file);
  if (c.extras.prepared) c = read_prepared_file(file, spec);  // checked against the --set keys
  Simulation sim = std::move(c.sim);
  sim.ledger.on = spec.output.energy;
  use_instruction_set(sim, timed_instruction_set);
  describe(sim);
  std::printf("from step %lld, stage %zu\n", (long long)sim.scene.step, c.progress.stage);
  const double per = 1e9 / (double(steps) * double(sim.scene.size()));
  std::vector<double> wall, cpu;
  struct Done {};
  int k = 0;
  auto w0 = std::chrono::steady_clock::now();
  double c0 = cpu_seconds();
  RunHooks hooks;
  hooks.checkpoint = [&](const Simulation&, const RunProgress&, bool, double) {
    if (++k < steps) return;
    cpu.push_back((cpu_seconds() - c0) * per);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count() * per);
    std::printf("state repeat %zu: %.1f ns per ball-step wall, %.1f cpu\n", cpu.size() - 1, wall.back(), cpu.back());
    if (int(cpu.size()) == repeats) throw Done{};
    k = 0;
    w0 = std::chrono::steady_clock::now();
    c0 = cpu_seconds();
  };
  try {
    run_stages(sim, spec, hooks, std::move(c.progress));
    std::printf("the stages ended first\n");
  } catch (const Done&) {
  }
  if (cpu.empty()) return;
  std::printf("median %.1f ns per ball-step wall, %.1f cpu (%zu repeats of %d steps, kernels %s), state hash %016llx\n",
              median(wall), median(cpu), cpu.size(), steps, instruction_set_name(sim.instruction_set),
              (unsigned long long)state_hash(sim.scene));
}

int arg_int(int argc, char** argv, int k, int def) { return argc > k ? std::atoi(argv[k]) : def; }

// Describes the scene, times it and prints the medians.
void time_and_report(Simulation& sim, int steps, int repeats, int frames_every, const char* label,
                     bool contacts = false) {
  describe(sim);
  const Timing t = time_steps(sim, steps, repeats, frames_every, label, contacts);
  std::printf("median %.1f ns per ball-step wall, %.1f cpu (%d repeats of %d steps, frames every %d)\n",
              t.wall_ns, t.cpu_ns, repeats, steps, frames_every);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]).rfind("--instruction-set=", 0) == 0) {
    const std::string k = argv[1] + 18;  // after "--instruction-set="
    if (k != "sse2" && k != "avx" && k != "avx512") {
      std::fprintf(stderr, "bench_engine: --instruction-set=%s (allowed: sse2, avx, avx512)\n", k.c_str());
      return 2;
    }
    timed_instruction_set = k == "avx512" ? InstructionSet::avx512 : k == "avx" ? InstructionSet::avx : InstructionSet::sse2;
    if (!cpu_runs(timed_instruction_set)) {
      std::fprintf(stderr, "bench_engine: --instruction-set=%s: this CPU does not report it\n", k.c_str());
      return 2;
    }
    --argc;
    ++argv;
  }
  std::printf("kernels: %s\n", instruction_set_name(timed_instruction_set));
  const std::string mode = argc > 1 ? argv[1] : "pack";
  if (mode == "scene" && argc > 2) {
    const int steps = arg_int(argc, argv, 3, 400), repeats = arg_int(argc, argv, 4, 3);
    const int frames_every = arg_int(argc, argv, 5, 0);
    const SceneSpec spec = read_scene(argv[2]);
    Simulation sim = build_simulation(spec);
    for (int s = 0; s < 10; ++s) step(sim);
    time_and_report(sim, steps, repeats, frames_every, "scene", spec.output.frame_contacts);
  } else if (mode == "pack") {
    const int n = arg_int(argc, argv, 2, 31), steps = arg_int(argc, argv, 3, 300);
    const int repeats = arg_int(argc, argv, 4, 3);
    const double press = argc > 5 ? std::atof(argv[5]) : 0.003;
    const int frames_every = arg_int(argc, argv, 6, 0);
    Simulation sim = dense_pack(n, press);
    time_and_report(sim, steps, repeats, frames_every, "pack");
  } else if (mode == "scaling") {
    const int steps = arg_int(argc, argv, 2, 200), repeats = arg_int(argc, argv, 3, 3);
    std::vector<std::pair<std::size_t, Timing>> rows;
    for (int n : {10, 20, 31, 46}) {
      Simulation sim = dense_pack(n, 0.003);
      describe(sim);
      rows.push_back({sim.scene.size(), time_steps(sim, steps, repeats, 0, "pack")});
    }
    std::printf("| N | ns per ball-step, wall | cpu |\n|---|---|---|\n");
    for (const auto& [N, t] : rows) std::printf("| %zu | %.1f | %.1f |\n", N, t.wall_ns, t.cpu_ns);
  } else if (mode == "state" && argc > 3) {
    const int steps = arg_int(argc, argv, 4, 400), repeats = arg_int(argc, argv, 5, 3);
    time_saved_state(argv[2], argv[3], steps, repeats, std::vector<std::string>(argv + std::min(argc, 6), argv + argc));
  } else if (mode == "peak") {
    std::printf("peak: %.2f flops per ns of CPU (two-wide SSE2 adds and multiplies)\n", peak_sse2());
    if (cpu_has_avx()) std::printf("peak: %.2f flops per ns of CPU (four-wide AVX adds and multiplies)\n", peak_avx());
    if (cpu_has_avx512vl())
      std::printf("peak: %.2f flops per ns of CPU (eight-wide AVX-512 adds and multiplies)\n", peak_avx512());
  } else {
    std::fprintf(stderr, "usage: bench_engine [--instruction-set=sse2|avx|avx512] MODE ...\n"
                         "       bench_engine scene FILE [steps] [repeats] [frames_every]\n"
                         "       bench_engine pack [n] [steps] [repeats] [press] [frames_every]\n"
                         "       bench_engine scaling [steps] [repeats]\n"
                         "       bench_engine state SCENE FILE [steps] [repeats] [key=value ...]\n"
                         "       bench_engine peak\n");
    return 2;
  }
  return 0;
}
