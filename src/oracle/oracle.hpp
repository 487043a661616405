// crumble as a test oracle for other DEM codes: published single-contact cases with their
// expected quantities and tolerances, exported as a crumble scene or a LAMMPS input deck, and a
// judge that reads what the other code wrote (docs/ORACLE.md has the layouts).
#pragma once
#include <string>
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
struct Case {
  std::string name, summary;
  std::string material;
  double E = 0, nu = 0, rho = 0;  // Pa, -, kg/m^3 of the sphere (the plane is rigid)
  double R = 0;                   // m
  double vn = 0, vt = 0;          // m/s, incident speed toward the plane and along +x
  double mu = 0, e = 1;
  double dt = 0;                  // s, 1/2000 of Hertz's contact duration
  long steps = 0;                 // enough to leave the plane
  std::vector<Quantity> quantities;
  std::string lammps_cannot;      // empty: Debian 12's LAMMPS can run it; else why not
  std::string yade_cannot;        // empty: YADE 2023.02a can run it (oracle/yade_script.hpp); else why not
};

const std::vector<Case>& cases();
const Case* find_case(const std::string& name);

std::string crumble_scene(const Case& c);  // scene.toml
std::string lammps_deck(const Case& c);    // in.lammps (only where lammps_cannot is empty)
std::string expected_json(const Case& c);  // expected.json

// What a run of the case shows, from DIR/trace.csv (time,force,vn,vt,spin: the other code's,
// docs/ORACLE.md) or, without it, from crumble's run folder DIR/out (walls.csv, final.csv).
// Throws std::runtime_error naming the file and what is missing.
struct Observed {
  std::vector<std::pair<std::string, double>> values;  // by quantity name
  std::string source;                                   // the files read
};
Observed observe(const Case& c, const std::string& dir);

// Prints one line per quantity (expected, observed, tolerance, PASS/FAIL) and a count line;
// returns the number of failures.
int judge(const Case& c, const Observed& o, std::FILE* out);

}  // namespace crumble::oracle
