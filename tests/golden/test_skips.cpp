// Skips: each part a scene does not need is skipped with results bit-identical to the
// full computation (state_hash of runs with the skip forced off and on), and the energy ledger
// is computed only when [output] energy asks for it.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/scene_build.hpp"
#include "io/run_output.hpp"
#include "io/scene_toml.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;
using namespace crumble::test;

namespace {

Simulation run(const SceneSpec& spec, std::int64_t steps, bool skips) {
  Simulation sim = build_simulation(spec);
  sim.allow_skips = skips;
  for (std::int64_t n = 0; n < steps; ++n) step(sim);
  return sim;
}

// Bitwise equality of two arrays of vectors.
bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

}  // namespace

TEST(Skips, CanSpinSeesEverySource) {
  SceneSpec frictionless = gas_in_box(3, 5e-4, 0.1, 0.0, 0.7, 5e-8, 1);
  EXPECT_FALSE(can_spin(build_simulation(frictionless).scene));
  {  // ball-ball friction from the materials
    Simulation sim = build_simulation(gas_in_box(3, 5e-4, 0.1, 0.5, 0.7, 5e-8, 1));
    EXPECT_TRUE(can_spin(sim.scene));
    sim.scene.stage_friction = 0.0;  // a frictionless stage: only the walls' 0.5 could...
    EXPECT_TRUE(can_spin(sim.scene));
    for (Wall& W : sim.scene.walls) W.mu = 0.0;  // ...and they are smooth too
    EXPECT_FALSE(can_spin(sim.scene));
    sim.scene.stage_intra_friction = 0.1;
    EXPECT_TRUE(can_spin(sim.scene));
  }
  {  // stage friction on frictionless materials
    Simulation sim = build_simulation(frictionless);
    sim.scene.stage_friction = 0.3;
    EXPECT_TRUE(can_spin(sim.scene));
  }
  {  // an applied moment, an initial spin
    SceneSpec s = frictionless;
    s.balls[2].moment = {0, 0, 1e-9};
    EXPECT_TRUE(can_spin(build_simulation(s).scene));
    s = frictionless;
    s.balls[5].angular_velocity = {1.0, 0, 0};
    EXPECT_TRUE(can_spin(build_simulation(s).scene));
  }
  {  // intact bonds
    Simulation sim = build_simulation(small_specimen_spec(2, 3.7e-3, true));
    for (Wall& W : sim.scene.walls) W.mu = 0.0;
    sim.scene.stage_friction = 0.0;
    EXPECT_TRUE(can_spin(sim.scene));
    for (Bond& b : sim.scene.bonds) b.state.intact = false;
    EXPECT_FALSE(can_spin(sim.scene));
  }
}

// Frictionless colliding balls with smooth walls and no bonds: the rotation skip changes no
// position or velocity by a bit. The full computation's spins are not exactly zero: the normal
// force's arm (xc - x_i) is parallel to n only up to rounding, so each contact adds a torque of
// rounding size; with mu = 0 the shear force is exactly zero, so those spins never reach the
// translation. The skip leaves them at exactly zero, the physical value.
TEST(Skips, RotationSkipIsBitIdentical) {
  const SceneSpec spec = gas_in_box(5, 5e-4, 1.0, 0.0, 0.7, 5e-8, 5000);
  const Simulation full = run(spec, 5000, false), skip = run(spec, 5000, true);
  EXPECT_TRUE(full.rotation);
  EXPECT_FALSE(skip.rotation);
  EXPECT_TRUE(same_bits(full.scene.x, skip.scene.x));
  EXPECT_TRUE(same_bits(full.scene.v, skip.scene.v));
  for (std::size_t k = 0; k < full.scene.walls.size(); ++k)
    EXPECT_EQ(full.scene.walls[k].point, skip.scene.walls[k].point);
  double w_full = 0.0, v_max = 0.0;
  for (std::size_t a = 0; a < full.scene.size(); ++a) {
    w_full = std::max(w_full, full.scene.w[a].norm() * full.scene.r[a]);
    v_max = std::max(v_max, full.scene.v[a].norm());
    EXPECT_TRUE(skip.scene.w[a].isZero(0.0));
  }
  // Rounding-size spins: their surface speed w r is below 1e-12 of the ball speeds (measured
  // 1e-16 m/s against 1 m/s).
  EXPECT_LT(w_full, 1e-12 * v_max);
  EXPECT_GT(full.ledger.damping, 0.0);  // the balls collided and were damped
}

