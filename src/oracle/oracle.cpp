#include "oracle/oracle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "core/number_text.hpp"
#include "oracle/hertz_impact.hpp"
#include "oracle/yade_script.hpp"

namespace crumble::oracle {

namespace {

// Debian 12's LAMMPS (2022) has gran/hertz/history, whose dashpot grows as sqrt(overlap); the
// Tsuji form of MODEL (62) grows as overlap^(1/4), and that LAMMPS has no option for it.
const char* kNoTsujiDamping =
    "its dashpot (gran/hertz/history: c ~ sqrt(overlap)) is not the Tsuji form these cases use "
    "(c ~ overlap^(1/4), MODEL (62)), and Debian 12's LAMMPS has no option for it";

std::string num(double x) { return exact_text(x); }

Case impact(std::string name, std::string summary, std::string material, double E, double nu, double rho,
            double R, double speed, double theta_deg, double mu, double e) {
  Case c;
  c.name = std::move(name);
  c.summary = std::move(summary);
  c.material = std::move(material);
  c.E = E; c.nu = nu; c.rho = rho; c.R = R; c.mu = mu; c.e = e;
  const double th = theta_deg * std::numbers::pi / 180.0;
  c.vn = speed * std::cos(th);
  c.vt = theta_deg == 0.0 ? 0.0 : speed * std::sin(th);
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const HertzImpact h = hertz_impact(E / (1.0 - nu * nu), R, m, c.vn);
  c.dt = h.duration / 2000.0;
  c.steps = 3000;
  if (e == 1.0) {
    c.quantities.push_back({"peak_force", "N", h.force, 5e-3, true,
                            "Hertz's closed form; 2000 steps per contact resolve the peak to 1e-6"});
    c.quantities.push_back({"contact_duration", "s", h.duration, 5e-3, true,
                            "Hertz's closed form, 2.943 overlap/speed; one step is 0.05% of it"});
    c.quantities.push_back({"rebound_ratio", "-", 1.0, 1e-3, false,
                            "an elastic contact gives the speed back up to the time step's error"});
  } else {
    c.quantities.push_back({"rebound_ratio", "-", e, 0.03, false,
                            "Tsuji's dashpot (MODEL (62)) rebounds with e to within 0.03 (Chung and Ooi's test 3)"});
  }
  if (c.vt > 0.0) {
    c.quantities.push_back({"tangential_ratio", "-", 1.0 - mu * (1.0 + e) / std::tan(th), 1e-2, true,
                            "Coulomb's impulse in gross sliding (tan theta > 3.5 mu (1 + e)); the Mindlin "
                            "spring's stick at the start leaves < 0.2%"});
    c.quantities.push_back({"spin", "rad/s", 2.5 * mu * (1.0 + e) * c.vn / R, 1e-2, true,
                            "Coulomb's impulse in gross sliding, 5/2 mu (1 + e) v_n / R"});
  }
  return c;
}

std::vector<Case> make_cases() {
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
  Case d = impact("co3_al_oxide_e05", "Chung-Ooi test 3: Al oxide sphere at 3.9 m/s with e = 0.5", "Al oxide", 3.8e11,
                  0.23, 4000.0, 0.0025, 3.9, 0.0, 0.0, 0.5);
  d.lammps_cannot = kNoTsujiDamping;
  d.yade_cannot = kYadeDashpotNeverPulls;
  v.push_back(d);
  Case o = impact("co4_al_oxide_45", "Chung-Ooi test 4: Al oxide sphere at 3.9 m/s, 45 degrees, mu 0.092, e 0.98",
                  "Al oxide", 3.8e11, 0.23, 4000.0, 0.0025, 3.9, 45.0, 0.092, 0.98);
  o.lammps_cannot = kNoTsujiDamping;
  v.push_back(o);
  return v;
}

// CSV columns by name; throws naming the file when one is missing.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::string path;
  std::size_t col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error(path + ": no column '" + name + "'");
    return std::size_t(it - header.begin());
  }
};
Table read_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  Table t;
  t.path = path;
  std::string line;
  auto split = [](const std::string& s) {
    std::vector<std::string> f(1);
    for (char ch : s) {
      if (ch == ',') f.emplace_back();
      else if (ch != '\r') f.back().push_back(ch);
    }
    return f;
  };
  if (!std::getline(in, line)) throw std::runtime_error(path + " is empty (no header)");
  t.header = split(line);
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const auto f = split(line);
    if (f.size() != t.header.size())
      throw std::runtime_error(path + ":" + std::to_string(n) + ": " + std::to_string(f.size()) + " fields, the header has " +
                               std::to_string(t.header.size()));
    std::vector<double> row;
    for (const std::string& x : f) {
      try {
        row.push_back(x.empty() ? NAN : std::stod(x));
      } catch (const std::exception&) {
        row.push_back(NAN);  // a text column (the stage name)
      }
    }
    t.rows.push_back(row);
  }
  if (t.rows.empty()) throw std::runtime_error(path + " has no rows");
  return t;
}

}  // namespace

