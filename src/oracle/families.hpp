// The oracle's case families, each in its own file (docs/ORACLE.md): cases() lists them in
// this order.
#pragma once
#include <vector>

#include "oracle/oracle.hpp"

namespace crumble::oracle {

// Chung and Ooi's sphere-on-plane impacts (impact_cases.cpp).
std::vector<Case> impact_cases();
// Two balls joined by a parallel bond, driven to failure in one mode each (bond_cases.cpp).
std::vector<Case> bond_cases();
// One agglomerate crushed between two platens (crush_cases.cpp).
std::vector<Case> crush_cases();
// The default scene's triaxial test on its written-out specimen (triaxial_cases.cpp).
std::vector<Case> triaxial_cases();

}  // namespace crumble::oracle
