// Analytic verification cases of the foundation (validation/README.md has the table): each
// compares a run of the engine with a closed-form result.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "engine/scene_build.hpp"
#include "io/scene_toml.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;
using namespace crumble::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
double ball_mass(double r) { return 2600.0 * 4.0 / 3.0 * kPi * r * r * r; }

// Prints one row of the validation table, so the ctest log carries the observed numbers.
void report(const char* quantity, double expected, double observed, double tol) {
  std::printf("VALIDATION | %s | expected %.9g | observed %.9g | rel. error %.3g | tolerance %.3g\n",
              quantity, expected, observed, std::abs(observed - expected) / std::abs(expected), tol);
}

}  // namespace

// Two equal balls meet head-on (scenes/two_ball_impact.toml, the example scene as it is).
TEST(Analytic, HeadOnImpact) {
  const SceneSpec spec = read_scene(CRUMBLE_SOURCE_DIR "/scenes/two_ball_impact.toml");
  Simulation sim = build_simulation(spec);
  const double m_eff = ball_mass(1e-3) / 2.0, Kn = 2.0e6, v_rel = 0.2;
  const double T_expected = kPi * std::sqrt(m_eff / Kn);        // contact duration, s
  const double overlap_expected = v_rel * std::sqrt(m_eff / Kn);  // largest overlap, m
  const std::int64_t steps = std::llround(*spec.stages[0].duration / *spec.run.dt);
  std::int64_t in_contact = 0;
  double overlap_max = 0.0;
  for (std::int64_t n = 0; n < steps; ++n) {
    step(sim);
    const Scene& s = sim.scene;
    const double Un = s.r[0] + s.r[1] - (s.x[1] - s.x[0]).norm();
    if (s.pairs.size() == 1 && s.pairs[0].state.active) ++in_contact;
    overlap_max = std::max(overlap_max, Un);
  }
  const double dt = sim.scene.dt;
  const double T = double(in_contact) * dt;
  // Contact starts and ends within one step each: the duration is known to 2 dt.
  const double tol_T = 2.0 * dt / T_expected;
  report("impact: contact duration pi sqrt(m*/Kn) [s]", T_expected, T, tol_T);
  EXPECT_NEAR(T, T_expected, 2.0 * dt);
  // Positions are sampled every dt around a peak of curvature omega^2 overlap, and leapfrog's
  // frequency error is (omega dt)^2/24: both under 1e-4 here (omega dt = 0.006).
  report("impact: largest overlap v sqrt(m*/Kn) [m]", overlap_expected, overlap_max, 1e-4);
  EXPECT_NEAR(overlap_max, overlap_expected, 1e-4 * overlap_expected);
  // No damping, no friction: the balls leave at their incoming speed, up to the work error of
  // switching the spring on and off inside a step, O((omega dt)^2) = 4e-5.
  const double v_out = sim.scene.v[1].x();
  report("impact: rebound speed [m/s]", 0.1, v_out, 1e-4);
  EXPECT_NEAR(v_out, 0.1, 1e-4 * 0.1);
  EXPECT_NEAR(sim.scene.v[0].x(), -0.1, 1e-4 * 0.1);
}

// A ball dropped onto a wall under gravity comes to rest at the overlap m g / Kn.
TEST(Analytic, BallComesToRestOnWall) {
  SceneSpec spec;
  spec.path = "<drop>";
  const double r = 1e-3;
  spec.run.dt = 1e-7;
  spec.run.gravity = {0, 0, -9.81};
  spec.run.local_damping = 0.7;
  spec.materials.push_back(glass(0.5));
  spec.balls.push_back(ball({0, 0, r + 1e-5}, r));  // dropped from 10 um above the wall
  spec.walls.push_back(wall("floor", {0, 0, 0}, {0, 0, 1}, 0.5));
  spec.stages.push_back(free_stage(100000));
  Simulation sim = build_simulation(spec);
  for (int n = 0; n < 100000; ++n) step(sim);
  const double expected = ball_mass(r) * 9.81 / in_series(4e6, 4e6);
  const double overlap = r - sim.scene.x[0].z();
  // At rest the spring balances the weight exactly; what is left is the decayed oscillation
  // (local damping 0.7 removes most of it each half cycle; 300 cycles here): 1e-6 relative.
  report("drop: resting overlap m g / Kn [m]", expected, overlap, 1e-6);
  EXPECT_NEAR(overlap, expected, 1e-6 * expected);
}

