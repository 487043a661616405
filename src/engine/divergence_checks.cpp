// The checks of advance() that stop a diverging run, and their messages (MODEL section 8).
#include "engine/divergence_checks.hpp"

#include <algorithm>
#include <cmath>

#include "core/number_text.hpp"
#include "engine/engine.hpp"

namespace crumble::divergence {

std::string num(double v) { return short_text(v, 3); }

namespace {
// " = X dt_crit" where the critical time step is defined (not for Hertz-Mindlin contacts).
std::string dt_crit_ratio(const Scene& s) {
  const double dtc = critical_time_step(s);
  return std::isfinite(dtc) ? " = " + num(s.dt / dtc) + " dt_crit" : "";
}
}  // namespace

[[noreturn]] void diverged(const Scene& s, DivergenceCause cause, Index ball,
                           const std::string& what, const char* remedy) {
  throw Diverged("diverged at step " + std::to_string(s.step) + ": " +
                     (ball >= 0 ? "ball " + std::to_string(ball) + " " : "") + what + " (dt = " +
                     num(s.dt) + " s" + dt_crit_ratio(s) + "); " + remedy,
                 cause, s.step, ball);
}

Index first_non_finite(const Scene& s) {
  for (std::size_t a = 0; a < s.size(); ++a)
    if (!finite(s.x[a]) || !finite(s.v[a]) || !finite(s.w[a])) return Index(a);
  return -1;
}

// Overlap and wall-crossing tests on the state compute_forces just used (step n). Every ball
// touching a wall or another ball is in the candidate lists (Verlet guarantee, update_neighbors),
// so these lists are enough; ball-ball overlaps, read from the stored normal force, only when
// pairs_too (every kOverlapStride steps).
namespace {
// m, the overlap of a touching pair at its last update: Fn / Kn under the linear law (the
// stored force says it exactly), the stored overlap under contact laws.
double pair_overlap(const Scene& s, std::size_t k) {
  if (!s.pair_extra.empty()) return s.pair_extra[k].Un;
  return s.pairs[k].state.Fn / s.pairs[k].law.Kn;
}
}  // namespace

void check_contacts(const Scene& s, double limit, bool pairs_too) {
  for (const WallPair& p : s.wall_pairs) {
    const Wall& W = s.walls[std::size_t(p.wall)];
    const double r = s.r[p.ball], gap = (s.x[p.ball] - W.point).dot(W.normal);
    if (beyond_wall(gap, r))
      diverged(s, DivergenceCause::left_box, p.ball,
               "went through wall '" + W.name + "' (centre " + num(-gap / r) + " r beyond its plane)",
               kTooSoft);
    if (overlap_too_deep(r - gap, r, limit))
      diverged(s, DivergenceCause::overlap, p.ball,
               "overlaps wall '" + W.name + "' by " + num((r - gap) / r) + " r (limit " +
                   num(limit) + " r)", kTooSoft);
  }
  if (!pairs_too) return;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const Pair& p = s.pairs[k];
    if (!p.state.active) continue;
    const double Un = pair_overlap(s, k), r_small = std::min(s.r[p.i], s.r[p.j]);
    if (overlap_too_deep(Un, r_small, limit))
      diverged(s, DivergenceCause::overlap, p.i,
               "overlaps ball " + std::to_string(p.j) + " by " + num(Un / r_small) +
                   " of the smaller radius (limit " + num(limit) + ")", kTooSoft);
  }
}

double deepest_overlap(const Scene& s) {
  double deepest = 0.0;
  for (const WallPair& p : s.wall_pairs) {
    const Wall& W = s.walls[std::size_t(p.wall)];
    const double r = s.r[p.ball];
    deepest = std::max(deepest, (r - (s.x[p.ball] - W.point).dot(W.normal)) / r);
  }
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const Pair& p = s.pairs[k];
    if (p.state.active) deepest = std::max(deepest, pair_overlap(s, k) / std::min(s.r[p.i], s.r[p.j]));
  }
  return deepest;
}

}  // namespace crumble::divergence
