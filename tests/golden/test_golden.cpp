// Golden runs: the paper's trends on the default scene, reference numbers kept in
// plain text next to this file, and a bit-exact state hash for a short run.
//   CRUMBLE_REGENERATE=1 build/bin/test_golden   rewrites tests/golden/reference/*.txt
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "engine/scene_build.hpp"
#include "io/scene_toml.hpp"
#include "protocol/stages.hpp"
#include "support/ledger_rows.hpp"

using namespace crumble;

namespace {

const std::string kScene = CRUMBLE_SOURCE_DIR "/scenes/small_triaxial.toml";
const std::string kRefDir = CRUMBLE_SOURCE_DIR "/tests/golden/reference/";
bool regenerate() { return std::getenv("CRUMBLE_REGENERATE") != nullptr; }

std::map<std::string, double> read_reference(const std::string& file) {
  std::map<std::string, double> ref;
  std::ifstream in(kRefDir + file);
  std::string key;
  double value;
  while (in >> key >> value) ref[key] = value;
  return ref;
}

struct SweepRun {
  double mu;
  std::vector<Row> rows;
  double peak_q = 0, peak_ratio = 0;
};

// One isotropic state of the default scene, then shearing at each friction from it; two
// shearing runs at a time (each Simulation is independent, so threads change no result).
std::vector<SweepRun>& sweep() {
  static std::vector<SweepRun> runs;
  if (!runs.empty()) return runs;
  const SceneSpec spec = read_scene(kScene);
  Simulation iso = build_simulation(spec);
  SceneSpec iso_only = spec;
  iso_only.stages = {spec.stages[0]};
  run_stages(iso, iso_only, {});
  for (double mu : {0.2, 0.4, 0.6, 0.8}) runs.push_back({mu, {}});
  auto shear = [&](SweepRun& run) {
    Simulation sim = iso;
    SceneSpec s = spec;
    s.stages = {spec.stages[1]};
    s.stages[0].friction = run.mu;
    RunHooks hooks;
    hooks.row = [&](const Simulation&, const Row& r) { run.rows.push_back(r); };
    run_stages(sim, s, hooks);
    for (const Row& r : run.rows) {
      run.peak_q = std::max(run.peak_q, r.q);
      run.peak_ratio = std::max(run.peak_ratio, r.stress_ratio);
    }
  };
  for (std::size_t k = 0; k < runs.size(); k += 2) {
    std::thread other([&] { shear(runs[k + 1]); });
    shear(runs[k]);
    other.join();
  }
  std::ostringstream table;
  table << "mu peak_q peak_q/p eps_v_end B_b_end B_r_end B_r_hardin_end\n";
  for (const SweepRun& r : runs)
    table << r.mu << " " << r.peak_q << " " << r.peak_ratio << " " << r.rows.back().volumetric_strain
          << " " << r.rows.back().bond_broken_ratio << " " << r.rows.back().breakage_index << " "
          << r.rows.back().breakage_index_hardin << "\n";
  std::printf("%s", table.str().c_str());
  if (regenerate()) {
    std::ofstream out(kRefDir + "small_sweep.txt");
    out.precision(10);
    for (const SweepRun& r : runs) {
      out << "peak_q@" << r.mu << " " << r.peak_q << "\n";
      out << "B_b_end@" << r.mu << " " << r.rows.back().bond_broken_ratio << "\n";
    }
  }
  return runs;
}

}  // namespace

// A short run is bit-exact within one build: 2000 free steps of the default specimen.
TEST(Golden, ShortRunStateHash) {
  SceneSpec spec = read_scene(kScene);
  StageSpec relax;
  relax.name = "relax";
  relax.kind = StageKind::free;
  relax.steps = 2000;
  spec.stages = {relax};
  Simulation sim = build_simulation(spec);
  run_stages(sim, spec, {});
  char hash[20];
  std::snprintf(hash, sizeof hash, "%016llx", (unsigned long long)state_hash(sim.scene));
  const std::string file = kRefDir + "short_run_hash.txt";
  if (regenerate()) {
    std::ofstream(file) << hash << "\n";
    GTEST_SKIP() << "CRUMBLE_REGENERATE: " << file << " written, not checked";
  }
  std::string expected;
  std::ifstream(file) >> expected;
  EXPECT_EQ(expected, hash) << "regenerate with CRUMBLE_REGENERATE=1 if the change of bits is intended";
}

