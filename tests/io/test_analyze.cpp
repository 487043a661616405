// `crumble analyze` reads a frame back and finds the fragments again: on a frame written by a
// run they must equal the in-run fragments of that step (labels, sizes, masses, bit for bit).
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/scene_build.hpp"
#include "io/scene_frames.hpp"
#include "io/vtk_read.hpp"
#include "protocol/measure.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;

TEST(Analyze, FrameGivesTheInRunFragments) {
  const SceneSpec spec = test::small_specimen_spec(12, 8.33e-3, true);
  Simulation sim = build_simulation(spec);
  // Break every seventh bond so that agglomerates split into several fragments.
  for (std::size_t b = 0; b < sim.scene.bonds.size(); b += 7) sim.scene.bonds[b].state.intact = false;
  for (int n = 0; n < 50; ++n) step(sim);
  const Fragments in_run = scene_fragments(sim.scene);
  ASSERT_GT(in_run.list.size(), 12u);  // the breaking really split agglomerates

  const std::string dir = CRUMBLE_BINARY_DIR "/test_analyze_out";
  std::filesystem::remove_all(dir);
  FrameSeries frames(dir, false);
  frames.write(sim.scene, in_run);
  const FrameRead fr = read_frame_vtp(dir + "/frames/" + frame_file_name(sim.scene.step));
  const Fragments read = find_fragments(fr.x, fr.r, fr.mass, fr.bond_i, fr.bond_j, fr.intact);
  ASSERT_EQ(read.list.size(), in_run.list.size());
  EXPECT_EQ(read.label, in_run.label);
  for (std::size_t k = 0; k < read.list.size(); ++k) {
    EXPECT_EQ(read.list[k].label, in_run.list[k].label);
    EXPECT_EQ(read.list[k].balls, in_run.list[k].balls);
    EXPECT_EQ(read.list[k].mass, in_run.list[k].mass);  // masses stored in the frame, doubles
    EXPECT_EQ(read.list[k].D, in_run.list[k].D);        // positions stored as doubles
  }
  EXPECT_EQ(fr.step, sim.scene.step);
}