const std::vector<Case>& cases() {
  static const std::vector<Case> all = make_cases();
  return all;
}

const Case* find_case(const std::string& name) {
  for (const Case& c : cases())
    if (c.name == name) return &c;
  return nullptr;
}

std::string crumble_scene(const Case& c) {
  std::ostringstream s;
  s << "# " << c.summary << "\n"
    << "# Exported by `crumble oracle export " << c.name << "`; run `crumble run scene.toml --out out` in this\n"
    << "# folder, then `crumble oracle judge " << c.name << " .` (the expected values: expected.json).\n"
    << "[run]\ndt = " << num(c.dt) << "\nlocal_damping = 0.0\n\n"
    << "[[material]]\nname = \"sphere\"\ndensity = " << num(c.rho) << "\ncontact = \"hertz_mindlin\"\n"
    << "young_modulus = " << num(c.E) << "\npoisson_ratio = " << num(c.nu) << "\nfriction = " << num(c.mu) << "\n";
  // The rebound case as Tsuji's relation is derived (the dashpot may pull); the oblique ones
  // without tension, as the paper's codes (the impulse picture takes the net normal impulse).
  if (c.e < 1.0) s << "restitution = " << num(c.e) << "\n" << (c.vt > 0.0 ? "no_tension = true\n" : "");
  s << "\n[[ball]]\nmaterial = \"sphere\"\nposition = [0, 0, " << num(c.R) << "]\nradius = " << num(c.R)
    << "\nvelocity = [" << num(c.vt) << ", 0, " << num(-c.vn) << "]\n\n"
    << "[[wall]]\nname = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\nyoung_modulus = \"rigid\"\npoisson_ratio = 0.0\n"
    << "friction = " << num(c.mu) << "\n\n"
    << "[[stage]]\nname = \"impact\"\nkind = \"free\"\nsteps = " << c.steps << "\n\n"
    << "[output]\nhistory_every = 1\n";
  return s.str();
}

std::string lammps_deck(const Case& c) {
  if (!c.lammps_cannot.empty()) throw std::invalid_argument(c.name + ": LAMMPS cannot run it: " + c.lammps_cannot);
  // gran/hertz/history: F = sqrt(R* delta) (Kn delta n - Kt dS_t); against a rigid plane R* = R,
  // so Kn = 4/3 E/(1 - nu^2) and Kt = 8 G/(2 - nu), G = E/(2 (1 + nu)) (MODEL (58)).
  const double Kn = 4.0 / 3.0 * c.E / (1.0 - c.nu * c.nu);
  const double Kt = 8.0 * (c.E / (2.0 * (1.0 + c.nu))) / (2.0 - c.nu);
  std::ostringstream s;
  s << "# " << c.summary << "\n"
    << "# Exported by `crumble oracle export " << c.name << " DIR --for lammps`; run `lmp -in in.lammps` in this\n"
    << "# folder (it writes trace.csv), then `crumble oracle judge " << c.name << " .`.\n"
    << "units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncomm_modify vel yes\n"
    << "region box block -1 1 -1 1 -0.5 1 units box\ncreate_box 1 box\n"
    << "create_atoms 1 single 0 0 " << num(c.R) << " units box\n"
    << "set atom 1 diameter " << num(2.0 * c.R) << " density " << num(c.rho) << "\n"
    << "velocity all set " << num(c.vt) << " 0 " << num(-c.vn) << " units box\n"
    << "pair_style gran/hertz/history " << num(Kn) << " " << num(Kt) << " 0 0 " << num(c.mu) << " 0\n"
    << "pair_coeff * *\n"
    << "fix plane all wall/gran hertz/history " << num(Kn) << " " << num(Kt) << " 0 0 " << num(c.mu)
    << " 0 zplane 0.0 NULL\n"
    << "fix integrate all nve/sphere\ntimestep " << num(c.dt) << "\n"
    << "variable t equal time\nvariable f equal fz[1]\nvariable vn equal vz[1]\nvariable vt equal vx[1]\n"
    << "compute spin all property/atom omegay\nvariable w equal c_spin[1]\n"
    << "fix trace all print 1 \"${t},${f},${vn},${vt},${w}\" file trace.csv screen no title \"time,force,vn,vt,spin\"\n"
    << "thermo 1000\nrun " << c.steps << "\n";
  return s.str();
}

