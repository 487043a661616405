// The bond family: two balls joined by a parallel bond (Potyondy and Cundall, "A bonded-particle
// model for rock"; MODEL section 3), both held, one drive each (a pull, a slide, a
// counter-rotation, a twist, the spin of one ball about its own centre) to failure. Expected
// values in closed form from the bond's section and stiffness; docs/ORACLE.md has the table.
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "core/number_text.hpp"
#include "oracle/bond_yade.hpp"
#include "oracle/bonded_pair.hpp"
#include "oracle/csv_table.hpp"
#include "oracle/families.hpp"
#include "oracle/paper_materials.hpp"

namespace crumble::oracle {

namespace {

// The bond of the pair (MODEL (22)): Rb = lambda r.
constexpr double kRb = kPaper.lambda * kPairRadius;             // m
constexpr double kA = std::numbers::pi * kRb * kRb;             // m^2
constexpr double kI = std::numbers::pi * kRb * kRb * kRb * kRb / 4.0;  // m^4
constexpr double kJ = 2.0 * kI;                                 // m^4
// Steps of every case: the closed-form failure comes after 25000 steps of its drive.
constexpr std::int64_t kSteps = 27500;

// One drive: the balls' prescribed motion, the rate of the drive coordinate (m/s or rad/s) and
// the closed-form state at failure.
struct Drive {
  const char* name;
  const char* summary;
  PairDrive motion;
  double rate;                    // m/s or rad/s: the drive coordinate per second
  const char *drive_name, *drive_unit, *load_name, *load_unit;
  const char *drive_text, *load_text;  // trace.csv's drive and load columns of the case, in words
  double drive_c, load_c, energy_c;  // at failure: m or rad, N or N m, J
  const char *drive_reason, *load_reason;
  // trace.csv's drive and load as Python over YADE's state s1 and force f, torque t of ball 1
  // (bond_yade.hpp); nullptr where YADE cannot express the failure (kNoYadeMomentStrength).
  const char *yade_drive = nullptr, *yade_load = nullptr;
};

// A step of each drive moves it by 1/25000 = 4e-5 of its value at failure; the state a code
// reports for a step may lead or lag its positions by a step (crumble's bond takes the step's
// increment before the positions move, validation/test_bond_cases.cpp), and codes differ in
// the step they find the strength crossed at.
const char* kStepReason =
    "a step of the drive is 4e-5 of it; 1e-3 leaves a code 25 steps for where in the step it takes its forces and "
    "which step it finds the strength crossed at";

std::vector<Drive> drives() {
  const PaperMaterials& m = kPaper;
  const double r = kPairRadius;
  // Own-centre spin: the contact point of ball 1 slides at W r, so shear and bending grow
  // together (|Fbs| = ks_bar A r theta, |Mbs| = kn_bar I theta); with r = 2 Rb and
  // ks_bar = kn_bar, tau = ks_bar r theta reaches tau_c while sigma = kn_bar Rb theta is half
  // sigma_c. The torque on ball 1 about its centre is r |Fbs| + |Mbs|.
  const double theta_spin = m.tau_c / (m.ks_bar * r);
  return {
      {"bond_tension", "Parallel bond pulled apart at 0.1 m/s to failure (Fbn = sigma_c A)",
       {{0.1, 0, 0}, {0, 0, 0}, {0, 0, 0}}, 0.1, "opening_at_failure", "m", "force_at_failure", "N",
       "the opening |x1 - x0| - 2 r", "the force on ball 1 along -x",
       m.sigma_c / m.kn_bar, m.sigma_c * kA, m.sigma_c * m.sigma_c * kA / (2.0 * m.kn_bar), kStepReason,
       "the last intact step holds sigma_c A less one increment (4e-5)", "s1.pos[0] - 2 * R", "-f[0]"},
      {"bond_shear", "Parallel bond slid across at 0.1 m/s to failure (|Fbs| = tau_c A)",
       {{0, 0.1, 0}, {0, 0, 0}, {0, 0, 0}}, 0.1, "travel_at_failure", "m", "force_at_failure", "N",
       "ball 1's travel along +y", "the force on ball 1 along -y",
       m.tau_c / m.ks_bar, m.tau_c * kA, m.tau_c * m.tau_c * kA / (2.0 * m.ks_bar),
       "a step is 4e-5 of it; the bond's plane turns by travel/(2 r) = 0.025 rad, so the travel at failure is "
       "2 r sinh(tau_c/(2 r ks_bar)), 1e-4 above tau_c/ks_bar; 1e-3 leaves a code 25 steps of centring",
       "the force on the sliding ball along the slide is |Fbs| cos(0.025) + Fbn sin(0.025), within 1e-5 of tau_c A "
       "(the two turns cancel to first order), less one increment (4e-5)", "s1.pos[1]", "-f[1]"},
      {"bond_bending", "Parallel bond bent by counter-rotating balls (200 rad/s each) to failure (|Mbs| = sigma_c I / Rb)",
       {{0, 0, 0}, {0, 0, -200.0}, {0, 0, 200.0}}, 400.0, "rotation_at_failure", "rad", "moment_at_failure", "N m",
       "ball 1's rotation about +z less ball 0's", "the torque on ball 1 about -z",
       m.sigma_c / (m.kn_bar * kRb), m.sigma_c * kI / kRb,
       (m.sigma_c * kI / kRb) * (m.sigma_c * kI / kRb) / (2.0 * m.kn_bar * kI), kStepReason,
       "the last intact step holds sigma_c I / Rb less one increment (4e-5)"},
      {"bond_twist", "Parallel bond twisted at 400 rad/s about its axis to failure (|Mbn| = tau_c J / Rb)",
       {{0, 0, 0}, {0, 0, 0}, {400.0, 0, 0}}, 400.0, "twist_at_failure", "rad", "moment_at_failure", "N m",
       "ball 1's rotation about +x (the bond's axis)", "the torque on ball 1 about -x",
       m.tau_c / (m.ks_bar * kRb), m.tau_c * kJ / kRb,
       (m.tau_c * kJ / kRb) * (m.tau_c * kJ / kRb) / (2.0 * m.ks_bar * kJ), kStepReason,
       "the last intact step holds tau_c J / Rb less one increment (4e-5)"},
      {"bond_spin", "Parallel bond in shear and bending at once: one ball spun about its own centre at 200 rad/s, "
                    "failing in shear (tau_c) with the bending stress at sigma_c / 2",
       {{0, 0, 0}, {0, 0, 0}, {0, 0, 200.0}}, 200.0, "rotation_at_failure", "rad", "torque_at_failure", "N m",
       "ball 1's rotation about +z", "the torque on ball 1 about -z",
       theta_spin, m.tau_c * kA * r + m.kn_bar * kI * theta_spin,
       m.tau_c * m.tau_c * kA / (2.0 * m.ks_bar) + 0.5 * m.kn_bar * kI * theta_spin * theta_spin, kStepReason,
       "the torque r |Fbs| + |Mbs| on the spun ball; the last intact step is one increment (4e-5) below",
       "s1.rot()[2]", "-t[2]"},
  };
}

// Debian 12's LAMMPS (29 Sep 2021) has no BPM package: its bond styles carry a central force.
const char* kNoMomentBond =
    "Debian 12's LAMMPS has no bond with a shear force or moments (no BPM package; its bond styles are central), "
    "so of the bond cases it runs bond_tension only";

// The pull as a LAMMPS deck: bond_style harmonic, E = K (r - r0)^2, is the bond's normal spring
// for K = kn_bar A / 2, and fix bond/break breaks it past r0 + sigma_c / kn_bar, where
// Fbn = sigma_c A; both atoms held by fix move.
std::string tension_deck(const Case& c, const Drive& d) {
  const PaperMaterials& m = kPaper;
  const double r0 = 2.0 * kPairRadius;
  std::ostringstream s;
  s << deck_comment(c.name, c.summary, "lammps", "lmp -in in.lammps") << "units si\natom_style hybrid sphere bond\natom_modify map array\nboundary f f f\ncomm_modify vel yes\n"
    << "region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box\n"
    << "create_box 1 box bond/types 1 extra/bond/per/atom 1 extra/special/per/atom 1\n"
    << "create_atoms 1 single 0 0 0 units box\ncreate_atoms 1 single " << exact_text(r0) << " 0 0 units box\n"
    << "set atom * diameter " << exact_text(2.0 * kPairRadius) << " density " << exact_text(m.density) << "\n"
    << "pair_style zero " << exact_text(2.0 * r0) << "\npair_coeff * *\n"
    << "bond_style harmonic\nbond_coeff 1 " << exact_text(m.kn_bar * kA / 2.0) << " " << exact_text(r0) << "\n"
    << "special_bonds lj/coul 0 1 1\ncreate_bonds single/bond 1 1 2\n"
    << "group ball0 id 1\ngroup ball1 id 2\n"
    << "fix hold ball0 move linear 0 0 0 units box\n"
    << "fix pull ball1 move linear " << exact_text(d.motion.v1[0]) << " 0 0 units box\n"
    << "fix break all bond/break 1 1 " << exact_text(r0 + m.sigma_c / m.kn_bar) << "\n"
    << "timestep " << exact_text(kPairDt) << "\ncompute bond_energy all pe bond\n"
    << "variable t equal time\nvariable u equal x[2]-x[1]-" << exact_text(r0) << "\nvariable f equal -fx[2]\n"
    << "variable e equal c_bond_energy\nvariable b equal f_break[2]\n"
    << "fix trace all print 1 \"${t},${u},${f},${e},${b}\" file trace.csv screen no title \"time,drive,load,energy,broken\"\n"
    << "thermo 5000\nrun " << kSteps << "\n";
  return s.str();
}

// The state at failure: the last row before the bond is reported broken.
struct Failure {
  double drive = NAN, load = NAN, energy = NAN, failures = 0;
};

// trace.csv: time, drive, load, energy, broken (docs/ORACLE.md).
Failure from_trace(const std::string& path) {
  const Table t = read_table(path);
  const std::size_t cd = t.col("drive"), cl = t.col("load"), ce = t.col("energy"), cb = t.col("broken");
  Failure f;
  for (std::size_t k = 0; k < t.rows.size(); ++k) {
    if (t.rows[k][cb] == 0.0) continue;
    if (k == 0) throw std::runtime_error(path + ": the bond is broken in the first row");
    const std::vector<double>& last = t.rows[k - 1];
    f.drive = last[cd];
    f.load = last[cl];
    f.energy = last[ce];
    f.failures = 1;
    break;
  }
  return f;
}

// crumble's run folder: history.csv (a row per step) and breaks.csv. The held balls move by
// rate dt a step, so the drive is rate t; the load is the work the holding agent did over the
// last intact step (E_boundary, MODEL (51)) per drive moved; the energy is the bond's (dE_bond).
Failure from_run(const std::string& out, double rate) {
  const Table h = read_table(out + "/history.csv");
  const Table b = read_table(out + "/breaks.csv", true);
  const std::size_t ct = h.col("time"), cn = h.col("bonds_intact"), cw = h.col("E_boundary"), ce = h.col("dE_bond");
  Failure f;
  f.failures = double(b.rows.size());
  for (std::size_t k = 2; k < h.rows.size(); ++k) {
    if (h.rows[k][cn] != 0.0) continue;
    const std::vector<double>&last = h.rows[k - 1], &before = h.rows[k - 2];
    f.drive = rate * last[ct];
    f.load = (last[cw] - before[cw]) / (rate * (last[ct] - before[ct]));
    f.energy = last[ce];
    break;
  }
  return f;
}

Observed observe_bond(const Case& c, const std::string& dir) {
  double rate = NAN;
  for (const Drive& d : drives())
    if (c.name == d.name) rate = d.rate;
  const std::string trace = trace_in(dir);
  const Failure f = trace.empty() ? from_run(dir + "/out", rate) : from_trace(trace);
  return in_quantity_order(c, {f.drive, f.load, f.energy, f.failures},
                           trace.empty() ? dir + "/out/history.csv, " + dir + "/out/breaks.csv" : trace);
}

}  // namespace

std::vector<Case> bond_cases() {
  std::vector<Case> v;
  for (const Drive& d : drives()) {
    Case c;
    c.name = d.name;
    c.summary = d.summary;
    c.family = "bond";
    c.quantities = {
        {d.drive_name, d.drive_unit, d.drive_c, 1e-3, true, d.drive_reason},
        {d.load_name, d.load_unit, d.load_c, 1e-3, true, d.load_reason},
        {"energy_at_failure", "J", d.energy_c, 2e-3, true, "the bond's elastic energy is quadratic in its load: twice the load's tolerance"},
        {"failures", "-", 1.0, 0.0, false, "the bond breaks once, before the drive reaches 1.1 times its closed-form failure"},
    };
    c.results = std::string("trace.csv: time (s), drive (") + d.drive_unit + ", " + d.drive_text + "), load (" +
                d.load_unit + ", " + d.load_text + "), energy (J, the bond's elastic energy), broken (0 while the bond "
                "holds, 1 from the step it breaks), one row per step";
    if (c.name == "bond_tension") c.lammps = tension_deck(c, d);
    else c.lammps_cannot = kNoMomentBond;
    if (d.yade_drive)
      c.yade = bond_yade_script(deck_comment(c.name, c.summary, "yade", "yade -n -x case.py"), d.motion, d.yade_drive,
                                d.yade_load, kSteps);
    else
      c.yade_cannot = kNoYadeMomentStrength;
    c.observer = observe_bond;
    c.scene = bonded_pair_scene(scene_comment(c.name, c.summary), d.motion, kSteps);
    v.push_back(std::move(c));
  }
  return v;
}

}  // namespace crumble::oracle
