// chung_ooi_curves OUTDIR: the sweeps behind Chung and Ooi's figures, written as CSV files for
// validation/chung_ooi/figures.py: the force against time of tests 1 and 2, the rebound ratio
// against the input restitution of test 3, tests 4, 6 and 8 over the incident angles 5-85
// degrees and test 5 over V_t/(mu V_n) = 0-20, the micro-slip ranges included (where the
// paper compares with its codes and FEM: figures.py sets crumble beside its digitised curves,
// paper_curves.csv). The setups are those of test_chung_ooi.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include "chung_ooi_cases.hpp"

using namespace crumble;
using namespace crumble::chung_ooi;

namespace {

std::FILE* open(const std::string& path, const char* header) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  std::fprintf(f, "%s\n", header);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: chung_ooi_curves OUTDIR (an existing folder)\n");
    return 2;
  }
  const std::string dir = argv[1];
  try {
    // Tests 1 and 2: normal force against time (s from the first contact step), with Hertz's
    // closed-form peak and duration for the figure's reference.
    std::FILE* f = open(dir + "/force_time.csv", "test,material,t,overlap,force,hertz_force,hertz_duration");
    for (const Material& m : {kGlass, kLimestone}) {
      const double R = 0.010, v = 10.0, E_star = m.E / (2.0 * (1.0 - m.nu * m.nu));
      const HertzImpact h = hertz_impact(E_star, R / 2, sphere_mass(m, R) / 2, 2 * v);
      const SceneSpec spec = impact_scene(material(m, 0.35), {ball({0, 0, 0}, R, {v, 0, 0}), ball({2 * R, 0, 0}, R, {-v, 0, 0})},
                                          h.duration / 2000.0);
      run_impact(build_simulation(spec), false, 10000, [&](double t, double Un, double F) {
        std::fprintf(f, "1,%s,%.9g,%.9g,%.9g,%.9g,%.9g\n", m.name, t, Un, F, h.force, h.duration);
      });
    }
    for (const Material& m : {kAlAlloy2, kMgAlloy}) {
      const double R = 0.1, v = 0.2;
      const HertzImpact h = hertz_impact(m.E / (1.0 - m.nu * m.nu), R, sphere_mass(m, R), v);
      SceneSpec spec = impact_scene(material(m, 0.0), {ball({0, 0, R}, R, {0, 0, -v})}, h.duration / 2000.0);
      spec.walls = {rigid_floor(0.0, std::nullopt)};
      run_impact(build_simulation(spec), true, 10000, [&](double t, double Un, double F) {
        std::fprintf(f, "2,%s,%.9g,%.9g,%.9g,%.9g,%.9g\n", m.name, t, Un, F, h.force, h.duration);
      });
    }
    std::fclose(f);

    // Test 3: rebound ratio against the input coefficient of restitution.
    f = open(dir + "/restitution.csv", "material,e_in,e_out");
    for (const Material& m : {kAlOxide, kCastIron})
      for (int k = 1; k <= 20; ++k) {
        const double e = 0.05 * k, R = 0.0025, v = 3.9;
        const HertzImpact h = hertz_impact(m.E / (1.0 - m.nu * m.nu), R, sphere_mass(m, R), v);
        SceneSpec spec = impact_scene(material(m, 0.0, e), {ball({0, 0, R}, R, {0, 0, -v})}, h.duration / 2000.0);
        spec.walls = {rigid_floor(0.0, std::nullopt)};
        const Seen seen = run_impact(build_simulation(spec), true, 40000);
        std::fprintf(f, "%s,%.3f,%.9g\n", m.name, e, seen.sim.scene.v[0].z() / v);
      }
    std::fclose(f);

    // Test 4: tangential ratio, spin and rebound angle of the contact point against the
    // incident angle (mu = 0.092, e = 0.98 without tension).
    f = open(dir + "/oblique.csv", "material,theta_deg,e_n,e_t,spin,rebound_deg");
    for (const Material& m : {kAlOxide, kAlAlloy})
      for (int deg = 5; deg <= 85; deg += 5) {
        const double R = 0.0025, v = 3.9, mu = 0.092, theta = deg * std::numbers::pi / 180.0;
        const double vt = v * std::sin(theta), vn = v * std::cos(theta);
        const HertzImpact h = hertz_impact(m.E / (1.0 - m.nu * m.nu), R, sphere_mass(m, R), vn);
        SceneSpec spec = impact_scene(material(m, mu, 0.98, true), {ball({0, 0, R}, R, {vt, 0, -vn})}, h.duration / 2000.0);
        spec.walls = {rigid_floor(mu, std::nullopt)};
        const Seen seen = run_impact(build_simulation(spec), true, 40000);
        const Vec3& u = seen.sim.scene.v[0];
        const Vec3& w = seen.sim.scene.w[0];
        // The contact point's tangential velocity after the impact: u_x - R w_y (arm -R z).
        const double rebound = std::atan2(u.x() - R * w.y(), u.z()) * 180.0 / std::numbers::pi;
        std::fprintf(f, "%s,%d,%.9g,%.9g,%.9g,%.9g\n", m.name, deg, u.z() / vn, u.x() / vt, w.y(), rebound);
      }
    std::fclose(f);

    // Test 6: the contact point's tangential ratio beta = -V_s'/V_s against
    // x = 3.5 mu (1 + e) v_n / V_s (mu = 0.4, e = 0.5 without tension, Al alloy).
    f = open(dir + "/spin.csv", "theta_deg,e_n,x,beta");
    for (int deg = 5; deg <= 85; deg += 5) {
      const double R = 0.1, vn = 0.2, mu = 0.4, w = vn * std::tan(deg * std::numbers::pi / 180.0) / R;
      const HertzImpact h = hertz_impact(kAlAlloy.E / (1.0 - kAlAlloy.nu * kAlAlloy.nu), R, sphere_mass(kAlAlloy, R), vn);
      SceneSpec spec = impact_scene(material(kAlAlloy, mu, 0.5, true), {ball({0, 0, R}, R, {0, 0, -vn}, {0, w, 0})},
                                    h.duration / 2000.0);
      spec.walls = {rigid_floor(mu, std::nullopt)};
      const Seen seen = run_impact(build_simulation(spec), true, 40000);
      const Vec3& u = seen.sim.scene.v[0];
      const double e = u.z() / vn, Vs = -R * w, Vs_after = u.x() - R * seen.sim.scene.w[0].y();
      std::fprintf(f, "%d,%.9g,%.9g,%.9g\n", deg, e, 3.5 * mu * (1.0 + e) * vn / (R * w), -Vs_after / Vs);
    }
    std::fclose(f);

    // Test 5: the contact point's recoil V_s'/(mu V_n') and the spin R w'/(mu V_n) against
    // x = V_t/(mu V_n) (mu = 0.3, elastic), steel and polyethylene.
    f = open(dir + "/test5.csv", "material,x,e_n,recoil,spin");
    for (const Material& m : {kSteel, kPolyethylene})
      for (int k = 0; k <= 44; ++k) {
        const double x = k <= 32 ? 0.25 * k : 8.0 + (k - 32);  // 0 to 8 in steps of 0.25, then 1 to 20
        const Test5 r = run_test5(m, x);
        std::fprintf(f, "%s,%.9g,%.9g,%.9g,%.9g\n", m.name, x, r.e, r.recoil, r.spin);
      }
    std::fclose(f);

    // Test 8: beta = -V_s'/V_s against x = 3.5 mu (1 + e) v_n / V_s and the recoil tangent
    // V_s'/V_n' against the incident tangent V_s/v_n (mu = 0.4, e = 0.5 without tension), Al alloy
    // and nylon on the larger sphere, cases A and B.
    f = open(dir + "/test8.csv", "material,case,theta_deg,e_n,x,beta,incident_tan,recoil_tan");
    for (const Material& m : {kAlAlloy, kNylon})
      for (bool case_a : {true, false})
        for (int deg = 5; deg <= 85; deg += 5) {
          const Test8 r = run_test8(m, case_a, deg);
          std::fprintf(f, "%s,%s,%d,%.9g,%.9g,%.9g,%.9g,%.9g\n", m.name, case_a ? "A" : "B", deg, r.e, r.x, r.beta,
                       std::tan(deg * std::numbers::pi / 180.0), r.recoil_tan);
        }
    std::fclose(f);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
