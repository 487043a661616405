// Run time against error: one isotropic state of the small triaxial scene, then the
// shearing stage from a copy of it for each variant of one knob (dt_safety, density scaling,
// platen speed, Verlet skin, history interval). Writes, per variant, its history rows
// (rows/NAME.csv, every column at full precision, with the process CPU time at each row) and
// one line of runs.csv (settings, step count, CPU and wall time of the shearing stage, the
// inertial number). plot.py computes the errors against the reference from these files.
//   build/bin/pareto --out build/pareto [--variants ref,dt0.8,...] [--list]
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "engine/scene_build.hpp"
#include "io/scene_toml.hpp"
#include "protocol/stages.hpp"

using namespace crumble;

namespace {

// One point of the study: the default settings of the scene with one knob changed.
struct Variant {
  std::string name, knob;
  double value;                 // the knob's value, for the table
  double dt_safety = 0.8;       // run.dt_safety of the scene
  double density_scaling = 1.0;
  double platen_velocity = 0.05;  // m/s, each platen
  double skin = 0.2;            // run.neighbor_skin, fraction of the mean ball radius
  std::int64_t history_every = 500;
  double axial_strain = 0.05;
  // Keep the time step of the default skin: the critical step counts candidate pairs as
  // contacts (src/engine/time_step.cpp), so a different skin alone would change dt, and with it the
  // trajectory; with dt held the skin can only change which non-touching pairs are looked at.
  bool default_dt = false;
  // Displace ball 0 by this fraction of its radius along x: a rounding-sized cause whose
  // growth measures the chaotic floor under which no error is resolved.
  double perturb = 0.0;
};

// A knob value as it appears in a variant's name: %g (0.8, 1000, 1e-09).
std::string tag(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// In the order they run (the most informative first, so a run cut short loses the least).
// `conv_dt0.1` and the skin and history checks stop at 1% axial strain (kShort): the first
// shows what "converged" means at the reference step (against the reference's own first 1%),
// the others check bit-identity against the first 1% of the default run `dt0.8`.
constexpr double kShort = 0.01;

std::vector<Variant> all_variants() {
  std::vector<Variant> v;
  v.reserve(32);
  auto add = [&](const std::string& name, const std::string& knob, double value) {
    Variant x;
    x.name = name;
    x.knob = knob;
    x.value = value;
    return &v.emplace_back(x);
  };
  auto dt = [&](double d, double strain) {
    Variant* x = add((strain < 0.05 ? "conv_dt" : "dt") + tag(d), "dt_safety", d);
    x->dt_safety = d;
    x->axial_strain = strain;
  };
  // A Verlet skin, to the short strain, at the default's time step.
  auto skin = [&](double k) {
    Variant* x = add("skin" + tag(k), "neighbor_skin", k);
    x->skin = k;
    x->default_dt = true;
    x->axial_strain = kShort;
  };
  add("ref", "reference", 0.2)->dt_safety = 0.2;
  add("dt0.8", "dt_safety", 0.8);  // the scene's defaults
  add("floor", "perturbation", 1e-9)->perturb = 1e-9;
  dt(1.0, 0.05);
  for (double s : {10.0, 100.0, 1000.0}) add("ds" + tag(s), "density_scaling", s)->density_scaling = s;
  for (double u : {0.025, 0.1, 0.2, 0.5}) add("v" + tag(u), "platen_velocity", u)->platen_velocity = u;
  dt(0.4, 0.05);
  for (double k : {1.0, 0.05}) skin(k);
  for (std::int64_t h : {100, 5000}) {
    Variant* x = add("hist" + tag(double(h)), "history_every", double(h));
    x->history_every = h;
    x->axial_strain = kShort;
  }
  dt(0.1, kShort);
  dt(0.6, 0.05);
  for (double k : {0.4, 0.1}) skin(k);
  return v;
}

double cpu_seconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

double mean_radius(const Scene& s) {
  double sum = 0.0;
  for (double r : s.r) sum += r;
  return sum / double(s.size());
}

// Mean agglomerate diameter, m: twice the largest distance of a ball surface from the
// agglomerate's centroid (the exo-sphere the agglomerate was carved from, MODEL (36)).
double mean_agglomerate_diameter(const Scene& s) {
  std::map<Index, std::pair<Vec3, int>> centre;
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (s.agglomerate[a] < 0) continue;
    auto& c = centre[s.agglomerate[a]];
    if (c.second == 0) c.first.setZero();
    c.first += s.x[a];
    ++c.second;
  }
  std::map<Index, double> reach;
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (s.agglomerate[a] < 0) continue;
    const auto& c = centre[s.agglomerate[a]];
    const double d = (s.x[a] - c.first / double(c.second)).norm() + s.r[a];
    reach[s.agglomerate[a]] = std::max(reach[s.agglomerate[a]], d);
  }
  double sum = 0.0;
  for (const auto& [id, r] : reach) sum += 2.0 * r;
  return sum / double(reach.size());
}

