// The oracle's impact cases as YADE scripts (docs/ORACLE.md, "YADE"): case.py, run as `yade -n -x
// case.py` in the case folder, sets the case up with YADE's Hertz-Mindlin law and writes
// trace.csv in the layout the judge reads.
#pragma once
#include <string>

#include "oracle/oracle.hpp"

namespace crumble::oracle {

// Why a case whose dashpot may pull (MODEL (63) without no_tension) is not exported for YADE.
extern const char* const kYadeDashpotNeverPulls;

// case.py for an impact case YADE expresses (c.impact set, c.yade_cannot empty); throws
// std::invalid_argument otherwise.
std::string impact_yade_script(const Case& c);

}  // namespace crumble::oracle
