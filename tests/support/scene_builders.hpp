// Small scenes built in code for the analytic and determinism tests.
#pragma once
#include <cstdint>
#include <random>

#include "input/scene_spec.hpp"

namespace crumble::test {

// A linear material of density 2600 kg/m^3 and ball stiffnesses 4e6 N/m.
inline MaterialSpec linear_material(const char* name, double friction) {
  MaterialSpec m;
  m.name = name;
  m.density = 2600.0;
  m.kn = m.ks = 4.0e6;
  m.friction = friction;
  return m;
}
inline MaterialSpec glass(double friction) { return linear_material("glass", friction); }

inline BallSpec ball(const Array3& x, double r, const Array3& v = {0, 0, 0}) {
  BallSpec b;
  b.material = 0;
  b.position = x;
  b.radius = r;
  b.velocity = v;
  return b;
}

inline WallSpec wall(const std::string& name, const Array3& point, const Array3& normal,
                     double friction) {
  WallSpec w;
  w.name = name;
  w.point = point;
  w.normal = normal;
  w.kn = 4.0e6;
  w.ks = 4.0e6;
  w.friction = friction;
  return w;
}

inline StageSpec free_stage(std::int64_t steps) {
  StageSpec s;
  s.name = "free";
  s.kind = StageKind::free;
  s.steps = steps;
  return s;
}

// The preparation stage of MODEL section 5 at the confining stress: isotropic compression at contact
// friction 0.01 with unbreakable bonds (the remedy for the exo-sphere overlaps, MODEL section 9).
inline StageSpec isotropic_prep_stage(double confining_stress) {
  StageSpec s;
  s.name = "isotropic";
  s.kind = StageKind::isotropic;
  s.confining_stress = confining_stress;
  s.friction = 0.01;
  s.unbreakable_bonds = true;
  return s;
}

// n^3 balls of radius r on a jittered lattice in a closed box of six walls, random velocities
// up to v_max (seeded), so that they collide with each other and with the walls.
inline SceneSpec gas_in_box(int n, double r, double v_max, double friction, double damping,
                            double dt, std::int64_t steps, std::uint64_t seed = 7) {
  SceneSpec s;
  s.path = "<gas_in_box>";
  s.run.dt = dt;
  s.run.local_damping = damping;
  s.materials.push_back(glass(friction));
  std::mt19937_64 rng(seed);
  auto u = [&] { return double(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0; };
  const double spacing = 2.2 * r, L = n * spacing;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Array3 x{(i + 0.5) * spacing + 0.05 * r * u(), (j + 0.5) * spacing + 0.05 * r * u(),
                       (k + 0.5) * spacing + 0.05 * r * u()};
        s.balls.push_back(ball(x, r, {v_max * u(), v_max * u(), v_max * u()}));
      }
  const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  for (int k = 0; k < 6; ++k) {
    Array3 p{0, 0, 0}, nrm{0, 0, 0};
    p[std::size_t(k / 2)] = (k % 2) ? L : 0.0;
    nrm[std::size_t(k / 2)] = (k % 2) ? -1.0 : 1.0;
    s.walls.push_back(wall(names[k], p, nrm, friction));
  }
  s.stages.push_back(free_stage(steps));
  return s;
}

// A specimen of n agglomerates at the paper's number density (edge 30 mm x (n/562)^(1/3)) with
// the paper's materials (the paper's Table 1) and frictionless box walls; no stages.
inline SceneSpec small_specimen_spec(int n, double edge, bool breakable, std::uint64_t seed = 1) {
  SceneSpec s;
  s.path = "<small specimen>";
  s.run.seed = seed;
  s.materials.push_back(linear_material("ball", 0.5));
  s.bond_materials.push_back({"pb", 4e12, 4e12, 1e8, 1e8, 0.5, breakable});
  SpecimenSpec sp;
  sp.box = {edge, edge, edge};
  sp.agglomerates = n;
  sp.void_ratio = 0.429;
  sp.psd.diameter = {2.8e-3, 5.0e-3};
  sp.psd.passing = {0.0, 1.0};
  sp.ball_material = 0;
  sp.bond_material = 0;
  s.specimen = sp;
  s.box_walls = BoxWallsSpec{4e6, 4e6, 0.0};
  return s;
}

// 8 agglomerates at 1 MPa: isotropic compression with unbreakable bonds, then shearing that
// breaks bonds (from about 2% axial strain), with stage friction.
inline SceneSpec crushing_spec(double axial_strain = 0.03) {
  SceneSpec s = small_specimen_spec(8, 7.3e-3, true, 5);
  StageSpec iso = isotropic_prep_stage(1.0e6);
  iso.unbalanced_ratio = 1e-2;  // a looser equilibrium than the paper's: a shorter test
  StageSpec shear;
  shear.name = "shear";
  shear.kind = StageKind::triaxial;
  shear.confining_stress = 1.0e6;
  shear.friction = 0.6;
  shear.platen_velocity = 0.2;  // m/s: fast, so that bonds break within a short test
  shear.axial_strain = axial_strain;
  s.stages = {iso, shear};
  return s;
}

}  // namespace crumble::test