// Density scaling s (MODEL (1), (2)) multiplies the integrated inertia, not the weight: a free
// ball under gravity and a constant applied moment, undamped, gains v = -n dt g / s and
// w = n dt M_a / (s I) in n steps; its critical time step (MODEL (7)) is sqrt(s) times the
// unscaled one; and the ledger books the work of both loads as the kinetic energy of the
// scaled inertia, MODEL (49) with s m and s I.
TEST(Analytic, DensityScalingScalesTheInertiaNotTheLoads) {
  const double r = 1e-3, g = 9.81, scale = 10.0, Ma = 1e-9, dt = 1e-6;  // m, m/s^2, -, N m, s
  const std::int64_t n = 1000;
  auto spec_with = [&](double s) {
    SceneSpec spec;
    spec.path = "<scaled>";
    spec.run.dt = dt;
    spec.run.gravity = {0, 0, -g};
    spec.run.local_damping = 0.0;
    spec.run.density_scaling = s;
    spec.materials.push_back(glass(0.5));
    BallSpec b = ball({0, 0, 0}, r);
    b.moment = {0, 0, Ma};
    spec.balls.push_back(b);
    spec.stages.push_back(free_stage(n));
    return spec;
  };
  Simulation sim = build_simulation(spec_with(scale));
  const Simulation plain = build_simulation(spec_with(1.0));
  // One square root of s m / k against one of m / k: a few ulp.
  EXPECT_NEAR(critical_time_step(sim.scene) / critical_time_step(plain.scene), std::sqrt(scale), 1e-15 * std::sqrt(scale));
  for (std::int64_t k = 0; k < n; ++k) step(sim);
  const double m = ball_mass(r), I = 0.4 * m * r * r;
  const double v = -double(n) * dt * g / scale, w = double(n) * dt * Ma / (scale * I);
  // n additions of one increment: n roundings of the running sum, under 1e-12 of it at n = 1000.
  report("density scaling: v after n steps, -n dt g / s [m/s]", v, sim.scene.v[0].z(), 1e-12);
  EXPECT_NEAR(sim.scene.v[0].z(), v, 1e-12 * std::abs(v));
  report("density scaling: w after n steps, n dt M_a / (s I) [rad/s]", w, sim.scene.w[0].z(), 1e-12);
  EXPECT_NEAR(sim.scene.w[0].z(), w, 1e-12 * w);
  // The ledger stands at step n - 1, where MODEL (49) pairs the half-step velocities
  // (n - 1) dt a and n dt a.
  const double back = double(n - 1) / double(n);
  const double kinetic = 0.5 * scale * m * v * (back * v) + 0.5 * scale * I * w * (back * w);
  std::printf("density scaling: body work %.12g J, kinetic %.12g J (expected %.12g), residual %.3g J\n",
              sim.ledger.body, sim.ledger.kinetic, kinetic, sim.ledger.residual());
  // Sums of n terms each a few roundings off (above): 1e-12 of the energy.
  EXPECT_NEAR(sim.ledger.kinetic, kinetic, 1e-12 * kinetic);
  // MODEL (50): with no springs the books close exactly, up to the same rounding.
  EXPECT_NEAR(sim.ledger.residual(), 0.0, 1e-12 * kinetic);
}