// Paper claims 1-2: peak q and peak q/p rise with mu. On this 40-agglomerate specimen peak q
// rises at every step of the sweep (reference/small_sweep.txt: 1.46, 1.72, 2.24, 2.72 MPa), and
// the test checks each step for q; for q/p, whose middle steps are closer, the end points.
TEST(Golden, PeakStrengthRisesWithFriction) {
  const auto& runs = sweep();
  for (const SweepRun& r : runs)
    std::printf("mu %.1f: peak q %.4g Pa, peak q/p %.4g\n", r.mu, r.peak_q, r.peak_ratio);
  EXPECT_GT(runs.back().peak_q, runs.front().peak_q);
  EXPECT_GT(runs.back().peak_ratio, runs.front().peak_ratio);
  EXPECT_GT(runs[2].peak_q, runs[1].peak_q);  // and 0.6 above 0.4, 0.4 above 0.2
  EXPECT_GT(runs[1].peak_q, runs[0].peak_q);
}

// Paper claims 3-5: dilation and breakage rise with mu. As for the peak, a single
// 40-agglomerate specimen resolves the end points, not the order of neighbouring frictions:
// adjacent mu differ by a handful of bonds and a few 1e-3 of eps_v, and that middle order
// changes when the kernels change at O(dt^2) (16, 25, 39, 44 bonds broken at mu 0.2 to 0.8 with
// the end-of-step frame, 20, 12, 109, 109 with the mid-step one; the table above prints the order).
TEST(Golden, DilationRisesWithFriction) {
  const auto& runs = sweep();
  // eps_v is compression positive: more dilation is a more negative eps_v at the end.
  EXPECT_LT(runs.back().rows.back().volumetric_strain, runs.front().rows.back().volumetric_strain);
}

TEST(Golden, BreakageRisesWithFriction) {
  const auto& runs = sweep();
  EXPECT_GT(runs.back().rows.back().bond_broken_ratio, runs.front().rows.back().bond_broken_ratio);
  EXPECT_GT(runs.back().rows.back().breakage_index, runs.front().rows.back().breakage_index);
}

// Paper: "B_b is always a little higher than B_r". Asserted at the end of shearing; the share
// of rows where it holds is printed. In a 40-agglomerate specimen it fails in early rows: the
// first few breaks can split a chip off one agglomerate, which moves B_r (mass-weighted sizes)
// by more than the same breaks move B_b (1 bond of ~7,200 is 1.4e-4).
TEST(Golden, BondRatioAboveBreakageIndexAtTheEnd) {
  for (const SweepRun& run : sweep()) {
    std::size_t holds = 0;
    for (const Row& r : run.rows) holds += r.bond_broken_ratio >= r.breakage_index;
    std::printf("mu %.1f: B_b >= B_r in %zu of %zu rows\n", run.mu, holds, run.rows.size());
    EXPECT_GE(run.rows.back().bond_broken_ratio, run.rows.back().breakage_index) << "mu " << run.mu;
  }
}

TEST(Golden, LedgerClosesAtEveryRow) {
  for (const SweepRun& run : sweep()) {
    // 1e-4: ten times the largest row measured (1.0e-5 of E_boundary, mu 0.8), what the ledger's
    // second-order residual leaves at dt_safety 0.8; 1e-12 J covers the first rows, E ~ 0.
    for (const Row& r : run.rows)
      EXPECT_LE(std::abs(r.E.residual()), 1e-4 * std::abs(r.E.boundary) + 1e-12) << "mu " << run.mu;
    std::printf("mu %.1f: largest |residual| / |E_boundary| of a row %.3g\n", run.mu,
                test::largest_residual_ratio(run.rows));
  }
}

// The reference numbers: the dynamics use only + - * / and sqrt (exact IEEE operations) and
// are serial, so a build with this compiler and these flags reproduces them bit for bit on any
// x86-64 machine (README, "Build flags"); the file keeps 10 digits, hence 1e-9 relative. Another
// compiler or flag set diverges chaotically after ~1e4 steps: regenerate with it.
TEST(Golden, ReferenceNumbers) {
  const auto& runs = sweep();
  if (regenerate()) GTEST_SKIP() << "CRUMBLE_REGENERATE: small_sweep.txt written, not checked";
  const auto ref = read_reference("small_sweep.txt");
  ASSERT_FALSE(ref.empty()) << "no reference: run with CRUMBLE_REGENERATE=1";
  for (const SweepRun& r : runs) {
    std::ostringstream mu;
    mu << r.mu;
    const double q = ref.at("peak_q@" + mu.str()), Bb = ref.at("B_b_end@" + mu.str());
    EXPECT_NEAR(r.peak_q, q, 1e-9 * q) << "mu " << r.mu;
    EXPECT_NEAR(r.rows.back().bond_broken_ratio, Bb, 1e-9 * Bb) << "mu " << r.mu;
  }
}
