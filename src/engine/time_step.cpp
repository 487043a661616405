// The critical time step of MODEL (6)-(7).
#include <algorithm>
#include <cmath>

#include "engine/engine.hpp"

namespace crumble {

double critical_time_step(const Scene& s) {
  const std::size_t N = s.size();
  // MODEL (6): K_tran sums the normal (or, if larger, shear) stiffnesses of a ball's contacts and
  // bonds; K_rot the bond rotational stiffnesses plus Ks R^2 of contacts and ks_bar A R^2 of
  // bonds (a bond's shear force also resists rotation through the arm R). Candidate pairs are
  // counted as contacts, so contacts that form during the stage are already covered.
  std::vector<double> kt(N, 0.0), kr(N, 0.0);
  for (const Pair& p : s.pairs) {
    const double k = std::max(p.law.Kn, p.law.Ks);
    kt[p.i] += k; kt[p.j] += k;
    kr[p.i] += p.law.Ks * sq(s.r[p.i]); kr[p.j] += p.law.Ks * sq(s.r[p.j]);
  }
  for (const WallPair& p : s.wall_pairs) {
    kt[p.ball] += std::max(p.Kn, p.Ks);
    kr[p.ball] += p.Ks * sq(s.r[p.ball]);
  }
  for (const Bond& b : s.bonds) {
    if (!b.state.intact) continue;
    const BondParams& q = s.bond_params[std::size_t(b.material)];
    const double k = std::max(q.kn_bar, q.ks_bar) * b.state.A;
    const double rot = q.ks_bar * b.state.J + q.kn_bar * b.state.I;
    kt[b.i] += k; kt[b.j] += k;
    kr[b.i] += rot + q.ks_bar * b.state.A * sq(s.r[b.i]);
    kr[b.j] += rot + q.ks_bar * b.state.A * sq(s.r[b.j]);
  }
  double dt = INFINITY;
  for (std::size_t a = 0; a < N; ++a) {
    if (s.fixed[a] == (kFixTranslation | kFixRotation)) continue;
    // A ball with no neighbour yet: its own stiffness, as if it met a rigid body.
    const double ktran = kt[a] > 0.0 ? kt[a] : std::max(s.kn[a], s.ks[a]);
    const double krot = kr[a] > 0.0 ? kr[a] : s.ks[a] * sq(s.r[a]);
    dt = std::min(dt, std::sqrt(1.0 / (s.inv_m[a] * ktran)));
    dt = std::min(dt, std::sqrt(1.0 / (s.inv_I[a] * krot)));
  }
  return dt;
}

}  // namespace crumble
