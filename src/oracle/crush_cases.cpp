// The crush family: one of the paper's agglomerates (the 57-ball HCP template with 10% of its
// balls removed, MODEL section 4) crushed between two rough platens closing at a fixed,
// quasi-static speed: the classic single-particle crushing test. crumble is the reference: the
// expected values are those of crumble's run of the exported scene, and each band is the
// spread measured over perturbed runs (docs/ORACLE.md, validation/oracle_spread.py).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/number_text.hpp"
#include "oracle/csv_table.hpp"
#include "oracle/families.hpp"
#include "oracle/paper_materials.hpp"
#include "specimen/hcp_template.hpp"
#include "specimen/specimen.hpp"

namespace crumble::oracle {

namespace {

// Why no YADE script is written.
const char* kNoYade =
    "YADE 2023.02a's cohesive contact (CohFrictPhys) breaks on its normal and shear forces apart, with no strength "
    "for its moments, where the agglomerate's bonds fail on their combined rim stresses (MODEL (27), (28)), and it "
    "has no Cundall local damping; export it --for crumble";

constexpr double kAggRadius = 2.0e-3;  // m, R: D = 4 mm, inside the paper's 2.8-5 mm
constexpr std::uint64_t kSeed = 1;     // the agglomerate's rotation and removed balls
constexpr double kSpeed = 0.02;        // m/s, the platens' closing speed (each moves at half)
constexpr double kDt = 7.5e-8;         // s, 0.79 of the critical step (crumble check: 9.46e-8 s)
constexpr double kEndClosure = 0.4e-3;    // m, 10% of D: past the main split at the peak
constexpr double kBrokenClosure = 0.39e-3; // m, where the bonds broken are counted
constexpr std::int64_t kEvery = 50;        // steps between rows: 7.5e-8 m of closure
constexpr double kRowClosure = 1.0e-7;     // m, the spacing of rows the judge asks of a trace

std::string vec_text(const Vec3& v) { return exact_vector_text(v.x(), v.y(), v.z()); }

// The agglomerate about the origin, and the heights (m) of its lowest and highest ball
// surfaces, where the platens start.
struct Agglomerate {
  Specimen balls;
  double lo = 0.0, hi = 0.0;
};
Agglomerate agglomerate() {
  Agglomerate a;
  Rng rng(kSeed);
  add_agglomerate(a.balls, Vec3::Zero(), kAggRadius, int(std::lround(0.1 * kTemplateSites)), 0, rng);
  for (std::size_t k = 0; k < a.balls.x.size(); ++k) {
    a.lo = std::min(a.lo, a.balls.x[k].z() - a.balls.r[k]);
    a.hi = std::max(a.hi, a.balls.x[k].z() + a.balls.r[k]);
  }
  return a;
}

std::string crush_scene(const std::string& name, const std::string& summary) {
  const Agglomerate a = agglomerate();
  const PaperMaterials& m = kPaper;
  std::ostringstream s;
  s << scene_comment(name, summary) << "[run]\ndt = " << exact_text(kDt) << "\nlocal_damping = 0.7\n\n" << paper_material_tables() << "\n";
  for (std::size_t k = 0; k < a.balls.x.size(); ++k)
    s << "[[ball]]\nmaterial = \"ball\"\nposition = " << vec_text(a.balls.x[k]) << "\nradius = " << exact_text(a.balls.r[k])
      << "\n\n";
  for (const auto& [i, j] : a.balls.bonds) s << "[[bond]]\nballs = [" << i << ", " << j << "]\nmaterial = \"pb\"\n\n";
  for (const char* w : {"bottom", "top"}) {
    const bool top = w[0] == 't';
    s << "[[wall]]\nname = \"" << w << "\"\npoint = [0, 0, " << exact_text(top ? a.hi : a.lo) << "]\nnormal = [0, 0, "
      << (top ? -1 : 1) << "]\nvelocity = [0, 0, " << exact_text(top ? -kSpeed / 2 : kSpeed / 2) << "]\nkn = "
      << exact_text(m.kn) << "\nks = " << exact_text(m.ks) << "\nfriction = " << exact_text(m.friction) << "\n\n";
  }
  s << "[[stage]]\nname = \"crush\"\nkind = \"free\"\nsteps = " << std::llround(kEndClosure / (kSpeed * kDt)) << "\n\n"
    << "[output]\nhistory_every = " << kEvery << "\n";
  return s.str();
}

// The run as rows of closure (m), mean platen force (N), bonds broken and fragments.
struct Crush {
  std::vector<double> closure, force, broken, fragments;
};

// trace.csv: time, closure, force, bonds_broken, fragments (docs/ORACLE.md).
Crush from_trace(const std::string& path) {
  const Table t = read_table(path);
  return {t.column("closure"), t.column("force"), t.column("bonds_broken"), t.column("fragments")};
}

// crumble's walls.csv and history.csv, a row each per output step: the closure from the
// platens' positions d (along their normals, so the gap is -(d_bottom + d_top)), the force
// the mean of their normal forces, the bonds broken from bonds_intact.
Crush from_run(const std::string& out) {
  const Table w = read_table(out + "/walls.csv");
  const Table h = read_table(out + "/history.csv");
  if (w.rows.size() != h.rows.size())
    throw std::runtime_error(out + ": walls.csv and history.csv have different numbers of rows");
  const Agglomerate a = agglomerate();
  const double gap0 = a.hi - a.lo, bonds = double(a.balls.bonds.size());
  const std::size_t db = w.col("bottom_d"), dt = w.col("top_d"), fb = w.col("bottom_Fn"), ft = w.col("top_Fn");
  const std::size_t ci = h.col("bonds_intact"), cn = h.col("fragments");
  Crush r;
  for (std::size_t k = 0; k < w.rows.size(); ++k) {
    r.closure.push_back(gap0 + w.rows[k][db] + w.rows[k][dt]);
    r.force.push_back(0.5 * (w.rows[k][fb] + w.rows[k][ft]));
    r.broken.push_back(bonds - h.rows[k][ci]);
    r.fragments.push_back(h.rows[k][cn]);
  }
  return r;
}

Observed observe_crush(const Case& c, const std::string& dir) {
  const std::string trace = trace_in(dir);
  const Crush r = trace.empty() ? from_run(dir + "/out") : from_trace(trace);
  const std::size_t peak = std::size_t(std::max_element(r.force.begin(), r.force.end()) - r.force.begin());
  // A column at the first row within a row's spacing (kRowClosure) of the closure or past it.
  auto at = [&](const std::vector<double>& column, double closure) {
    for (std::size_t k = 0; k < r.closure.size(); ++k)
      if (r.closure[k] >= closure - kRowClosure) return column[k];
    return double(NAN);
  };
  return in_quantity_order(c, {r.force[peak], r.closure[peak], at(r.broken, kBrokenClosure), at(r.fragments, kEndClosure)},
                           trace.empty() ? dir + "/out/walls.csv, " + dir + "/out/history.csv" : trace);
}

}  // namespace

std::vector<Case> crush_cases() {
  Case c;
  c.name = "crush_agglomerate";
  c.summary = "One of the paper's agglomerates (D 4 mm, 51 balls, 174 bonds) crushed between rough platens closing "
              "at 0.02 m/s to 10% of D";
  c.family = "crush";
  // crumble's run of the scene as exported; the bands from validation/oracle_spread.py: 1.5
  // times the largest deviation from this run over 16 runs with every ball moved by up to
  // 1e-9 r per axis (a 17th run passes the largest of 16 with chance 1/17, the half again
  // covers it), docs/ORACLE.md.
  c.quantities = {
      {"peak_force", "N", 176.348519, 0.03, true,
       "crumble's run; 1.5 x the largest deviation over 16 runs with the balls moved by up to 1e-9 r (1.9%; 8 runs "
       "at 1e-6 r: 1.5%, the same chaotic floor); the platens at 0.9 and 1.1 times the speed: within 1.0%"},
      {"closure_at_peak", "m", 3.8144850e-4, 0.006, true,
       "crumble's run; 1.5 x the largest deviation over 16 runs with the balls moved by up to 1e-9 r (0.37%; at "
       "1e-6 r: 0.35%); at 0.9 and 1.1 times the speed: within 0.14%"},
      {"bonds_broken_at_390um", "-", 24, 0, false,
       "crumble's run; 24 in all 24 perturbed runs and at both speeds: 4 before the peak, 20 in the split at the peak "
       "within 2% more closure, and the next break after 0.395 mm"},
      {"fragments_at_end", "-", 6, 0, false,
       "crumble's run; 6 in all 24 perturbed runs and at both speeds: the split at the peak (the breakage after "
       "0.4 mm, 7 to 10 fragments by 0.6 mm, is chaotic, so the run ends at 0.4 mm)"},
  };
  c.results = "trace.csv: time (s), closure (m, the platens' approach since they touched the agglomerate), force (N, "
              "the mean of the two platens' normal forces on it), bonds_broken (the bonds broken so far), fragments "
              "(groups of balls joined by intact bonds, a lone ball one), a row at least every 1e-7 m of closure to 4e-4 m";
  c.lammps_cannot = "Debian 12's LAMMPS has no parallel bond (no BPM package) and no Cundall local damping";
  c.yade_cannot = kNoYade;
  c.observer = observe_crush;
  c.scene = crush_scene(c.name, c.summary);
  return {c};
}

}  // namespace crumble::oracle