std::string expected_json(const Case& c) {
  std::ostringstream s;
  s << "{\n  \"case\": \"" << c.name << "\",\n  \"summary\": \"" << c.summary << "\",\n  \"quantities\": [\n";
  for (std::size_t k = 0; k < c.quantities.size(); ++k) {
    const Quantity& q = c.quantities[k];
    s << "    {\"name\": \"" << q.name << "\", \"unit\": \"" << q.unit << "\", \"expected\": " << num(q.expected)
      << ", \"tolerance\": " << num(q.tolerance) << ", \"relative\": " << (q.relative ? "true" : "false")
      << ", \"reason\": \"" << q.reason << "\"}" << (k + 1 < c.quantities.size() ? "," : "") << "\n";
  }
  s << "  ],\n  \"results\": \"trace.csv: time (s), force (N, the plane's normal force on the sphere), vn (m/s, the "
       "sphere's velocity along the plane's normal), vt (m/s, along +x), spin (rad/s, about +y), one row per step\"\n}\n";
  return s.str();
}

Observed observe(const Case& c, const std::string& dir) {
  std::vector<double> t, F;
  double vn = NAN, vt = NAN, w = NAN;
  Observed o;
  std::ifstream probe(dir + "/trace.csv");
  if (probe) {
    const Table tr = read_table(dir + "/trace.csv");
    const std::size_t ct = tr.col("time"), cf = tr.col("force"), cn = tr.col("vn"), cv = tr.col("vt"), cw = tr.col("spin");
    for (const auto& r : tr.rows) { t.push_back(r[ct]); F.push_back(r[cf]); }
    vn = tr.rows.back()[cn]; vt = tr.rows.back()[cv]; w = tr.rows.back()[cw];
    o.source = dir + "/trace.csv";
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
    if (q.name == "rebound_ratio") v = vn / c.vn;
    if (q.name == "tangential_ratio") v = vt / c.vt;
    if (q.name == "spin") v = w;
    o.values.push_back({q.name, v});
  }
  return o;
}

int judge(const Case& c, const Observed& o, std::FILE* out) {
  int failed = 0;
  std::fprintf(out, "%s: %s\nread: %s\n", c.name.c_str(), c.summary.c_str(), o.source.c_str());
  for (const Quantity& q : c.quantities) {
    double v = NAN;
    for (const auto& [name, value] : o.values)
      if (name == q.name) v = value;
    const double err = q.relative ? std::abs(v - q.expected) / std::abs(q.expected) : std::abs(v - q.expected);
    const bool pass = err <= q.tolerance;  // NaN (not observed) fails
    failed += !pass;
    std::fprintf(out, "%-18s expected %-14s observed %-14s %s error %-10s tolerance %-8s %s  (%s)\n", q.name.c_str(),
                 short_text(q.expected, 6).c_str(), short_text(v, 6).c_str(), q.relative ? "rel." : "abs.",
                 short_text(err, 3).c_str(), short_text(q.tolerance, 3).c_str(), pass ? "PASS" : "FAIL", q.unit.c_str());
  }
  std::fprintf(out, "%s: %d of %zu quantities pass, %d fail\n", c.name.c_str(), int(c.quantities.size()) - failed,
               c.quantities.size(), failed);
  return failed;
}

}  // namespace crumble::oracle
