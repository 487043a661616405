// What a history row reports (MODEL sections 5-7): strains and stresses from the box walls, bond and
// fragment breakage, and the energy ledger.
#pragma once
#include <string>
#include <vector>

#include "breakage/fragments.hpp"
#include "engine/engine.hpp"

namespace crumble {

// The reference state of a stage: box and breakage at its start.
struct StageReference {
  Vec3 L0 = Vec3::Zero();               // m, box lengths at the stage start
  std::int64_t bonds_intact0 = 0;       // N_p: bonds intact at the stage start
  std::vector<Fragment> fragments0;     // initial PSD for B_r
};

struct BoxStress {
  Vec3 L = Vec3::Zero();       // m, current box lengths
  Vec3 sigma = Vec3::Zero();   // Pa, mean normal stress on the two walls of each axis
  double sigma_wall[6] = {};   // Pa, each wall, compressive positive
};

// Wall stresses from the current wall areas (product of the other two box lengths), with the
// walls taken back by back_dt along their last velocity: 0 between compute_forces and advance
// (the servo), dt after advance (history rows, which report the state at the forces' step).
BoxStress box_stress(const Scene& s, double back_dt = 0.0);

struct Row {
  std::int64_t step = 0;
  double time = 0.0;
  std::string stage;
  double axial_strain = 0, volumetric_strain = 0;
  double sigma_1 = 0, sigma_3 = 0, q = 0, p = 0, stress_ratio = 0;
  std::int64_t bonds_intact = 0;
  // NaN (an empty field) where the index does not apply: no bond intact at the stage start
  // (B_b), no bond or an initial PSD not coarser than d_u (B_r).
  double bond_broken_ratio = 0, breakage_index = 0, breakage_index_hardin = 0;
  std::int64_t fragments = 0;
  EnergyLedger E;
};

std::int64_t count_intact(const Scene& s);
// Intact bonds whose stress has reached a strength (only possible while breakage is suspended).
std::int64_t count_overstressed(const Scene& s);
Fragments scene_fragments(const Scene& s);
// A history row, called after advance(): it reports step n, whose forces were just applied.
// du: m, the lower size of B_r.
Row measure(Simulation& sim, const std::string& stage, const StageReference& ref,
            const Fragments& now, double du);

}  // namespace crumble
