#include "specimen/specimen_csv.hpp"

#include "core/number_text.hpp"

namespace crumble {

std::string balls_csv(const Specimen& s) {
  std::string t = "x,y,z,r,agg\n";
  for (std::size_t k = 0; k < s.x.size(); ++k)
    t += exact_text(s.x[k].x()) + "," + exact_text(s.x[k].y()) + "," + exact_text(s.x[k].z()) + "," +
         exact_text(s.r[k]) + "," + std::to_string(s.agglomerate[k]) + "\n";
  return t;
}

std::string bonds_csv(const Specimen& s) {
  std::string t = "i,j\n";
  for (const auto& [i, j] : s.bonds) t += std::to_string(i) + "," + std::to_string(j) + "\n";
  return t;
}

}  // namespace crumble
