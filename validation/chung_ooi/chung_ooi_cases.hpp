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
#include "physics/contact_hertz_mindlin.hpp"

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
constexpr Material kAlAlloy{"Al alloy", 7.0e10, 0.33, 2700.0};  // tests 4, 6, 7, 8
constexpr Material kSteel{"steel", 2.08e11, 0.30, 7850.0};             // test 5
constexpr Material kPolyethylene{"polyethylene", 1.0e9, 0.40, 1400.0};  // test 5
constexpr Material kNylon{"nylon", 2.5e9, 0.40, 1000.0};               // tests 6, 8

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

// Test 5: a sphere, R = 10 um, hits a rigid plane at v_n = 5 m/s with the tangential velocity
// v_t = x mu v_n (x = V_t / (mu V_n), the paper's normalised incident angle), mu = 0.3, elastic
// (no dashpot), dt = 1/2000 of Hertz's contact time. The sphere moves along +x; its contact point
// (arm -R z) moves at u_x - R w_y.
struct Test5 {
  double x;        // V_t / (mu V_n), the normalised incident angle
  double e;        // normal ratio v_n' / v_n
  double recoil;   // V_s' / (mu V_n'): the contact point's tangential velocity after, normalised
  double spin;     // R w' / (mu V_n), w' counted positive when it moves the contact point along +x
  double overlap;  // m, Hertz's largest overlap (closed form)
};
inline Test5 run_test5(const Material& m, double x) {
  const double R = 1e-5, vn = 5.0, mu = 0.3, vt = x * mu * vn;
  const HertzImpact h = hertz_impact(m.E / (1.0 - m.nu * m.nu), R, sphere_mass(m, R), vn);
  SceneSpec spec = impact_scene(material(m, mu), {ball({0, 0, R}, R, {vt, 0, -vn})}, h.duration / 2000.0);
  spec.walls = {rigid_floor(mu, std::nullopt)};
  const Seen seen = run_impact(build_simulation(spec), true, 20000);
  const Vec3& u = seen.sim.scene.v[0];
  const Vec3& w = seen.sim.scene.w[0];
  return {x, u.z() / vn, (u.x() - R * w.y()) / (mu * u.z()), -R * w.y() / (mu * vn), h.overlap};
}

// Test 8: sphere 1 (R = 0.1 m, at the origin) moves along +x at v_n = 0.2 m/s, spinning about z at
// w so that its surface at the contact moves along +y at V_s = R w = v_n tan(theta), and hits
// sphere 2 (R = 0.5 m, 1000 times as dense, at rest); mu = 0.4, e = 0.5, the dashpots without
// tension (as test 6). Case A: sphere 2 also 1000 times as stiff (E; nu as sphere 1); case B:
// sphere 2 of sphere 1's elastic constants. dt = 1/2000 of Hertz's contact time.
struct Test8 {
  double x;           // 3.5 mu (1 + e) v_n / V_s
  double e;           // normal ratio: separation speed / v_n
  double beta;        // -V_s' / V_s, V_s' the contact points' relative tangential velocity after
  double recoil_tan;  // V_s' / V_n': tangent of the contact point's recoil angle
};
inline Test8 run_test8(const Material& m, bool case_a, double theta_deg) {
  const double R1 = 0.1, R2 = 0.5, vn = 0.2, mu = 0.4, e_in = 0.5;
  const double Vs = vn * std::tan(theta_deg * std::numbers::pi / 180.0);
  const Material m2{m.name, case_a ? 1000.0 * m.E : m.E, m.nu, 1000.0 * m.rho};
  const double m1 = sphere_mass(m, R1), mass2 = sphere_mass(m2, R2);
  const HertzImpact h = hertz_impact(effective_young_modulus(m.E, m.nu, m2.E, m2.nu), effective_radius(R1, R2),
                                     m1 * mass2 / (m1 + mass2), vn);
  MaterialSpec second = material(m2, mu, e_in, true);
  second.name = "m2";
  BallSpec b2 = ball({R1 + R2, 0, 0}, R2, {0, 0, 0});
  b2.material = 1;
  SceneSpec spec = impact_scene(material(m, mu, e_in, true), {ball({0, 0, 0}, R1, {vn, 0, 0}, {0, 0, Vs / R1}), b2},
                                h.duration / 2000.0);
  spec.materials.push_back(second);
  const Seen seen = run_impact(build_simulation(spec), false, 20000);
  const Scene& s = seen.sim.scene;
  // The contact points: +R1 x on sphere 1, -R2 x on sphere 2; w x (R x) = R w_z y.
  const double Vs_after = (s.v[0].y() + R1 * s.w[0].z()) - (s.v[1].y() - R2 * s.w[1].z());
  const double Vn_after = s.v[1].x() - s.v[0].x();
  const double e = Vn_after / vn;
  return {3.5 * mu * (1.0 + e) * vn / Vs, e, -Vs_after / Vs, Vs_after / Vn_after};
}

}  // namespace crumble::chung_ooi