struct Sample {
  Row row;
  double cpu;  // s of process CPU since the stage began
};

void write_rows(const std::string& file, const std::vector<Sample>& rows) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + file);
  std::fprintf(f, "step,cpu_s,eps_a,eps_v,sigma_1,sigma_3,q,p,B_b,B_r,fragments,E_boundary,E_residual,E_kinetic\n");
  for (const Sample& s : rows) {
    const Row& r = s.row;
    std::fprintf(f, "%lld,%.6g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%lld,%.17g,%.17g,%.17g\n",
                 (long long)r.step, s.cpu, r.axial_strain, r.volumetric_strain, r.sigma_1, r.sigma_3,
                 r.q, r.p, r.bond_broken_ratio, r.breakage_index, (long long)r.fragments, r.E.boundary,
                 r.E.residual(), r.E.kinetic);
  }
  std::fclose(f);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pareto: run time against error of the shearing stage"};
  std::string scene = CRUMBLE_SOURCE_DIR "/scenes/small_triaxial.toml", out = "build/pareto";
  std::vector<std::string> only;
  bool list = false;
  app.add_option("--scene", scene, "scene file (stages: isotropic, then triaxial)");
  app.add_option("--out", out, "output folder for runs.csv and rows/");
  app.add_option("--variants", only, "names to run, in this order (default: all)")->delimiter(',');
  app.add_flag("--list", list, "print the variants and exit");
  CLI11_PARSE(app, argc, argv);

  std::vector<Variant> variants;
  const std::vector<Variant> every = all_variants();
  if (only.empty()) variants = every;
  for (const std::string& name : only) {
    bool found = false;
    for (const Variant& v : every)
      if (v.name == name) { variants.push_back(v); found = true; }
    if (!found) { std::fprintf(stderr, "pareto: unknown variant '%s' (see --list)\n", name.c_str()); return 2; }
  }
  if (list) {
    for (const Variant& v : every)
      std::printf("%-12s %-16s %-8g to %.3g axial strain\n", v.name.c_str(), v.knob.c_str(), v.value, v.axial_strain);
    return 0;
  }

  const SceneSpec spec = read_scene(scene);
  if (spec.stages.size() != 2 || spec.stages[0].kind != StageKind::isotropic ||
      spec.stages[1].kind != StageKind::triaxial) {
    std::fprintf(stderr, "pareto: %s needs two stages, isotropic then triaxial\n", scene.c_str());
    return 2;
  }
  std::filesystem::create_directories(out + "/rows");

  // The isotropic state every variant starts from.
  Simulation iso = build_simulation(spec);
  {
    SceneSpec s = spec;
    s.stages = {spec.stages[0]};
    const double c0 = cpu_seconds();
    const auto res = run_stages(iso, s, {});
    std::printf("isotropic: %lld steps, %.1f s CPU\n", (long long)res[0].steps, cpu_seconds() - c0);
    std::fflush(stdout);
  }
  const double r_mean = mean_radius(iso.scene);
  const double d_agg = mean_agglomerate_diameter(iso.scene);
  const double rho = spec.materials.at(0).density;  // kg/m^3, the one ball material
  // dt of the default skin and dt_safety, as the shearing stage would set it.
  double dt_default;
  {
    Simulation probe = iso;
    probe.verlet.skin = spec.run.neighbor_skin * r_mean;
    update_neighbors(probe, true);
    dt_default = spec.run.dt_safety * critical_time_step(probe.scene);
  }

  const std::string runs_file = out + "/runs.csv";
  const bool fresh = !std::filesystem::exists(runs_file);
  std::ofstream runs(runs_file, std::ios::app);
  if (fresh)
    runs << "name,knob,value,dt_safety,density_scaling,platen_velocity,skin,history_every,axial_strain,"
            "dt,dt_own,steps,cpu_s,wall_s,rebuilds,pairs_end,eps_rate,d_agg,rho,p_mean,inertial_number\n";

  for (const Variant& v : variants) {
    Simulation sim = iso;
    Scene& S = sim.scene;
    // Density scaling of the shearing stage only: the integrated inertia (scene_build.cpp
    // builds inv_m = 1 / (m * scaling)); iso was built unscaled.
    for (std::size_t a = 0; a < S.size(); ++a) {
      S.inv_m[a] /= v.density_scaling;
      S.inv_I[a] /= v.density_scaling;
    }
    S.density_scaling = v.density_scaling;
    sim.verlet.skin = v.skin * r_mean;
    if (v.perturb != 0.0) S.x[0].x() += v.perturb * S.r[0];

    SceneSpec s = spec;
    s.stages = {spec.stages[1]};
    StageSpec& st = s.stages[0];
    st.axial_strain = v.axial_strain;
    st.platen_velocity = v.platen_velocity;
    s.run.dt_safety = v.dt_safety;
    s.output.history_every = v.history_every;
    s.output.psd_at_strain.clear();  // no PSD snapshots or frames: nothing reads them here
    s.output.frames_every_strain = 0.0;
    s.output.frames_every = 0;
    // The dt this skin would give by itself (see Variant::default_dt).
    Simulation probe = sim;
    update_neighbors(probe, true);
    const double dt_own = v.dt_safety * critical_time_step(probe.scene);
    if (v.default_dt) {
      s.run.dt = dt_default;
      S.dt = dt_default;
    }

    std::vector<Sample> rows;
    const std::int64_t rebuilds0 = sim.verlet.rebuilds;
    const double c0 = cpu_seconds();
    RunHooks hooks;
    hooks.row = [&](const Simulation&, const Row& r) { rows.push_back({r, cpu_seconds() - c0}); };
    const auto w0 = std::chrono::steady_clock::now();
    std::vector<StageResult> res;
    try {
      res = run_stages(sim, s, hooks);
    } catch (const std::exception& e) {  // an unstable variant is a result too
      std::printf("%s: failed: %s\n", v.name.c_str(), e.what());
      std::fflush(stdout);
      continue;
    }
    const double cpu = cpu_seconds() - c0;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    write_rows(out + "/rows/" + v.name + ".csv", rows);

    double p_mean = 0.0;
    for (const Sample& r : rows) p_mean += r.row.p;
    p_mean /= double(rows.size());
    // Axial strain rate: both platens move at platen_velocity, 1/s.
    const double L0 = box_lengths(iso.scene).z();
    const double eps_rate = 2.0 * v.platen_velocity / L0;
    // Inertial number I = eps_dot d sqrt(rho / p) with the integrated (scaled) density.
    const double I = eps_rate * d_agg * std::sqrt(rho * v.density_scaling / p_mean);
    char line[1024];
    std::snprintf(line, sizeof line,
                  "%s,%s,%g,%g,%g,%g,%g,%lld,%g,%.9g,%.9g,%lld,%.3f,%.3f,%lld,%zu,%.6g,%.6g,%g,%.6g,%.4g\n",
                  v.name.c_str(), v.knob.c_str(), v.value, v.dt_safety, v.density_scaling, v.platen_velocity,
                  v.skin, (long long)v.history_every, v.axial_strain, S.dt, dt_own, (long long)res[0].steps,
                  cpu, wall, (long long)(sim.verlet.rebuilds - rebuilds0), S.pairs.size(), eps_rate, d_agg,
                  rho, p_mean, I);
    runs << line;
    runs.flush();
    std::printf("%s", line);
    std::fflush(stdout);
  }
  return 0;
}
