// Convergence order of the energy ledger's residual (MODEL (56)), one mechanism at a time.
// Each scene isolates one way a long-lived interaction can leave energy unbooked: a bonded pair
// that rotates while it vibrates (bond normal, shear, twist and bending springs on a turning
// plane), a ball rolling off a fixed ball (a frictional contact whose plane turns, no slip),
// slip on a wall, a moving wall, and local damping. The residual after a fixed physical time is
// measured at dt, dt/2, dt/4; its order is log2 of the ratio of successive residuals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "engine/scene_build.hpp"
#include "protocol/stages.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;
using namespace crumble::test;

namespace {

constexpr double r = 5e-4;  // m, every ball

// Residual (J) after `duration` seconds of a free stage of the scene at time step dt.
double residual_after(SceneSpec s, double dt, double duration, double* scale = nullptr) {
  s.run.dt = dt;
  s.stages = {free_stage(std::llround(duration / dt))};
  s.output.history_every = 1 << 30;
  Simulation sim = build_simulation(s);
  run_stages(sim, s, {});
  refresh_stored_energy(sim);
  if (scale) *scale = std::abs(sim.ledger.boundary) + std::abs(sim.ledger.body) + sim.ledger.kinetic0 +
                      sim.ledger.bond0 + sim.ledger.strain0;
  return sim.ledger.residual();
}

// Orders between successive halvings of dt, printed with the residuals.
std::vector<double> orders(const char* name, const SceneSpec& s, double dt0, double duration,
                           int levels) {
  std::vector<double> res(std::size_t(levels), 0.0), out;
  double scale = 0.0;
  for (int k = 0; k < levels; ++k) res[std::size_t(k)] = residual_after(s, dt0 / double(1 << k), duration, &scale);
  std::printf("%-34s residual / energy scale:", name);
  for (double v : res) std::printf(" %+.3e", v / scale);
  std::printf("  orders:");
  for (int k = 0; k + 1 < levels; ++k) {
    out.push_back(std::log2(std::abs(res[std::size_t(k)] / res[std::size_t(k + 1)])));
    std::printf(" %.2f", out.back());
  }
  std::printf("\n");
  return out;
}

BondMaterialSpec paper_bond() { return {"pb", 4e12, 4e12, 1e8, 1e8, 0.5, false}; }

// Two bonded balls 1 um apart (no contact) turning at Omega about z about their centre while
// every bond mode vibrates (perturbations of velocity and spin on both balls).
SceneSpec rotating_bonded_pair(double damping) {
  SceneSpec s;
  s.path = "<rotating bonded pair>";
  s.run.local_damping = damping;
  s.materials.push_back(glass(0.5));
  s.bond_materials.push_back(paper_bond());
  const double L = 2.0 * r + 1e-6, Omega = 2000.0;  // m, rad/s
  BallSpec a = ball({-L / 2, 0, 0}, r, {0.03, -Omega * L / 2 + 0.02, -0.01});
  BallSpec b = ball({L / 2, 0, 0}, r, {-0.02, Omega * L / 2 - 0.03, 0.02});
  a.angular_velocity = {300.0, -200.0, Omega + 400.0};
  b.angular_velocity = {-100.0, 500.0, Omega - 300.0};
  s.balls = {a, b};
  s.bonds.push_back({0, 1, 0, 0});
  return s;
}

// A ball rolling off the top of a fixed ball under gravity (no slip at mu = 5, the
// incremental shear spring of MODEL (15)-(17) on a turning plane); starts 0.2 rad from the top at rest.
SceneSpec rolling_off_fixed_ball(double friction, double spin = 0.0) {
  SceneSpec s;
  s.path = "<rolling off>";
  s.run.local_damping = 0.0;
  s.run.gravity = {0, 0, -1e4};
  s.materials.push_back(glass(friction));
  const double L = 2.0 * r - 6.8e-9, th = 0.2;  // m: overlap m g / Kn at the top
  BallSpec fixed = ball({0, 0, 0}, r);
  fixed.fixed = Fixity::both;
  BallSpec top = ball({L * std::sin(th), 0, L * std::cos(th)}, r);
  top.angular_velocity = {spin * std::sin(th), 0.0, spin * std::cos(th)};  // about the normal
  s.balls = {fixed, top};
  return s;
}

// A ball on a floor under gravity: sliding with its rotation held (slip only), or dragged by a
// floor moving in x (a moving wall: slip, then rolling along).
SceneSpec ball_on_floor(bool hold_rotation, const Array3& v_ball, const Array3& v_floor, double friction) {
  SceneSpec s;
  s.path = "<ball on floor>";
  s.run.local_damping = 0.0;
  s.run.gravity = {0, 0, -1e4};
  s.materials.push_back(glass(friction));
  BallSpec b = ball({0, 0, r - 6.8e-9}, r, v_ball);  // overlap m g / Kn
  b.angular_velocity = {0.0, 0.0, 2000.0};  // a spin about the normal: the twist of MODEL (14)
  if (hold_rotation) { b.fixed = Fixity::rotation; b.angular_velocity = {0, 0, 0}; }
  s.balls = {b};
  WallSpec floor = wall("floor", {0, 0, 0}, {0, 0, 1}, friction);
  floor.velocity = v_floor;
  s.walls = {floor};
  return s;
}

}  // namespace

