// The oracle's case families, each in its own file (docs/ORACLE.md): cases() lists them in
// this order.
#pragma once
#include <vector>

#include "oracle/oracle.hpp"

namespace crumble::oracle {

// Chung and Ooi's sphere-on-plane impacts (impact_cases.cpp).
std::vector<Case> impact_cases();

}  // namespace crumble::oracle
