// The contact passes of a scene with contact laws (engine/contact_law_pass.cpp).
#pragma once
#include "energy/energy_ledger.hpp"
#include "engine/scene.hpp"

namespace crumble {

void law_contact_pass(Scene& s, EnergyLedger& E);  // ball-ball pairs, in pair order
void law_wall_pass(Scene& s, EnergyLedger& E);     // ball-wall pairs, in (wall, ball) order
double law_contact_energy(const Scene& s);         // J, MODEL (54) and (59) over the contacts

}  // namespace crumble
