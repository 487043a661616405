// The materials of Table 1 of "The Influence of Contact Friction on the Breakage Behavior of
// Brittle Granular Materials using DEM" (the values of scenes/paper_triaxial.toml), for the
// oracle's bonded cases, and their [[material]] and [[bond_material]] tables as scene text.
#pragma once
#include <string>

namespace crumble::oracle {

struct PaperMaterials {
  double density = 2600.0;       // kg/m^3, ball
  double kn = 4.0e6, ks = 4.0e6;  // N/m, ball normal and shear stiffness (linear contact)
  double friction = 0.5;         // ball-ball
  double kn_bar = 4.0e12, ks_bar = 4.0e12;  // N/m^3, bond stiffness per area
  double sigma_c = 1.0e8, tau_c = 1.0e8;    // Pa, bond normal and shear strength
  double lambda = 0.5;                      // bond radius / smaller ball radius
};
inline constexpr PaperMaterials kPaper{};

// [[material]] "ball" and [[bond_material]] "pb" with these values.
std::string paper_material_tables();

}  // namespace crumble::oracle
