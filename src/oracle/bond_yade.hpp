// The bonded pair of the oracle's bond cases as a YADE script (docs/ORACLE.md, "YADE"):
// case.py, run as `yade -n -x case.py` in the case folder, joins the two held balls by YADE's
// cohesive contact (CohFrictMat, Law2_ScGeom6D_CohFrictPhys_CohesionMoment) with the stiffness
// and strengths of the parallel bond (MODEL section 3), drives ball 1 as the case does and
// writes trace.csv in the bond family's layout.
#pragma once
#include <cstdint>
#include <string>

#include "oracle/bonded_pair.hpp"

namespace crumble::oracle {

// What YADE 2023.02a's cohesive contact cannot express: failure by a moment.
extern const char* const kNoYadeMomentStrength;

// case.py for the pair driven by `d` for `steps` steps of kPairDt. `drive` and `load` are the
// Python expressions of trace.csv's drive and load columns, over `s1` (ball 1's state), `f`
// and `t` (the force and torque on ball 1) and R (the balls' radius).
std::string bond_yade_script(const std::string& comment, const PairDrive& d, const std::string& drive,
                             const std::string& load, std::int64_t steps);

}  // namespace crumble::oracle