// A rough scene is never skipped: the same hash with skips allowed or not, spins on.
TEST(Skips, RoughSceneKeepsRotation) {
  const SceneSpec spec = gas_in_box(4, 5e-4, 1.0, 0.5, 0.7, 5e-8, 2000);
  const Simulation full = run(spec, 2000, false), skip = run(spec, 2000, true);
  EXPECT_TRUE(skip.rotation);
  EXPECT_EQ(state_hash(full.scene), state_hash(skip.scene));
}

// The ledger is bookkeeping only: off, the state is bit-identical, the dissipations are not
// booked, and the inputs and kinetic energy (the divergence test's) still are.
TEST(Skips, LedgerOffIsBitIdentical) {
  SceneSpec spec = gas_in_box(5, 5e-4, 1.0, 0.5, 0.7, 5e-8, 3000);
  for (WallSpec& w : spec.walls)  // walls closing in: boundary work
    for (int k = 0; k < 3; ++k) w.velocity[std::size_t(k)] = 0.5 * w.normal[std::size_t(k)];
  const Simulation on = run(spec, 3000, true);
  spec.output.energy = false;
  const Simulation off = run(spec, 3000, true);
  EXPECT_TRUE(on.ledger.on);
  EXPECT_FALSE(off.ledger.on);
  EXPECT_EQ(state_hash(on.scene), state_hash(off.scene));
  EXPECT_GT(on.ledger.damping, 0.0);
  EXPECT_EQ(off.ledger.damping, 0.0);
  EXPECT_EQ(on.ledger.boundary, off.ledger.boundary);
  EXPECT_EQ(on.ledger.kinetic, off.ledger.kinetic);
  EXPECT_GT(on.ledger.boundary, 0.0);
}

TEST(Skips, EnergyKeyIsReadStrictly) {
  const std::string base =
      "[run]\ndt = 1e-7\n[[material]]\nname = \"m\"\ndensity = 2600.0\nkn = 4e6\nks = 4e6\n"
      "friction = 0.0\n[[ball]]\nmaterial = \"m\"\nposition = [0.0, 0.0, 0.0]\nradius = 1e-3\n"
      "[[stage]]\nname = \"s\"\nkind = \"free\"\nsteps = 1\n";
  EXPECT_TRUE(read_scene_text(base, "a.toml").output.energy);
  EXPECT_FALSE(read_scene_text(base + "[output]\nenergy = false\n", "a.toml").output.energy);
  try {
    read_scene_text(base + "[output]\nenergy = 0\n", "a.toml");
    FAIL() << "energy = 0 was accepted";
  } catch (const SceneError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("a.toml:"), std::string::npos) << m;
    EXPECT_NE(m.find("output.energy"), std::string::npos) << m;
    EXPECT_NE(m.find("true or false"), std::string::npos) << m;
  }
}

TEST(Skips, LedgerOffWritesEmptyEnergyColumns) {
  const std::string dir = std::string(CRUMBLE_BINARY_DIR) + "/test_skips_out";
  std::filesystem::remove_all(dir);
  {
    RunOutput out(dir, std::vector<Wall>{});
    Row r;
    r.stage = "s";
    r.E.on = false;
    r.E.boundary = 1.0;  // not written
    out.history_row(r);
    r.E.on = true;
    out.history_row(r);
  }
  std::ifstream in(dir + "/history.csv");
  std::string header, off, on;
  std::getline(in, header);
  std::getline(in, off);
  std::getline(in, on);
  auto fields = [](const std::string& line) {
    std::vector<std::string> f(1);
    for (char c : line)
      if (c == ',') f.emplace_back();
      else f.back().push_back(c);
    return f;
  };
  const auto h = fields(header), a = fields(off), b = fields(on);
  ASSERT_EQ(h.size(), 27u);  // through E_viscous
  ASSERT_EQ(a.size(), h.size());
  ASSERT_EQ(b.size(), h.size());
  for (std::size_t k = 0; k < h.size(); ++k) {
    const bool energy = k >= 15;  // E_boundary onwards
    EXPECT_EQ(a[k].empty(), energy) << h[k];
    EXPECT_FALSE(b[k].empty()) << h[k];
  }
  EXPECT_EQ(h[15], "E_boundary");
  EXPECT_EQ(b[15], "1");
}
