// The impact family: Chung and Ooi's sphere-on-plane benchmarks ("Benchmark tests for verifying
// discrete element modelling codes at particle impact level"), as crumble scenes, Debian
// LAMMPS decks and YADE scripts (impact_yade.cpp), judged on the force trace and the rebound (docs/ORACLE.md).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "core/number_text.hpp"
#include "oracle/csv_table.hpp"
#include "oracle/families.hpp"
#include "oracle/impact_yade.hpp"
#include "oracle/hertz_impact.hpp"

namespace crumble::oracle {

namespace {

// Debian 12's LAMMPS (29 Sep 2021) has gran/hertz/history, whose dashpot grows as sqrt(overlap); the
// Tsuji form of MODEL (62) grows as overlap^(1/4), and that LAMMPS has no option for it.
const char* kNoTsujiDamping =
    "its dashpot (gran/hertz/history: c ~ sqrt(overlap)) is not the Tsuji form these cases use "
    "(c ~ overlap^(1/4), MODEL (62)), and Debian 12's LAMMPS has no option for it";

std::string crumble_scene(const Case& c, const Impact& p) {
  std::ostringstream s;
  s << scene_comment(c.name, c.summary) << "[run]\ndt = " << exact_text(p.dt) << "\nlocal_damping = 0.0\n\n"
    << "[[material]]\nname = \"sphere\"\ndensity = " << exact_text(p.rho) << "\ncontact = \"hertz_mindlin\"\n"
    << "young_modulus = " << exact_text(p.E) << "\npoisson_ratio = " << exact_text(p.nu) << "\nfriction = " << exact_text(p.mu) << "\n";
  // The rebound case as Tsuji's relation is derived (the dashpot may pull); the oblique ones
  // without tension, as the paper's codes (the impulse picture takes the net normal impulse).
  if (p.e < 1.0) s << "restitution = " << exact_text(p.e) << "\n" << (p.vt > 0.0 ? "no_tension = true\n" : "");
  s << "\n[[ball]]\nmaterial = \"sphere\"\nposition = [0, 0, " << exact_text(p.R) << "]\nradius = " << exact_text(p.R)
    << "\nvelocity = [" << exact_text(p.vt) << ", 0, " << exact_text(-p.vn) << "]\n\n"
    << "[[wall]]\nname = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\nyoung_modulus = \"rigid\"\npoisson_ratio = 0.0\n"
    << "friction = " << exact_text(p.mu) << "\n\n"
    << "[[stage]]\nname = \"impact\"\nkind = \"free\"\nsteps = " << p.steps << "\n\n"
    << "[output]\nhistory_every = 1\n";
  return s.str();
}

std::string lammps_deck(const Case& c, const Impact& p) {
  // gran/hertz/history: F = sqrt(R* delta) (Kn delta n - Kt dS_t); against a rigid plane R* = R,
  // so Kn = 4/3 E/(1 - nu^2) and Kt = 8 G/(2 - nu), G = E/(2 (1 + nu)) (MODEL (58)).
  const double Kn = 4.0 / 3.0 * p.E / (1.0 - p.nu * p.nu);
  const double Kt = 8.0 * (p.E / (2.0 * (1.0 + p.nu))) / (2.0 - p.nu);
  std::ostringstream s;
  s << deck_comment(c.name, c.summary, "lammps", "lmp -in in.lammps") << "units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncomm_modify vel yes\n"
    << "region box block -1 1 -1 1 -0.5 1 units box\ncreate_box 1 box\n"
    << "create_atoms 1 single 0 0 " << exact_text(p.R) << " units box\n"
    << "set atom 1 diameter " << exact_text(2.0 * p.R) << " density " << exact_text(p.rho) << "\n"
    << "velocity all set " << exact_text(p.vt) << " 0 " << exact_text(-p.vn) << " units box\n"
    << "pair_style gran/hertz/history " << exact_text(Kn) << " " << exact_text(Kt) << " 0 0 " << exact_text(p.mu) << " 0\n"
    << "pair_coeff * *\n"
    << "fix plane all wall/gran hertz/history " << exact_text(Kn) << " " << exact_text(Kt) << " 0 0 " << exact_text(p.mu)
    << " 0 zplane 0.0 NULL\n"
    << "fix integrate all nve/sphere\ntimestep " << exact_text(p.dt) << "\n"
    << "variable t equal time\nvariable f equal fz[1]\nvariable vn equal vz[1]\nvariable vt equal vx[1]\n"
    << "compute spin all property/atom omegay\nvariable w equal c_spin[1]\n"
    << "fix trace all print 1 \"${t},${f},${vn},${vt},${w}\" file trace.csv screen no title \"time,force,vn,vt,spin\"\n"
    << "thermo 1000\nrun " << p.steps << "\n";
  return s.str();
}

// trace.csv (time,force,vn,vt,spin) or crumble's out/walls.csv and out/final.csv.
Observed observe_impact(const Case& c, const std::string& dir) {
  const Impact& p = *c.impact;
  std::vector<double> t, F;
  double vn = NAN, vt = NAN, w = NAN;
  Observed o;
  if (const std::string trace = trace_in(dir); !trace.empty()) {
    const Table tr = read_table(trace);
    const std::size_t ct = tr.col("time"), cf = tr.col("force"), cn = tr.col("vn"), cv = tr.col("vt"), cw = tr.col("spin");
    for (const auto& r : tr.rows) { t.push_back(r[ct]); F.push_back(r[cf]); }
    vn = tr.rows.back()[cn]; vt = tr.rows.back()[cv]; w = tr.rows.back()[cw];
    o.source = trace;
  } else {
    const Table walls = read_table(dir + "/out/walls.csv");
    const Table fin = read_table(dir + "/out/final.csv");
    const std::size_t ct = walls.col("time"), cf = walls.col("plane_Fn");
    for (const auto& r : walls.rows) { t.push_back(r[ct]); F.push_back(r[cf]); }
    vn = fin.rows[0][fin.col("vz")]; vt = fin.rows[0][fin.col("vx")]; w = fin.rows[0][fin.col("wy")];
    o.source = dir + "/out/walls.csv, " + dir + "/out/final.csv";
  }
  if (t.size() < 2) throw std::runtime_error(o.source + ": fewer than two rows");
  const double dt = (t.back() - t.front()) / double(t.size() - 1);
  const double peak = *std::max_element(F.begin(), F.end());
  const auto touching = std::count_if(F.begin(), F.end(), [](double f) { return f > 0.0; });
  for (const Quantity& q : c.quantities) {
    double v = NAN;
    if (q.name == "peak_force") v = peak;
    if (q.name == "contact_duration") v = double(touching) * dt;
    if (q.name == "rebound_ratio") v = vn / p.vn;
    if (q.name == "tangential_ratio") v = vt / p.vt;
    if (q.name == "spin") v = w;
    o.values.push_back({q.name, v});
  }
  return o;
}

Case impact(std::string name, std::string summary, std::string material, double E, double nu, double rho,
            double R, double speed, double theta_deg, double mu, double e, const char* lammps_cannot = "",
            const char* yade_cannot = "") {
  Case c;
  c.name = std::move(name);
  c.summary = std::move(summary);
  c.family = "impact";
  Impact p;
  p.material = std::move(material);
  p.E = E; p.nu = nu; p.rho = rho; p.R = R; p.mu = mu; p.e = e;
  const double th = theta_deg * std::numbers::pi / 180.0;
  p.vn = speed * std::cos(th);
  p.vt = theta_deg == 0.0 ? 0.0 : speed * std::sin(th);
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const HertzImpact h = hertz_impact(E / (1.0 - nu * nu), R, m, p.vn);
  p.dt = h.duration / 2000.0;
  p.steps = 3000;
  if (e == 1.0) {
    c.quantities.push_back({"peak_force", "N", h.force, 5e-3, true,
                            "Hertz's closed form; 2000 steps per contact resolve the peak to 1e-6"});
    c.quantities.push_back({"contact_duration", "s", h.duration, 5e-3, true,
                            "Hertz's closed form, 2.943 overlap/speed; one step is 0.05% of it"});
    c.quantities.push_back({"rebound_ratio", "-", 1.0, 1e-3, false,
                            "an elastic contact gives the speed back up to the time step's error"});
  } else {
    c.quantities.push_back({"rebound_ratio", "-", e, 0.03, false,
                            "Tsuji's dashpot (MODEL (62)) rebounds with e (crumble to 1e-4, Chung and Ooi's test 3); 0.03 allows other codes' forms"});
  }
  if (p.vt > 0.0) {
    c.quantities.push_back({"tangential_ratio", "-", 1.0 - mu * (1.0 + e) / std::tan(th), 1e-2, true,
                            "Coulomb's impulse in gross sliding (tan theta > 3.5 mu (1 + e)); the Mindlin "
                            "spring's stick at the start leaves < 0.2%"});
    c.quantities.push_back({"spin", "rad/s", 2.5 * mu * (1.0 + e) * p.vn / R, 1e-2, true,
                            "Coulomb's impulse in gross sliding, 5/2 mu (1 + e) v_n / R"});
  }
  c.results = "trace.csv: time (s), force (N, the plane's normal force on the sphere), vn (m/s, the sphere's velocity "
              "along the plane's normal), vt (m/s, along +x), spin (rad/s, about +y), one row per step";
  c.lammps_cannot = lammps_cannot;
  c.yade_cannot = yade_cannot;
  c.observer = observe_impact;
  c.scene = crumble_scene(c, p);
  if (c.lammps_cannot.empty()) c.lammps = lammps_deck(c, p);
  c.impact = std::move(p);
  if (c.yade_cannot.empty()) c.yade = impact_yade_script(c);
  return c;
}

}  // namespace

std::vector<Case> impact_cases() {
  std::vector<Case> v;
  v.push_back(impact("co2_al_alloy", "Chung-Ooi test 2: Al alloy sphere (R 0.1 m) on a rigid plane at 0.2 m/s, elastic",
                     "Al alloy", 7.0e10, 0.30, 2699.0, 0.1, 0.2, 0.0, 0.0, 1.0));
  v.push_back(impact("co2_mg_alloy", "Chung-Ooi test 2: Mg alloy sphere (R 0.1 m) on a rigid plane at 0.2 m/s, elastic",
                     "Mg alloy", 4.0e10, 0.35, 1800.0, 0.1, 0.2, 0.0, 0.0, 1.0));
  v.push_back(impact("co3_al_oxide", "Chung-Ooi test 3: Al oxide sphere (R 2.5 mm) on a rigid plane at 3.9 m/s, e = 1",
                     "Al oxide", 3.8e11, 0.23, 4000.0, 0.0025, 3.9, 0.0, 0.0, 1.0));
  v.push_back(impact("co3_cast_iron", "Chung-Ooi test 3: cast iron sphere (R 2.5 mm) on a rigid plane at 3.9 m/s, e = 1",
                     "cast iron", 1.0e11, 0.25, 7000.0, 0.0025, 3.9, 0.0, 0.0, 1.0));
  v.push_back(impact("co4_al_oxide_60_elastic",
                     "Chung-Ooi test 4 without damping: Al oxide sphere at 3.9 m/s, 60 degrees from the normal, mu 0.092",
                     "Al oxide", 3.8e11, 0.23, 4000.0, 0.0025, 3.9, 60.0, 0.092, 1.0));
  v.push_back(impact("co4_al_alloy_45_elastic",
                     "Chung-Ooi test 4 without damping: Al alloy sphere at 3.9 m/s, 45 degrees from the normal, mu 0.092",
                     "Al alloy", 7.0e10, 0.33, 2700.0, 0.0025, 3.9, 45.0, 0.092, 1.0));
  v.push_back(impact("co3_al_oxide_e05", "Chung-Ooi test 3: Al oxide sphere at 3.9 m/s with e = 0.5", "Al oxide", 3.8e11,
                     0.23, 4000.0, 0.0025, 3.9, 0.0, 0.0, 0.5, kNoTsujiDamping,
                     kYadeDashpotNeverPulls));
  v.push_back(impact("co4_al_oxide_45", "Chung-Ooi test 4: Al oxide sphere at 3.9 m/s, 45 degrees, mu 0.092, e 0.98",
                     "Al oxide", 3.8e11, 0.23, 4000.0, 0.0025, 3.9, 45.0, 0.092, 0.98, kNoTsujiDamping));
  return v;
}

}  // namespace crumble::oracle
