// What a stage sets at its start (MODEL section 5): the friction of ball-ball contacts, and for
// a free stage the walls' velocities.
#include <gtest/gtest.h>

#include "engine/scene_build.hpp"
#include "protocol/stages.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;
using namespace crumble::test;

// pair_params: the stage's intra_friction inside one original agglomerate, its friction between
// the rest, and where it gives neither, the materials' min(mu_i, mu_j). Either key may come alone.
TEST(StageStart, EachFrictionKeyCoversItsContactsAndTheRestKeepTheirMaterials) {
  Simulation sim = build_simulation(gas_in_box(2, 5e-4, 0.1, 0.5, 0.7, 5e-8, 1));  // 8 balls, mu 0.5
  Scene& s = sim.scene;
  ASSERT_GE(s.size(), 3u);
  s.agglomerate[0] = s.agglomerate[1] = 0;  // balls 0 and 1 in one agglomerate, ball 2 in another
  s.agglomerate[2] = 1;
  auto mu = [&](Index i, Index j) { return pair_params(s, i, j).mu; };
  EXPECT_EQ(mu(0, 1), 0.5);  // no stage values: the materials'
  EXPECT_EQ(mu(0, 2), 0.5);
  s.stage_intra_friction = 0.1;  // intra_friction alone
  EXPECT_EQ(mu(0, 1), 0.1);
  EXPECT_EQ(mu(0, 2), 0.5);
  s.stage_friction = 0.3;  // both
  EXPECT_EQ(mu(0, 1), 0.1);
  EXPECT_EQ(mu(0, 2), 0.3);
  s.stage_intra_friction = -1.0;  // friction alone
  EXPECT_EQ(mu(0, 1), 0.3);
  EXPECT_EQ(mu(0, 2), 0.3);
}

// A free stage after shearing holds the box walls at rest: the lateral servo walls, which were
// still closing on the loose specimen at their cap, and the platens stop.
TEST(StageStart, AFreeStageAfterShearingHoldsTheBoxWallsAtRest) {
  SceneSpec spec = small_specimen_spec(8, 7.3e-3, true, 5);
  StageSpec shear;
  shear.name = "shear";
  shear.kind = StageKind::triaxial;
  shear.confining_stress = 1.0e6;
  shear.platen_velocity = 0.05;
  shear.servo_max_speed = 0.5;
  shear.axial_strain = 5e-4;
  spec.stages = {shear};
  Simulation sim = build_simulation(spec);
  run_stages(sim, spec, {});
  double moving = 0.0;  // m/s, the fastest wall at the end of shearing
  for (const Wall& W : sim.scene.walls) moving = std::max(moving, W.velocity.norm());
  ASSERT_GT(moving, 0.0) << "the walls were at rest already: the test shows nothing";
  std::vector<Vec3> at_end;
  for (const Wall& W : sim.scene.walls) at_end.push_back(W.point);
  SceneSpec rest = spec;
  rest.stages = {free_stage(100)};
  run_stages(sim, rest, {});
  for (std::size_t k = 0; k < sim.scene.walls.size(); ++k) {
    EXPECT_EQ(sim.scene.walls[k].velocity, Vec3::Zero()) << sim.scene.walls[k].name;
    EXPECT_EQ(sim.scene.walls[k].point, at_end[k]) << sim.scene.walls[k].name;
  }
}
