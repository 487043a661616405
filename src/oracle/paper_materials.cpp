#include "oracle/paper_materials.hpp"

#include <sstream>

#include "core/number_text.hpp"

namespace crumble::oracle {

std::string paper_material_tables() {
  const PaperMaterials& p = kPaper;
  std::ostringstream s;
  s << "[[material]]\nname = \"ball\"\ndensity = " << exact_text(p.density) << "\nkn = " << exact_text(p.kn)
    << "\nks = " << exact_text(p.ks) << "\nfriction = " << exact_text(p.friction) << "\n\n"
    << "[[bond_material]]\nname = \"pb\"\nkn = " << exact_text(p.kn_bar) << "\nks = " << exact_text(p.ks_bar)
    << "\nnormal_strength = " << exact_text(p.sigma_c) << "\nshear_strength = " << exact_text(p.tau_c)
    << "\nradius_factor = " << exact_text(p.lambda) << "\n";
  return s.str();
}

}  // namespace crumble::oracle
