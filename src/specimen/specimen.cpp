#include "specimen/specimen.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "specimen/hcp_template.hpp"

namespace crumble {

void add_agglomerate(Specimen& s, const Vec3& centre, double R, int removed, Index id, Rng& rng) {
  const double r = R / 5.0;  // ball radius: 1/5 of the agglomerate's (paper 2.1)
  const AgglomerateTemplate t = hcp_template(r);
  const int sites = static_cast<int>(t.sites.size());
  const Eigen::Matrix3d Q = random_rotation(rng);
  // Partial Fisher-Yates: the first `removed` entries become a uniform random subset.
  std::vector<int> pick(sites);
  std::iota(pick.begin(), pick.end(), 0);
  for (int k = 0; k < removed; ++k) {
    const int m = k + static_cast<int>(rng.below(static_cast<std::uint64_t>(sites - k)));
    std::swap(pick[k], pick[m]);
  }
  std::vector<Index> new_index(sites, Index{0});
  for (int k = 0; k < removed; ++k) new_index[pick[k]] = -1;
  for (int b = 0; b < sites; ++b) {
    if (new_index[b] < 0) continue;
    new_index[b] = static_cast<Index>(s.x.size());
    s.x.push_back(centre + Q * t.sites[b]);
    s.r.push_back(r);
    s.agglomerate.push_back(id);
  }
  for (const auto& [b, c] : t.touching) {
    if (new_index[b] >= 0 && new_index[c] >= 0) s.bonds.emplace_back(new_index[b], new_index[c]);
  }
}

Specimen build_specimen(const SpecimenSpec& spec, std::uint64_t seed) {
  if (!(spec.removed_fraction >= 0.0 && spec.removed_fraction < 1.0)) {
    throw std::invalid_argument("specimen: removed_fraction must be in [0, 1)");
  }
  Rng rng(seed);
  Specimen s;
  s.exo = pack_exo_spheres(spec, rng);

  const int removed = static_cast<int>(std::lround(spec.removed_fraction * kTemplateSites));
  const std::size_t n = s.exo.centre.size();
  s.x.reserve(n * static_cast<std::size_t>(kTemplateSites - removed));
  s.r.reserve(s.x.capacity());
  s.agglomerate.reserve(s.x.capacity());
  for (std::size_t a = 0; a < n; ++a)
    add_agglomerate(s, s.exo.centre[a], s.exo.radius[a], removed, static_cast<Index>(a), rng);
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
