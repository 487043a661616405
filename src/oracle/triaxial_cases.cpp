// The triaxial family: the default scene's test (scenes/small_triaxial.toml: 40 of the paper's
// agglomerates in a 12.44 mm cube, isotropic compression to 400 kPa at friction 0.01 with the
// bonds held, then shearing at mu 0.4 to 10% axial strain between servo-controlled walls) on
// eight specimens (seeds 1-8) written out as balls.csv and bonds.csv, so another code starts from
// the same balls. One run of so small a specimen is chaotic far beyond any useful band (moving
// every ball by 1e-9 r moves q by up to 64%), so the case is judged on the means over the eight:
// crumble's means are the expected values, and each band is three standard errors of the
// difference of two such means with crumble's spread (docs/ORACLE.md).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/number_text.hpp"
#include "oracle/csv_table.hpp"
#include "oracle/families.hpp"
#include "oracle/paper_materials.hpp"
#include "specimen/specimen.hpp"
#include "specimen/specimen_csv.hpp"

namespace crumble::oracle {

namespace {

constexpr double kEdge = 0.01244;      // m, the cube: 30 mm x (40/562)^(1/3), the paper's number density
constexpr int kAgglomerates = 40;
constexpr int kSpecimens = 8;          // seeds 1-8: the packing, the agglomerates' rotations and removed balls
constexpr double kStress = 400.0e3;    // Pa, confining, both stages
constexpr double kFriction = 0.4;      // shearing's contact friction (0.01 in the compression)
constexpr double kPlaten = 0.05;       // m/s, each platen (axial strain rate 2 x 0.05 / L = 8.0 1/s)
constexpr double kDt = 5.0e-8;         // s, 0.76 of the critical step (crumble check: 6.55e-8 s)
constexpr double kEndStrain = 0.10;
constexpr std::int64_t kEvery = 250;   // steps between history rows: 1.0e-4 of axial strain in shearing
constexpr double kRowStrain = 1.0e-3;  // the largest axial-strain spacing of rows the judge accepts

const char* kNoPeer =
    "it needs parallel bonds with moments (Debian 12's LAMMPS has none; YADE 2023.02a's cohesive contact has no "
    "moment strength) and Cundall local damping; export it --for crumble and run the protocol in docs/ORACLE.md";

SpecimenSpec specimen_spec() {
  SpecimenSpec sp;
  sp.box = {kEdge, kEdge, kEdge};
  sp.agglomerates = kAgglomerates;
  sp.void_ratio = 0.429;
  sp.psd = {{2.8e-3, 5.0e-3}, {0.0, 1.0}, PsdSpec::By::count};
  sp.ball_material = 0;
  sp.bond_material = 0;
  sp.removed_fraction = 0.10;
  return sp;
}

std::string triaxial_scene(int seed, const Specimen& sp) {
  const PaperMaterials& m = kPaper;
  // The agglomerates of the packing overlap (MODEL section 4): admit their largest overlap.
  const double max_overlap = std::ceil(100.0 * sp.max_ball_overlap_rel + 1.0) / 100.0;
  const std::string box = exact_vector_text(kEdge, kEdge, kEdge);
  std::ostringstream s;
  s << "# Specimen " << seed << " of " << kSpecimens << " of the oracle's case triaxial_small (`crumble oracle export "
       "triaxial_small DIR`):\n# run `crumble run scene.toml --out out` in every seed_N folder, then `crumble oracle "
       "judge triaxial_small DIR/triaxial_small`\n# (the expected values: expected.json there).\n[run]\ndt = " << exact_text(kDt) << "\nlocal_damping = 0.7\n\n"
    << paper_material_tables() << "\n"
    << "[import]\nballs = \"balls.csv\"\nbonds = \"bonds.csv\"\nmaterial = \"ball\"\nbond_material = \"pb\"\nbox = " << box
    << "\nmax_overlap = " << exact_text(max_overlap) << "\n\n"
    << "[walls]\nkn = " << exact_text(m.kn) << "\nks = " << exact_text(m.ks) << "\nfriction = 0.0\n\n"
    << "[[stage]]\nname = \"isotropic\"\nkind = \"isotropic\"\nconfining_stress = " << exact_text(kStress)
    << "\nfriction = 0.01\nstress_tolerance = 0.005\nunbalanced_ratio = 1.0e-3\nmax_steps = 2000000\n"
       "unbreakable_bonds = true\n\n"
    << "[[stage]]\nname = \"shear\"\nkind = \"triaxial\"\nconfining_stress = " << exact_text(kStress)
    << "\nfriction = " << exact_text(kFriction) << "\nplaten_velocity = " << exact_text(kPlaten)
    << "\naxial_strain = " << exact_text(kEndStrain) << "\n\n"
    << "[output]\nhistory_every = " << kEvery << "\n";
  return s.str();
}

// The run as rows of its stage (0 compression, 1 shearing), axial and volumetric strain (since
// the stage began), q (Pa) and the bonds broken since the run began.
struct Curves {
  std::vector<double> stage, axial, volumetric, q, broken;
};

// trace.csv: stage, axial_strain, volumetric_strain, q, bonds_broken (docs/ORACLE.md).
Curves from_trace(const std::string& path) {
  const Table t = read_table(path);
  return {t.column("stage"), t.column("axial_strain"), t.column("volumetric_strain"), t.column("q"),
          t.column("bonds_broken")};
}

// crumble's run folder: history.csv's stage names, strains and q as they are, and the bonds
// broken by each row's step from breaks.csv.
Curves from_run(const std::string& out) {
  const Table h = read_table(out + "/history.csv");
  const Table b = read_table(out + "/breaks.csv", true);
  const std::size_t cs = h.col("stage"), cn = h.col("step"), ca = h.col("axial_strain"), cv = h.col("volumetric_strain"),
                    cq = h.col("q"), cb = b.col("step");
  Curves c;
  std::size_t broken = 0;  // breaks.csv is in step order
  for (std::size_t k = 0; k < h.rows.size(); ++k) {
    const std::string& stage = h.fields[k][cs];
    if (stage != "isotropic" && stage != "shear")
      throw std::runtime_error(h.path + ": a row of stage '" + stage + "', the case has 'isotropic' and 'shear'");
    while (broken < b.rows.size() && b.rows[broken][cb] <= h.rows[k][cn]) ++broken;
    c.stage.push_back(stage == "shear" ? 1.0 : 0.0);
    c.axial.push_back(h.rows[k][ca]);
    c.volumetric.push_back(h.rows[k][cv]);
    c.q.push_back(h.rows[k][cq]);
    c.broken.push_back(double(broken));
  }
  return c;
}

// One run's values, in the order of the case's quantities (NaN where the run does not show one).
std::vector<double> values_of(const Curves& r) {
  // The compression's last row, and the shearing's rows.
  double iso_volumetric = NAN;
  std::vector<std::size_t> shear;
  for (std::size_t k = 0; k < r.stage.size(); ++k) {
    if (r.stage[k] == 0.0) iso_volumetric = r.volumetric[k];
    if (r.stage[k] == 1.0) shear.push_back(k);
  }
  // Shearing's rows must reach the end within a row's spacing and lie at most kRowStrain apart.
  bool whole = !shear.empty() && r.axial[shear.back()] >= kEndStrain - kRowStrain;
  for (std::size_t n = 1; n < shear.size(); ++n) whole = whole && r.axial[shear[n]] - r.axial[shear[n - 1]] <= kRowStrain;
  // A column at axial strain e in shearing, linear between the rows about it.
  auto at = [&](const std::vector<double>& column, double e) {
    for (std::size_t n = 1; n < shear.size(); ++n) {
      const std::size_t a = shear[n - 1], b = shear[n];
      if (r.axial[b] < e) continue;
      const double w = (e - r.axial[a]) / (r.axial[b] - r.axial[a]);
      return column[a] + w * (column[b] - column[a]);
    }
    return double(NAN);
  };
  // The mean of q over axial strains [e0, e1]: the trapezoids of the rows, the ends interpolated.
  auto mean_q = [&](double e0, double e1) {
    double area = 0.0, e = e0, q = at(r.q, e0);
    for (std::size_t k : shear) {
      if (r.axial[k] <= e0) continue;
      const double e_next = std::min(r.axial[k], e1), q_next = r.axial[k] <= e1 ? r.q[k] : at(r.q, e1);
      area += 0.5 * (q + q_next) * (e_next - e);
      e = e_next;
      q = q_next;
      if (r.axial[k] >= e1) break;
    }
    return area / (e1 - e0);
  };
  const double none = NAN;
  const std::size_t end = shear.empty() ? 0 : shear.back();
  const std::vector<double> values = {
      iso_volumetric,
      whole ? at(r.q, 0.005) : none,
      whole ? at(r.q, 0.01) : none,
      whole ? mean_q(0.01, 0.05) : none,
      whole ? mean_q(0.05, kEndStrain) : none,
      whole ? at(r.volumetric, 0.02) : none,
      whole ? at(r.volumetric, 0.05) : none,
      whole ? r.volumetric[end] : none,
      whole ? r.broken[end] : none,
  };
  return values;
}

// The means over the eight runs in DIR/seed_1 ... DIR/seed_8 (each its trace.csv or crumble's out/).
Observed observe_triaxial(const Case& c, const std::string& dir) {
  std::vector<double> sum(c.quantities.size(), 0.0);
  bool traces = false;
  for (int k = 1; k <= kSpecimens; ++k) {
    const std::string run = dir + "/seed_" + std::to_string(k), trace = trace_in(run);
    traces = traces || !trace.empty();
    const std::vector<double> v = values_of(trace.empty() ? from_run(run + "/out") : from_trace(trace));
    for (std::size_t q = 0; q < v.size(); ++q) sum[q] += v[q] / kSpecimens;
  }
  return in_quantity_order(c, sum, dir + (traces ? "/seed_1 ... seed_8/trace.csv" : "/seed_1 ... seed_8/out/history.csv, breaks.csv"));
}

}  // namespace

std::vector<Case> triaxial_cases() {
  Case c;
  c.name = "triaxial_small";
  c.summary = "The default scene's triaxial test on 8 specimens of 40 of the paper's agglomerates: compressed to "
              "400 kPa, then sheared at mu 0.4 to 10% axial strain; judged on the means over the 8";
  c.family = "triaxial";
  // crumble's means over its runs of the eight specimens as exported; each band 1.5 s (3 s
  // sqrt(1/8 + 1/8): three standard errors of the difference of two means of eight runs, the
  // other code's spread taken as crumble's), s crumble's standard deviation over the eight
  // (docs/ORACLE.md). The spread is that of the specimens: moving seed 1's balls by 1e-9 r moves
  // its values as far.
  auto band = [](const std::string& s) { return "crumble's mean over the 8 specimens; 1.5 s, s = " + s + " over them"; };
  c.quantities = {
      {"isotropic_volumetric_strain", "-", 0.15775725, 0.0142, false, band("0.0095")},
      {"q_at_0.5pct", "Pa", 531307.0, 0.291, true, band("103 kPa (19%)")},
      {"q_at_1pct", "Pa", 851086.0, 0.321, true, band("182 kPa (21%)")},
      {"mean_q_1_to_5pct", "Pa", 1131184.6, 0.371, true, band("280 kPa (25%)")},
      {"mean_q_5_to_10pct", "Pa", 1195454.0, 0.385, true, band("307 kPa (26%)")},
      {"volumetric_strain_at_2pct", "-", -0.00118181, 0.00506, false, band("0.0034")},
      {"volumetric_strain_at_5pct", "-", -0.0189282, 0.0149, false, band("0.0100")},
      {"volumetric_strain_at_end", "-", -0.0367333, 0.0225, false, band("0.0150")},
      {"bonds_broken_at_end", "-", 54.75, 0.896, true, band("32.7 (60%)")},
  };
  c.results = "trace.csv: stage (0 in the isotropic compression, 1 in shearing), axial_strain (-, the platens' "
              "shortening of the specimen since the stage began over its height then, compression positive), "
              "volumetric_strain (-, since the stage began, contraction positive), q (Pa, sigma_1 - sigma_3 from "
              "the wall forces), bonds_broken (bonds broken since the run began); the compression's last row, and "
              "in shearing rows at most 1e-3 of axial strain apart, to 10%; one trace.csv in each of seed_1 ... seed_8";
  c.lammps_cannot = kNoPeer;
  c.yade_cannot = kNoPeer;
  c.observer = observe_triaxial;
  for (int k = 1; k <= kSpecimens; ++k) {
    const Specimen sp = build_specimen(specimen_spec(), std::uint64_t(k));
    const std::string folder = "seed_" + std::to_string(k) + "/";
    c.files.push_back({folder + "scene.toml", triaxial_scene(k, sp)});
    c.files.push_back({folder + "balls.csv", balls_csv(sp)});
    c.files.push_back({folder + "bonds.csv", bonds_csv(sp)});
  }
  return {c};
}

}  // namespace crumble::oracle