// A ball launched sliding without spin on a frictional wall starts rolling at 5/7 of its speed.
TEST(Analytic, SlidingBallRollsAtFiveSevenths) {
  SceneSpec spec;
  spec.path = "<slide>";
  const double r = 1e-3, v0 = 0.1, mu = 0.5, g = 9.81;
  spec.run.dt = 1e-7;
  spec.run.gravity = {0, 0, -g};
  spec.run.local_damping = 0.0;
  spec.materials.push_back(glass(mu));
  const double rest = ball_mass(r) * g / in_series(4e6, 4e6);
  spec.balls.push_back(ball({0, 0, r - rest}, r, {v0, 0, 0}));  // at its static overlap
  spec.walls.push_back(wall("floor", {0, 0, 0}, {0, 0, 1}, mu));
  const double t_roll = 2.0 * v0 / (7.0 * mu * g);  // s, when sliding stops
  const std::int64_t steps = std::llround(2.0 * t_roll / 1e-7);
  spec.stages.push_back(free_stage(steps));
  Simulation sim = build_simulation(spec);
  double v_sum = 0.0;
  std::int64_t samples = 0;
  for (std::int64_t n = 0; n < steps; ++n) {
    step(sim);
    if (n > 3 * steps / 4) { v_sum += sim.scene.v[0].x(); ++samples; }
  }
  const double v_roll = v_sum / double(samples);
  // Rolling leaves the shear spring oscillating with an amplitude of mu g / omega_s ~ 1e-5 m/s
  // (1.6e-4 of the speed); the mean over many cycles is closer: 1e-3 is a safe bound.
  report("slide: rolling speed 5/7 v0 [m/s]", 5.0 / 7.0 * v0, v_roll, 1e-3);
  EXPECT_NEAR(v_roll, 5.0 / 7.0 * v0, 1e-3 * 5.0 / 7.0 * v0);
  // Rolling without slip: v = w x r, up to the same oscillation seen at one instant: it moves v by
  // 1.6e-4 v0 and w r by 5/2 of that (I = 2/5 m r^2), so |v - w r| <= 5.6e-4 v0; 2e-3 bounds it.
  EXPECT_NEAR(sim.scene.w[0].y() * r, sim.scene.v[0].x(), 2e-3 * v0);
}

// Without damping, kinetic + strain energy (+ friction dissipation) is conserved; the error of
// leapfrog with trapezoidal booking falls at second order in dt. Each contact that starts or
// ends inside a step leaves an error ~ Kn (v dt)^2 times a factor set by where in the step it
// happened, so a single collision scatters around the dt^2 law; the measure is the mean
// |residual| after an ensemble of 64 seeded oblique collisions (random phase, size ratio and
// impact parameter), which averages those factors out.
double collision_ensemble_error(double dt, double friction) {
  std::mt19937_64 rng(3);
  auto u = [&] { return double(rng() >> 11) * 0x1.0p-53; };
  double sum = 0.0;
  const int cases = 64;
  for (int k = 0; k < cases; ++k) {
    const double r = 5e-4, v = 0.5, r2 = r * (0.8 + 0.4 * u());
    const double gap = 1e-6 + u() * 2.0 * v * dt, b = 0.8 * r * u();
    SceneSpec s;
    s.path = "<collision>";
    s.run.dt = dt;
    s.run.local_damping = 0.0;
    s.materials.push_back(glass(friction));
    s.balls.push_back(ball({0, 0, 0}, r, {v, 0, 0}));
    s.balls.push_back(ball({r + r2 + gap, b, 0}, r2, {-v, 0, 0}));
    const std::int64_t steps = std::llround(3e-5 / dt);  // the contact lasts ~4e-6 s
    s.stages.push_back(free_stage(steps));
    Simulation sim = build_simulation(s);
    double K0 = 0.0;
    for (std::int64_t n = 0; n < steps; ++n) {
      if (n == 0) sim.restart_ledger = true;
      step(sim);
      if (n == 0) K0 = sim.ledger.kinetic;
    }
    refresh_stored_energy(sim);
    sum += std::abs(sim.ledger.residual()) / K0;
  }
  return sum / cases;
}

