// [import] with a box: the specimen a [specimen] generates, written as balls.csv and bonds.csv
// (specimen/specimen_csv.hpp) and imported with the same box and [walls], is the same scene: its
// isotropic compression and its shearing, with bonds breaking, give the generated run's history
// rows, breaks and state hash bit for bit. The files keep every number exactly.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/scene_build.hpp"
#include "io/csv_import.hpp"
#include "protocol/stages.hpp"
#include "specimen/specimen.hpp"
#include "specimen/specimen_csv.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;

namespace {

struct Outcome {
  std::vector<Row> rows;
  std::vector<BreakRecord> breaks;
  std::uint64_t hash = 0;
};

Outcome run(const SceneSpec& spec) {
  Simulation sim = build_simulation(spec);
  Outcome o;
  RunHooks hooks;
  hooks.row = [&](const Simulation&, const Row& r) { o.rows.push_back(r); };
  run_stages(sim, spec, hooks, {});
  o.hash = state_hash(sim.scene);
  o.breaks = sim.breaks;
  return o;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string dir = std::string(CRUMBLE_BINARY_DIR) + "/test_import_box_dir";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(ImportBox, TheGeneratedSpecimenImportedRunsBitForBit) {
  const SceneSpec generated = test::crushing_spec();
  const SpecimenSpec& sp = *generated.specimen;
  const Specimen specimen = build_specimen(sp, generated.run.seed);

  SceneSpec imported = generated;
  imported.specimen.reset();
  ImportSpec& im = imported.import.emplace();
  im.balls = write("balls.csv", balls_csv(specimen));
  im.bonds = write("bonds.csv", bonds_csv(specimen));
  im.material = sp.ball_material;
  im.bond_material = sp.bond_material;
  im.box = sp.box;
  imported.balls = read_balls_csv(im.balls, im.material, 1.9);  // the generated agglomerates overlap by up to 1.25 r
  imported.bonds = read_bonds_csv(im.bonds, imported.balls.size(), im.bond_material);
  ASSERT_EQ(imported.balls.size(), specimen.x.size());

  const Outcome a = run(generated), b = run(imported);
  ASSERT_FALSE(a.breaks.empty()) << "the shearing must break bonds for the comparison to cover them";
  EXPECT_EQ(a.hash, b.hash);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    const Row &x = a.rows[k], &y = b.rows[k];
    EXPECT_EQ(x.step, y.step);
    EXPECT_EQ(x.stage, y.stage);
    EXPECT_EQ(x.fragments, y.fragments);
    const double fx[] = {x.q, x.p, x.volumetric_strain, x.axial_strain, x.bond_broken_ratio, x.breakage_index,
                         x.breakage_index_hardin, x.E.boundary, x.E.friction, x.E.residual()};
    const double fy[] = {y.q, y.p, y.volumetric_strain, y.axial_strain, y.bond_broken_ratio, y.breakage_index,
                         y.breakage_index_hardin, y.E.boundary, y.E.friction, y.E.residual()};
    EXPECT_EQ(0, std::memcmp(fx, fy, sizeof fx)) << "row at step " << x.step;
  }
  ASSERT_EQ(a.breaks.size(), b.breaks.size());
  for (std::size_t k = 0; k < a.breaks.size(); ++k) EXPECT_EQ(a.breaks[k].bond, b.breaks[k].bond) << "break " << k;
}

}  // namespace
