#include "specimen/specimen.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "specimen/hcp_template.hpp"
#include "specimen/random.hpp"

namespace crumble {

Specimen build_specimen(const SpecimenSpec& spec, std::uint64_t seed) {
  if (!(spec.removed_fraction >= 0.0 && spec.removed_fraction < 1.0)) {
    throw std::invalid_argument("specimen: removed_fraction must be in [0, 1)");
  }
  Rng rng(seed);
  Specimen s;
  s.exo = pack_exo_spheres(spec, rng);

  // The template's shape does not depend on r; its site and pair counts are fixed.
  const int sites = static_cast<int>(hcp_template(1.0).sites.size());
  const int removed = static_cast<int>(std::lround(spec.removed_fraction * sites));
  const std::size_t n = s.exo.centre.size();
  s.x.reserve(n * static_cast<std::size_t>(sites - removed));
  s.r.reserve(s.x.capacity());
  s.agglomerate.reserve(s.x.capacity());

  std::vector<int> pick(sites);
  std::vector<Index> new_index(sites);
  for (std::size_t a = 0; a < n; ++a) {
    const double R = s.exo.radius[a];
    const double r = R / 5.0;  // ball radius: 1/5 of the agglomerate's (paper 2.1)
    const AgglomerateTemplate t = hcp_template(r);
    const Eigen::Matrix3d Q = random_rotation(rng);
    // Partial Fisher-Yates: the first `removed` entries become a uniform random subset.
    std::iota(pick.begin(), pick.end(), 0);
    for (int k = 0; k < removed; ++k) {
      const int m = k + static_cast<int>(rng.below(static_cast<std::uint64_t>(sites - k)));
      std::swap(pick[k], pick[m]);
    }
    std::fill(new_index.begin(), new_index.end(), Index{0});
    for (int k = 0; k < removed; ++k) new_index[pick[k]] = -1;
    for (int b = 0; b < sites; ++b) {
      if (new_index[b] < 0) continue;
      new_index[b] = static_cast<Index>(s.x.size());
      s.x.push_back(s.exo.centre[a] + Q * t.sites[b]);
      s.r.push_back(r);
      s.agglomerate.push_back(static_cast<Index>(a));
    }
    for (const auto& [b, c] : t.touching) {
      if (new_index[b] >= 0 && new_index[c] >= 0) s.bonds.emplace_back(new_index[b], new_index[c]);
    }
  }
  // Already in (i, j) order (template pairs are, and indices grow with the agglomerate);
  // sorting makes the contract independent of that reasoning.
  std::sort(s.bonds.begin(), s.bonds.end());

  for (const auto& [i, j] : pairs_within(s.x, s.r, 0.0)) {
    if (s.agglomerate[i] == s.agglomerate[j]) continue;
    const double U = s.r[i] + s.r[j] - (s.x[j] - s.x[i]).norm();
    s.max_ball_overlap = std::max(s.max_ball_overlap, U);
    s.max_ball_overlap_rel = std::max(s.max_ball_overlap_rel, U / std::min(s.r[i], s.r[j]));
  }
  return s;
}

}  // namespace crumble
