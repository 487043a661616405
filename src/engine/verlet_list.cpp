// The Verlet lists: candidate ball-ball and ball-wall pairs within the skin, rebuilt when some
// ball or wall has moved far enough that a pair outside the lists could touch (MODEL section 1),
// and the contact law each new pair gets from the two balls and the stage (MODEL section 2).
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "engine/engine.hpp"

namespace crumble {

LinearContactParams pair_params(const Scene& s, Index i, Index j) {
  // MODEL section 5: the stage's intra_friction inside one agglomerate, its friction between
  // the rest, the materials' min(mu_i, mu_j) where the stage gives neither.
  double mu = std::min(s.mu[i], s.mu[j]);
  const bool same = s.agglomerate[i] >= 0 && s.agglomerate[i] == s.agglomerate[j];
  if (same && s.stage_intra_friction >= 0.0) mu = s.stage_intra_friction;
  else if (s.stage_friction >= 0.0) mu = s.stage_friction;
  return {in_series(s.kn[i], s.kn[j]), in_series(s.ks[i], s.ks[j]), mu};
}

void refresh_pair_friction(Scene& s) {
  for (Pair& p : s.pairs) p.law.mu = pair_params(s, p.i, p.j).mu;
}

namespace {

// The law index of a pair and of a ball-wall pair, by the layout of Scene::contact_laws.
ContactExtra new_extra(const Scene& s, Index i, Index j) {
  ContactExtra x;
  x.law = std::uint32_t(s.material[i]) * s.law_materials + s.material[j];
  return x;
}
ContactExtra new_wall_extra(const Scene& s, Index ball, int wall) {
  ContactExtra x;
  x.law = s.law_materials * s.law_materials +
          std::uint32_t(s.material[ball]) * std::uint32_t(s.walls.size()) + std::uint32_t(wall);
  return x;
}
bool linear(const Scene& s, const ContactExtra& x) { return s.contact_laws[x.law].model == ContactModel::linear; }

}  // namespace

// A Hertz-Mindlin pair has no linear stiffnesses (its balls give none): Kn = Ks = 0.
Pair new_pair(const Scene& s, Index i, Index j) {
  LinearContactParams c = pair_params(s, i, j);
  if (!s.contact_laws.empty() && !linear(s, new_extra(s, i, j))) c.Kn = c.Ks = 0.0;
  const bool same = s.agglomerate[i] >= 0 && s.agglomerate[i] == s.agglomerate[j];
  return Pair{i, j, c, same, ContactState{}};
}

WallPair new_wall_pair(const Scene& s, Index ball, int wall) {
  const Wall& W = s.walls[std::size_t(wall)];
  WallPair p{ball, wall, in_series(s.kn[ball], W.kn), in_series(s.ks[ball], W.ks),
             std::min(s.mu[ball], W.mu), ContactState{}};
  if (!s.contact_laws.empty() && !linear(s, new_wall_extra(s, ball, wall))) p.Kn = p.Ks = 0.0;
  return p;
}

void update_neighbors(Simulation& sim, bool force) {
  Scene& s = sim.scene;
  VerletState& V = sim.verlet;
  const std::size_t N = s.size();
  if (!force && V.x_ref.size() == N && V.wall_ref.size() == s.walls.size()) {
    double ball2 = 0.0, wall2 = 0.0;
    for (std::size_t a = 0; a < N; ++a) ball2 = std::max(ball2, (s.x[a] - V.x_ref[a]).squaredNorm());
    for (std::size_t k = 0; k < s.walls.size(); ++k)
      wall2 = std::max(wall2, (s.walls[k].point - V.wall_ref[k]).squaredNorm());
    // Two balls closing by at most 2 d_ball, a ball and a wall by d_ball + d_wall: while these
    // stay below the skin no pair outside the list can touch.
    const double db = std::sqrt(ball2), dw = std::sqrt(wall2);
    if (2.0 * db < V.skin && db + dw < V.skin) return;
  }
  ++V.rebuilds;
  V.grid.find_pairs(s.x, s.r, V.skin, V.scratch);
  // Merge: both lists are sorted by (i, j); surviving pairs keep their springs.
  // A scene with contact laws keeps each pair's ContactExtra beside it, merged the same way.
  const bool laws = !s.contact_laws.empty();
  std::vector<Pair> merged;
  std::vector<ContactExtra> extra;
  merged.reserve(V.scratch.size());
  if (laws) extra.reserve(V.scratch.size());
  std::size_t o = 0;
  for (const auto& [i, j] : V.scratch) {
    while (o < s.pairs.size() && std::make_pair(s.pairs[o].i, s.pairs[o].j) < std::make_pair(i, j)) ++o;
    const bool kept = o < s.pairs.size() && s.pairs[o].i == i && s.pairs[o].j == j;
    merged.push_back(kept ? s.pairs[o] : new_pair(s, i, j));
    if (laws) extra.push_back(kept ? s.pair_extra[o] : new_extra(s, i, j));
  }
  s.pairs.swap(merged);
  s.pair_extra.swap(extra);

  std::vector<WallPair> wall_merged;
  std::vector<ContactExtra> wall_extra;
  std::size_t ow = 0;
  for (int k = 0; k < int(s.walls.size()); ++k)
    for (std::size_t a = 0; a < N; ++a) {
      if (wall_gap(s.walls[std::size_t(k)], s.x[a], s.r[a]) >= V.skin) continue;
      const auto key = std::make_pair(k, Index(a));
      while (ow < s.wall_pairs.size() &&
             std::make_pair(s.wall_pairs[ow].wall, s.wall_pairs[ow].ball) < key) ++ow;
      const bool kept = ow < s.wall_pairs.size() && s.wall_pairs[ow].wall == k && s.wall_pairs[ow].ball == Index(a);
      wall_merged.push_back(kept ? s.wall_pairs[ow] : new_wall_pair(s, Index(a), k));
      if (laws) wall_extra.push_back(kept ? s.wall_pair_extra[ow] : new_wall_extra(s, Index(a), k));
    }
  s.wall_pairs.swap(wall_merged);
  s.wall_pair_extra.swap(wall_extra);
  V.x_ref = s.x;
  V.wall_ref.resize(s.walls.size());
  for (std::size_t k = 0; k < s.walls.size(); ++k) V.wall_ref[k] = s.walls[k].point;
}

}  // namespace crumble