// Before the increments were resolved on the mid-step frame the bonded pair fell at first
// order (orders 1.00, 1.00, 1.00; damped 1.07, 0.98, 1.00) and so did the spinning ball rolling
// off (1.00, 1.00, 1.00); the rest were already second order or exact.
TEST(LedgerOrder, LongLivedTurningBondsAndContactsAreSecondOrder) {
  const struct { const char* name; SceneSpec scene; double duration; } cases[] = {
      {"bonded pair rotating, no damping", rotating_bonded_pair(0.0), 5e-4},
      {"bonded pair rotating, damping 0.7", rotating_bonded_pair(0.7), 5e-4},
      {"rolling off a ball, mu 5", rolling_off_fixed_ball(5.0), 8e-4},
      {"rolling off a ball spinning, mu 5", rolling_off_fixed_ball(5.0, 3000.0), 8e-4},
      {"sliding off a ball, mu 0.05", rolling_off_fixed_ball(0.05), 8e-4},
  };
  for (const auto& c : cases)
    for (double order : orders(c.name, c.scene, 1e-7, c.duration, 3))
      // Second order: measured 1.98-3.45 here (the bonded pair's residual is near its
      // third-order floor at dt 1e-7); 1.7 still fails a first-order residual.
      EXPECT_GT(order, 1.7) << c.name;
}

// Slip on a plane that does not turn, and a moving wall dragging a spinning ball: the ledger
// closes to rounding at every dt (relative 1e-11: a few thousand steps of ulp-sized roundings,
// measured up to 6e-13; the end-of-step frame left 6e-9 on the moving floor).
TEST(LedgerOrder, SlipAndMovingWallCloseToRounding) {
  const struct { const char* name; SceneSpec scene; double duration; } cases[] = {
      {"sliding on floor, rotation held", ball_on_floor(true, {0.5, 0.2, 0}, {0, 0, 0}, 0.3), 1e-4},
      {"moving floor drags a spinning ball", ball_on_floor(false, {0, 0, 0}, {0.3, 0.1, 0}, 0.3), 3e-4},
  };
  for (const auto& c : cases)
    for (double dt : {1e-7, 2.5e-8}) {
      double scale = 0.0;
      const double res = residual_after(c.scene, dt, c.duration, &scale);
      std::printf("%-34s dt %.3g s: residual / energy scale %+.3e\n", c.name, dt, res / scale);
      EXPECT_LE(std::abs(res), 1e-11 * scale) << c.name;
    }
}

// A servo-like wall: the floor's velocity is set anew between compute_forces and advance at
// every step (as servo_walls does), here a seeded random walk along its normal, under a ball
// pressed by gravity that slides and spins on it. The wall's work is booked with the velocity that moved it over
// [n-1, n], so the ledger closes to rounding (relative 1e-11 as above) whatever the velocity does.
TEST(LedgerOrder, WallWhoseVelocityChangesEveryStepClosesToRounding) {
  SceneSpec spec = ball_on_floor(false, {0.05, 0, 0}, {0, 0, 0}, 0.3);
  spec.run.dt = 1e-7;
  spec.stages = {free_stage(1)};
  Simulation sim = build_simulation(spec);
  run_stages(sim, spec, {});  // one step: the ledger restarts at its end
  std::mt19937_64 rng(5);
  auto u = [&] { return double(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0; };
  Vec3 v = Vec3::Zero();
  for (int n = 0; n < 3000; ++n) {
    update_neighbors(sim);
    compute_forces(sim);
    v.z() += 2e-7 * u();  // m/s, along the normal as a servo moves: a few nm of the 6.8 nm overlap
    sim.scene.walls[0].velocity = v;
    advance(sim);
  }
  refresh_stored_energy(sim);
  const EnergyLedger& E = sim.ledger;
  const double scale = std::abs(E.boundary) + std::abs(E.body) + E.kinetic0 + E.strain0;
  std::printf("floor with a new velocity every step: E_boundary %+.3e J, residual / scale %+.3e\n",
              E.boundary, E.residual() / scale);
  EXPECT_NE(E.boundary, 0.0);
  EXPECT_LE(std::abs(E.residual()), 1e-11 * scale);
}
