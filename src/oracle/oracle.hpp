// crumble as a test oracle for other DEM codes: cases with their expected quantities and
// tolerances, exported as a crumble scene (and a LAMMPS input deck or a YADE script where those
// codes can express the case), and a judge that reads what the other code wrote (docs/ORACLE.md has the layouts).
// The cases come in families (families.hpp: impact_cases.cpp, bond_cases.cpp, crush_cases.cpp); a case holds
// what every family shares, and its family's observer reads a run of it.
#pragma once
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace crumble::oracle {

// One judged quantity: the expected value, the tolerance (relative or absolute) and its reason.
struct Quantity {
  std::string name, unit;
  double expected = 0.0, tolerance = 0.0;
  bool relative = true;
  std::string reason;
};

// A sphere hitting a rigid plane z = 0 (Chung and Ooi's tests 2-4, "Benchmark tests for
// verifying discrete element modelling codes at particle impact level"): Hertz-Mindlin with
// Coulomb friction, dashpots from the restitution e (1: none), no gravity, no local damping.
struct Impact {
  std::string material;
  double E = 0, nu = 0, rho = 0;  // Pa, -, kg/m^3 of the sphere (the plane is rigid)
  double R = 0;                   // m
  double vn = 0, vt = 0;          // m/s, incident speed toward the plane and along +x
  double mu = 0, e = 1;
  double dt = 0;                  // s, 1/2000 of Hertz's contact duration
  long steps = 0;                 // enough to leave the plane
};

// What a run of a case shows: one value per quantity (NaN where the run does not show it),
// and the files read.
struct Observed {
  std::vector<std::pair<std::string, double>> values;  // by quantity name
  std::string source;
};

struct Case;
// Reads a run of the case in DIR: the other code's DIR/trace.csv (the family's layout,
// docs/ORACLE.md) or, without it, crumble's run folder DIR/out. Throws std::runtime_error
// naming the file and what is missing.
using Observer = Observed (*)(const Case& c, const std::string& dir);

struct Case {
  std::string name, summary;
  std::string family;                 // impact, bond, crush, triaxial
  std::string scene;                  // scene.toml: the case for crumble; empty where `files` hold a scene per run
  std::string lammps;                 // in.lammps; empty where lammps_cannot says why
  std::vector<Quantity> quantities;
  std::string results;                // expected.json's "results": the trace.csv layout, in words
  std::string lammps_cannot;          // empty: Debian 12's LAMMPS can run it; else why not
  std::string yade;                   // case.py; empty where yade_cannot says why
  std::vector<std::pair<std::string, std::string>> files;  // (name, text) written beside every export: the packing
  std::string yade_cannot;            // empty: YADE 2023.02a can run it (impact_yade.hpp, bond_yade.hpp); else why not
  Observer observer = nullptr;
  std::optional<Impact> impact;       // the impact family's parameters
};

const std::vector<Case>& cases();
const Case* find_case(const std::string& name);

std::string expected_json(const Case& c);  // expected.json

// The family's observer on DIR.
Observed observe(const Case& c, const std::string& dir);

// Prints one line per quantity (expected, observed, tolerance, PASS/FAIL) and a count line;
// returns the number of failures.
int judge(const Case& c, const Observed& o, std::FILE* out);

// For the families. The comment lines that open an exported crumble scene, and a peer's deck
// or script (peer: the --for value; run: the command that runs it in the case folder): the
// case's summary, and how to run and judge it.
std::string scene_comment(const std::string& name, const std::string& summary);
std::string deck_comment(const std::string& name, const std::string& summary, const std::string& peer,
                         const std::string& run);
// The end of a YADE script: writes its list `rows` to trace.csv under the header `columns`
// (comma-separated), each number with 17 significant digits.
std::string yade_trace_writer(const std::string& columns);
// DIR/trace.csv when the other code wrote one there, else empty (crumble's run folder is read).
std::string trace_in(const std::string& dir);
// The values in the order of c.quantities, named by them, read from `source`.
Observed in_quantity_order(const Case& c, const std::vector<double>& values, std::string source);

}  // namespace crumble::oracle
