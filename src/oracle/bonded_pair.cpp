#include "oracle/bonded_pair.hpp"

#include <sstream>

#include "core/number_text.hpp"
#include "oracle/paper_materials.hpp"

namespace crumble::oracle {

namespace {
std::string vec_text(const std::array<double, 3>& v) { return exact_vector_text(v[0], v[1], v[2]); }
}  // namespace

std::string bonded_pair_scene(const std::string& comment, const PairDrive& d, std::int64_t steps) {
  std::ostringstream s;
  s << comment << "[run]\ndt = " << exact_text(kPairDt) << "\nlocal_damping = 0.0\n\n"
    << paper_material_tables() << "\n"
    << "[[ball]]\nmaterial = \"ball\"\nposition = [0, 0, 0]\nradius = " << exact_text(kPairRadius)
    << "\nangular_velocity = " << vec_text(d.w0) << "\nfixed = true\n\n"
    << "[[ball]]\nmaterial = \"ball\"\nposition = " << vec_text({2.0 * kPairRadius, 0.0, 0.0})
    << "\nradius = " << exact_text(kPairRadius) << "\nvelocity = " << vec_text(d.v1)
    << "\nangular_velocity = " << vec_text(d.w1) << "\nfixed = true\n\n"
    << "[[bond]]\nballs = [0, 1]\nmaterial = \"pb\"\n\n"
    << "[[stage]]\nname = \"drive\"\nkind = \"free\"\nsteps = " << steps << "\n\n"
    << "[output]\nhistory_every = 1\n";
  return s.str();
}

}  // namespace crumble::oracle
