// The setups of Chung and Ooi's impact benchmarks ("Benchmark tests for verifying discrete
// element modelling codes at particle impact level", Granular Matter 13, 2011): their materials,
// one- and two-ball scenes with the Hertz-Mindlin contact, Hertz's closed form, and a driver
// that steps an impact until the bodies part. Used by test_chung_ooi and chung_ooi_curves.
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "engine/scene_build.hpp"
#include "oracle/hertz_impact.hpp"

namespace crumble::chung_ooi {

struct Material {
  const char* name;
  double E, nu, rho;  // Pa, -, kg/m^3
};
// The materials of the tests (the paper's Table 2, as the public implementations list them).
constexpr Material kGlass{"glass", 4.8e10, 0.20, 2800.0};
constexpr Material kLimestone{"limestone", 2.0e10, 0.25, 2500.0};
constexpr Material kAlAlloy2{"Al alloy", 7.0e10, 0.30, 2699.0};  // test 2
constexpr Material kMgAlloy{"Mg alloy", 4.0e10, 0.35, 1800.0};
constexpr Material kAlOxide{"Al oxide", 3.8e11, 0.23, 4000.0};
constexpr Material kCastIron{"cast iron", 1.0e11, 0.25, 7000.0};
constexpr Material kAlAlloy{"Al alloy", 7.0e10, 0.33, 2700.0};  // tests 4, 6, 7


// kg, the mass of a sphere of radius R (m) of material m.
inline double sphere_mass(const Material& m, double R) { return m.rho * 4.0 / 3.0 * std::numbers::pi * R * R * R; }

inline MaterialSpec material(const Material& m, double friction, std::optional<double> e = std::nullopt,
                      bool no_tension = false) {
  MaterialSpec s;
  s.name = "m";
  s.density = m.rho;
  s.contact = ContactLawSpec::hertz_mindlin;
  s.young_modulus = m.E;
  s.poisson_ratio = m.nu;
  s.friction = friction;
  s.restitution = e;
  s.no_tension = no_tension;
  return s;
}

inline BallSpec ball(const std::array<double, 3>& x, double R, const std::array<double, 3>& v,
              const std::array<double, 3>& w = {0, 0, 0}) {
  BallSpec b;
  b.material = 0;
  b.position = x;
  b.radius = R;
  b.velocity = v;
  b.angular_velocity = w;
  return b;
}

// A free scene without local damping or gravity, run with dt = (Hertz contact time)/steps.
inline SceneSpec impact_scene(const MaterialSpec& m, std::vector<BallSpec> balls, double dt) {
  SceneSpec s;
  s.path = "chung_ooi";
  s.run.dt = dt;
  s.run.local_damping = 0.0;
  s.materials = {m};
  s.balls = std::move(balls);
  StageSpec st;
  st.name = "impact";
  st.steps = 1;
  s.stages = {st};
  s.output.energy = true;
  return s;
}

// The rigid plane z = 0 (a wall of E = inf: E* = E/(1 - nu^2), G* = G/(2 - nu)).
inline WallSpec rigid_floor(double friction, std::optional<double> e) {
  WallSpec w;
  w.name = "floor";
  w.point = {0, 0, 0};
  w.normal = {0, 0, 1};
  w.young_modulus = std::numeric_limits<double>::infinity();
  w.poisson_ratio = 0.0;
  w.friction = friction;
  w.restitution = e;
  return w;
}

// Steps until the bodies part (no contact after having touched) and returns what was seen.
struct Seen {
  double overlap = 0.0, force = 0.0, duration = 0.0;  // m, N, s (largest overlap and force)
  Simulation sim;
};
// `each` (optional) sees every step in contact: time (s), overlap (m), normal force (N).
inline Seen run_impact(Simulation sim, bool wall, std::int64_t max_steps,
                       const std::function<void(double, double, double)>& each = {}) {
  Seen out;
  bool touched = false;
  std::int64_t steps_in_contact = 0;
  for (std::int64_t n = 0; n < max_steps; ++n) {
    step(sim);
    const Scene& s = sim.scene;
    const bool touching = wall ? s.walls[0].contacts > 0 : (!s.pairs.empty() && s.pairs[0].state.active);
    if (touching) {
      touched = true;
      ++steps_in_contact;
      const double Un = wall ? s.wall_pair_extra[0].Un : s.pair_extra[0].Un;
      const double F = wall ? s.walls[0].force.norm() : s.pairs[0].state.Fn;
      out.overlap = std::max(out.overlap, Un);
      out.force = std::max(out.force, F);
      if (each) each(s.time, Un, F);
    } else if (touched) {
      break;
    }
  }
  out.duration = double(steps_in_contact) * sim.scene.dt;
  out.sim = std::move(sim);
  return out;
}

}  // namespace crumble::chung_ooi