TEST(Analytic, EnergyErrorFallsAtSecondOrder) {
  for (double friction : {0.0, 0.5}) {
    double err[5];
    for (int level = 0; level < 5; ++level) {
      const double dt = 4e-8 / double(1 << level);
      err[level] = collision_ensemble_error(dt, friction);
      std::printf("VALIDATION | energy: mu %.1f, dt %.3g s, mean |residual| / E_k %.4g%s\n", friction,
                  dt, err[level], level ? "" : " (omega dt = 0.07)");
    }
    for (int k = 0; k < 4; ++k) {
      const double order = std::log2(err[k] / err[k + 1]);
      std::printf("VALIDATION | energy: mu %.1f, order between dt levels %d and %d: %.3f\n", friction, k, k + 1, order);
      // Second order; averaged over 64 phases the measured orders lie in 1.87-2.20 here, and
      // the band 1.7-2.3 still fails a first- or third-order scheme.
      EXPECT_GT(order, 1.7);
      EXPECT_LT(order, 2.3);
    }
    // And small in size, not only in order: (omega dt)^2 / 5 = 1e-3 at the coarsest step, omega dt
    // = 0.07 (measured 2.9e-4); an error of first order, omega dt / 5 = 1.4e-2, would fail.
    EXPECT_LT(err[0], 1e-3);
  }
}

// Linear springs with dashpots (MODEL (62)): a free impact rebounds with the coefficient of
// restitution e, exactly for the continuous spring-dashpot; the leapfrog's dashpot, driven by
// the half-step velocity, shifts it by O(dt/t_c): within 2e-3 at 600 steps per contact.
// Ball on ball (e of the material) and ball on a wall (the smaller of the ball's and the
// wall's e, here the wall's).
TEST(Analytic, LinearDashpotsReboundWithTheRestitution) {
  for (double e : {0.3, 0.7}) {
    for (bool on_wall : {false, true}) {
      SceneSpec s;
      s.path = "<dashpot impact>";
      s.run.local_damping = 0.0;
      MaterialSpec m = linear_material("glass", 0.0);
      m.restitution = on_wall ? 0.9 : e;
      s.materials = {m};
      const double r = 1e-3, v = 0.1;
      const double m_eff = on_wall ? ball_mass(r) : ball_mass(r) / 2.0;
      const double Kn = in_series(4e6, 4e6);  // N/m, ball and ball or ball and wall (kn 4e6 each)
      s.run.dt = kPi * std::sqrt(m_eff / Kn) / 600.0;
      if (on_wall) {
        s.balls = {ball({0, 0, r}, r, {0, 0, -v})};
        WallSpec w = wall("floor", {0, 0, 0}, {0, 0, 1}, 0.0);
        w.restitution = e;
        s.walls = {w};
      } else {
        s.balls = {ball({0, 0, 0}, r, {v, 0, 0}), ball({2 * r, 0, 0}, r, {-v, 0, 0})};
      }
      s.stages = {free_stage(3000)};
      Simulation sim = build_simulation(s);
      for (int n = 0; n < 3000; ++n) step(sim);
      const double e_out = on_wall ? sim.scene.v[0].z() / v : sim.scene.v[1].x() / v;
      report(on_wall ? "linear dashpot, ball on wall: rebound ratio" : "linear dashpot, two balls: rebound ratio", e,
             e_out, 2e-3 / e);
      EXPECT_NEAR(e_out, e, 2e-3) << "e = " << e << (on_wall ? " on the wall" : " ball on ball");
    }
  }
}

// A pair's dashpots keep from pulling when either body says so: the wall's no_tension reaches
// the ball-wall law, and the pair takes the smaller restitution (here the ball's).
TEST(Analytic, WallNoTensionAndTheSmallerRestitutionReachTheLaw) {
  SceneSpec s;
  s.path = "<wall law>";
  s.run.dt = 1e-7;
  MaterialSpec m = linear_material("glass", 0.0);
  m.restitution = 0.4;
  s.materials = {m};
  s.balls = {ball({0, 0, 1e-3}, 1e-3)};
  WallSpec w = wall("floor", {0, 0, 0}, {0, 0, 1}, 0.0);
  w.restitution = 0.8;
  w.no_tension = true;
  s.walls = {w};
  s.stages = {free_stage(1)};
  const Simulation sim = build_simulation(s);
  ASSERT_EQ(sim.scene.contact_laws.size(), 2u);  // ball-ball, ball-wall
  EXPECT_FALSE(sim.scene.contact_laws[0].no_tension);
  EXPECT_TRUE(sim.scene.contact_laws[1].no_tension);
  EXPECT_EQ(sim.scene.contact_laws[1].zeta, damping_ratio(0.4));
}
