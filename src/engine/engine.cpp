#include "engine/engine.hpp"

#include "core/lanes_avx512.hpp"
#include "physics/damping_local.hpp"
#include "physics/leapfrog.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace crumble {

LinearContactParams pair_params(const Scene& s, Index i, Index j) {
  double mu = std::min(s.mu[i], s.mu[j]);
  if (s.stage_friction >= 0.0) {
    const bool same = s.agglomerate[i] >= 0 && s.agglomerate[i] == s.agglomerate[j];
    mu = (same && s.stage_intra_friction >= 0.0) ? s.stage_intra_friction : s.stage_friction;
  }
  return {in_series(s.kn[i], s.kn[j]), in_series(s.ks[i], s.ks[j]), mu};
}

void refresh_pair_friction(Scene& s) {
  for (Pair& p : s.pairs) p.law.mu = pair_params(s, p.i, p.j).mu;
}

namespace {

Pair new_pair(const Scene& s, Index i, Index j) {
  const LinearContactParams c = pair_params(s, i, j);
  const bool same = s.agglomerate[i] >= 0 && s.agglomerate[i] == s.agglomerate[j];
  return Pair{i, j, c, same, ContactState{}};
}

WallPair new_wall_pair(const Scene& s, Index ball, int wall) {
  const Wall& W = s.walls[std::size_t(wall)];
  return WallPair{ball, wall, in_series(s.kn[ball], W.kn), in_series(s.ks[ball], W.ks),
                  std::min(s.mu[ball], W.mu), ContactState{}};
}

// Distance from a ball's surface to a wall plane (negative: overlap), m.
double wall_gap(const Wall& W, const Vec3& x, double r) { return (x - W.point).dot(W.normal) - r; }

}  // namespace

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
  std::vector<Pair> merged;
  merged.reserve(V.scratch.size());
  std::size_t o = 0;
  for (const auto& [i, j] : V.scratch) {
    while (o < s.pairs.size() && std::make_pair(s.pairs[o].i, s.pairs[o].j) < std::make_pair(i, j)) ++o;
    if (o < s.pairs.size() && s.pairs[o].i == i && s.pairs[o].j == j) merged.push_back(s.pairs[o]);
    else merged.push_back(new_pair(s, i, j));
  }
  s.pairs.swap(merged);

  std::vector<WallPair> wall_merged;
  std::size_t ow = 0;
  for (int k = 0; k < int(s.walls.size()); ++k)
    for (std::size_t a = 0; a < N; ++a) {
      if (wall_gap(s.walls[std::size_t(k)], s.x[a], s.r[a]) >= V.skin) continue;
      const auto key = std::make_pair(k, Index(a));
      while (ow < s.wall_pairs.size() &&
             std::make_pair(s.wall_pairs[ow].wall, s.wall_pairs[ow].ball) < key) ++ow;
      if (ow < s.wall_pairs.size() && s.wall_pairs[ow].wall == k && s.wall_pairs[ow].ball == Index(a))
        wall_merged.push_back(s.wall_pairs[ow]);
      else
        wall_merged.push_back(new_wall_pair(s, Index(a), k));
    }
  s.wall_pairs.swap(wall_merged);
  V.x_ref = s.x;
  V.wall_ref.resize(s.walls.size());
  for (std::size_t k = 0; k < s.walls.size(); ++k) V.wall_ref[k] = s.walls[k].point;
}

double critical_time_step(const Scene& s) {
  const std::size_t N = s.size();
  // SPEC 1: K_tran sums the normal (or, if larger, shear) stiffnesses of a ball's contacts and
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

namespace {

PairKinematics kinematics(const Scene& s, Index i, Index j) {
  return {s.x[i], s.x[j], s.v[i], s.v[j], s.w[i], s.w[j], s.r[i], s.r[j]};
}

// The kinematics of W pairs (i[a], j[a]) on lanes, read straight from the ball arrays.
template <class L>
PairLanes<L> scene_lanes(const Scene& s, const Index* i, const Index* j) {
  auto of3 = [&](const std::vector<Vec3>& u, const Index* b) {
    return gather3<L>([&](int a) -> const Vec3& { return u[std::size_t(b[a])]; });
  };
  auto of = [&](const Index* b) { return gather<L>([&](int a) { return s.r[std::size_t(b[a])]; }); };
  return {of3(s.x, i), of3(s.x, j), of3(s.v, i), of3(s.v, j), of3(s.w, i), of3(s.w, j), of(i), of(j)};
}

// The passes below are written once over the lane type L and instantiated three times: with
// Lane2 in functions for any x86-64 CPU, with Lane4 in functions with the "avx" target
// (core/lanes_avx.hpp) and with Lane8 in functions with the AVX-512 target
// (core/lanes_avx512.hpp); compute_forces calls one set (kernels).
// flatten: the kernels and their helpers inline into the loops (and so become AVX code in the
// AVX pair); out of line, g++ -O2 passes the kinematics and the results through memory at
// every call. Inlining is value-neutral (-ffp-contract=off). Splitting a loop into a compute
// pass storing per-pair forces and an in-order scatter pass measured 2-3% slower than these
// fused loops (validation/bench/README.md).

// Overlapping pairs are stepped W at a time (contact_linear_steps, W lanes) and applied in
// pair order, so every sum is that of a one-at-a-time loop, bit for bit. A pair that stopped
// overlapping releases its shear spring at once; that touches only its own state and the
// released-energy sum, which keeps its pair order too. Arrays and sums through locals: through
// the Scene and the ledger, g++ reloads them at every pair.
template <class L>
void contact_pass(Scene& s, EnergyLedger& E) {
  constexpr int W = L::width;
  const Vec3* const x = s.x.data();
  const double* const r = s.r.data();
  Vec3* const f = s.f.data();
  Vec3* const t = s.t.data();
  double friction = E.friction, released = E.contact_released;
  auto apply = [&](const Pair& p, const PairForces& F) {
    f[p.i] += F.Fi; f[p.j] += F.Fj;
    t[p.i] += F.Ti; t[p.j] += F.Tj;
    friction += F.slip;
  };
  Pair* waiting[W];  // overlapping pairs not yet stepped, in pair order
  int n = 0;
  for (Pair& p : s.pairs) {
    const double R = r[p.i] + r[p.j];
    if ((x[p.j] - x[p.i]).squaredNorm() < R * R) {
      waiting[n++] = &p;
      if (n < W) continue;
      const LinearContactParams* q[W];
      ContactState* state[W];
      Index i[W], j[W];
      for (int a = 0; a < W; ++a) {
        q[a] = &waiting[a]->law;
        state[a] = &waiting[a]->state;
        i[a] = waiting[a]->i;
        j[a] = waiting[a]->j;
      }
      contact_linear_steps<L>(q, state, scene_lanes<L>(s, i, j), s.dt,
                              [&](int a, const PairForces& F) { apply(*waiting[a], F); });
      n = 0;
    } else if (p.state.active) {
      released += 0.5 * p.state.Fs.squaredNorm() / p.law.Ks;
      p.state = ContactState{};
    }
  }
  for (int a = 0; a < n; ++a) {  // the last few, one at a time
    Pair& q = *waiting[a];
    apply(q, contact_linear_step(q.law, q.state, kinematics(s, q.i, q.j), s.dt));
  }
  E.friction = friction;
  E.contact_released = released;
}

// Out of line (and so not flattened into bond_pass): breaks are rare.
[[gnu::noinline]] void record_break(Simulation& sim, std::size_t b, const BondResult& F) {
  const Scene& s = sim.scene;
  const Bond& B = s.bonds[b];
  sim.ledger.bond_released += F.released;
  sim.breaks.push_back({s.step, s.time, Index(b), B.i, B.j, F.broke,
                        0.5 * (s.x[B.i] + s.x[B.j]), F.released});
}

// The intact bonds W at a time through the W-lane kernel (core/lanes.hpp), the last few one
// at a time; the outcomes are applied in bond order, so the sums onto each ball are those of
// a one-at-a-time loop, bit for bit (bond_parallel_steps). The arrays are read through local
// pointers: through the Scene, g++ reloads them at every bond (validation/bench/README.md,
// session 4, has what each of these choices saved).
template <class L>
void bond_pass(Simulation& sim) {
  constexpr int W = L::width;
  Scene& s = sim.scene;
  // The laws under the current stage: a stage may hold breakage off (SPEC 5).
  std::vector<BondParams>& law = sim.bond_params_now;
  law.assign(s.bond_params.begin(), s.bond_params.end());  // no allocation after the first step
  for (BondParams& q : law) q.breakable = q.breakable && !s.suspend_breakage;
  Bond* const bonds = s.bonds.data();
  const std::size_t nb = s.bonds.size();
  Vec3* const f = s.f.data();
  Vec3* const t = s.t.data();
  // One bond's outcome: a break is booked, else the forces are added to both balls.
  auto apply = [&](std::size_t b, const BondResult& F) {
    const Bond& B = bonds[b];
    if (F.broke != BreakMode::none) {
      record_break(sim, b, F);
      return;
    }
    f[B.i] += F.Fi; f[B.j] += F.Fj;
    t[B.i] += F.Ti; t[B.j] += F.Tj;
  };
  std::size_t waiting[W];  // intact bonds not yet stepped, in bond order
  int n = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    if (!bonds[b].state.intact) continue;
    waiting[n++] = b;
    if (n < W) continue;
    const BondParams* q[W];
    BondState* state[W];
    Index i[W], j[W];
    for (int a = 0; a < W; ++a) {
      Bond& B = bonds[waiting[a]];
      q[a] = &law[std::size_t(B.material)];
      state[a] = &B.state;
      i[a] = B.i;
      j[a] = B.j;
    }
    bond_parallel_steps<L>(q, state, scene_lanes<L>(s, i, j), s.dt,
                           [&](int a, const BondResult& F) { apply(waiting[a], F); });
    n = 0;
  }
  for (int a = 0; a < n; ++a) {  // the last few, one at a time
    Bond& B = bonds[waiting[a]];
    apply(waiting[a], bond_parallel_step(law[std::size_t(B.material)], B.state,
                                         kinematics(s, B.i, B.j), s.dt));
  }
}

[[gnu::flatten]] void contact_pass2(Scene& s, EnergyLedger& E) { contact_pass<Lane2>(s, E); }
[[gnu::flatten]] void bond_pass2(Simulation& sim) { bond_pass<Lane2>(sim); }
[[CRUMBLE_AVX, gnu::flatten]] void contact_pass4(Scene& s, EnergyLedger& E) { contact_pass<Lane4>(s, E); }
[[CRUMBLE_AVX, gnu::flatten]] void bond_pass4(Simulation& sim) { bond_pass<Lane4>(sim); }
[[CRUMBLE_AVX512, gnu::flatten]] void contact_pass8(Scene& s, EnergyLedger& E) { contact_pass<Lane8>(s, E); }
[[CRUMBLE_AVX512, gnu::flatten]] void bond_pass8(Simulation& sim) { bond_pass<Lane8>(sim); }

Kernels kernels_in_use = cpu_has_avx512vl() ? Kernels::avx512 : cpu_has_avx() ? Kernels::avx : Kernels::sse2;

[[gnu::flatten]] void wall_pass(Scene& s, EnergyLedger& E) {
  for (Wall& W : s.walls) { W.force.setZero(); W.contacts = 0; }
  for (WallPair& p : s.wall_pairs) {
    Wall& W = s.walls[std::size_t(p.wall)];
    const Index a = p.ball;
    const double Un = -wall_gap(W, s.x[a], s.r[a]);
    if (Un > 0.0) {
      const LinearContactParams c{p.Kn, p.Ks, p.mu};
      const WallForce F = contact_wall_step(c, p.state, W.normal, Un, s.v[a], s.w[a],
                                            s.r[a], W.velocity, s.dt);
      s.f[a] += F.F;
      s.t[a] += F.T;
      W.force += F.F;
      ++W.contacts;
      E.friction += F.slip;
    } else if (p.state.active) {
      E.contact_released += 0.5 * p.state.Fs.squaredNorm() / p.Ks;
      p.state = ContactState{};
    }
  }
}

}  // namespace

Kernels kernels() { return kernels_in_use; }

bool cpu_runs(Kernels k) {
  return k == Kernels::sse2 || (k == Kernels::avx && cpu_has_avx()) || (k == Kernels::avx512 && cpu_has_avx512vl());
}

const char* kernels_name(Kernels k) {
  return k == Kernels::avx512 ? "avx512" : k == Kernels::avx ? "avx" : "sse2";
}

void set_kernels(Kernels k) {
  if (!cpu_runs(k))
    throw std::invalid_argument(std::string("kernels: ") + kernels_name(k) + " needs an instruction set this CPU does not report");
  kernels_in_use = k;
}

void compute_forces(Simulation& sim) {
  Scene& s = sim.scene;
  EnergyLedger& E = sim.ledger;
  const std::size_t N = s.size();
  for (std::size_t a = 0; a < N; ++a) { s.f[a].setZero(); s.t[a].setZero(); }

  // The order of the sums onto each ball: contacts, then bonds, each in (i, j) order, then walls.
  switch (kernels_in_use) {
    case Kernels::avx512: contact_pass8(s, E); bond_pass8(sim); break;
    case Kernels::avx: contact_pass4(s, E); bond_pass4(sim); break;
    case Kernels::sse2: contact_pass2(s, E); bond_pass2(sim); break;
  }
  wall_pass(s, E);
}

void refresh_stored_energy(Simulation& sim) {
  const Scene& s = sim.scene;
  double strain = 0.0, bond = 0.0;
  for (const Pair& p : s.pairs)
    if (p.state.active) strain += contact_energy(p.law, p.state);
  for (const WallPair& p : s.wall_pairs)
    if (p.state.active) strain += contact_energy({p.Kn, p.Ks, p.mu}, p.state);
  for (const Bond& b : s.bonds) bond += bond_energy(s.bond_params[std::size_t(b.material)], b.state);
  sim.ledger.strain = strain;
  sim.ledger.bond = bond;
}

bool can_spin(const Scene& s) {
  // Ball-ball friction: the stage's values (pair_params), else min(mu_i, mu_j) > 0 for a pair.
  const auto rough = std::count_if(s.mu.begin(), s.mu.end(), [](double m) { return m > 0.0; });
  const bool pair_friction = s.stage_friction >= 0.0
                                 ? s.stage_friction > 0.0 || s.stage_intra_friction > 0.0
                                 : rough >= 2;
  bool wall_friction = false;
  for (const Wall& W : s.walls) wall_friction = wall_friction || (rough > 0 && W.mu > 0.0);
  if (pair_friction || wall_friction) return true;
  for (const Bond& b : s.bonds)
    if (b.state.intact) return true;
  for (std::size_t a = 0; a < s.size(); ++a)
    if (!s.m_applied[a].isZero(0.0) || !s.w[a].isZero(0.0)) return true;
  return false;
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

constexpr const char* kLowerDt =
    "lower run.dt_safety (or run.dt), or check stiffnesses, masses and initial overlaps";
constexpr const char* kTooSoft =
    "the contacts are too soft for the load or the impact: raise kn, slow the loading "
    "(confining_stress, platen_velocity, servo_max_speed, initial velocities) or lower "
    "run.dt_safety";

[[noreturn]] void diverged(const Scene& s, DivergenceCause cause, Index ball,
                           const std::string& what, const char* remedy) {
  throw Diverged("diverged at step " + std::to_string(s.step) + ": " +
                     (ball >= 0 ? "ball " + std::to_string(ball) + " " : "") + what + " (dt = " +
                     num(s.dt) + " s = " + num(s.dt / critical_time_step(s)) + " dt_crit); " + remedy,
                 cause, s.step, ball);
}

// The first ball whose position, velocity or spin is not finite, or -1 (then it is a wall).
Index first_non_finite(const Scene& s) {
  for (std::size_t a = 0; a < s.size(); ++a)
    if (!finite(s.x[a]) || !finite(s.v[a]) || !finite(s.w[a])) return Index(a);
  return -1;
}

// Overlap and wall-crossing tests on the state compute_forces just used (step n). Every ball
// touching a wall or another ball is in the candidate lists (Verlet guarantee, update_neighbors),
// so these lists are enough; ball-ball overlaps, read from the stored normal force, only when
// pairs_too (every kOverlapStride steps).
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
  for (const Pair& p : s.pairs) {
    if (!p.state.active) continue;
    const double Un = p.state.Fn / p.law.Kn, r_small = std::min(s.r[p.i], s.r[p.j]);
    if (overlap_too_deep(Un, r_small, limit))
      diverged(s, DivergenceCause::overlap, p.i,
               "overlaps ball " + std::to_string(p.j) + " by " + num(Un / r_small) +
                   " of the smaller radius (limit " + num(limit) + ")", kTooSoft);
  }
}

// The deepest contact overlap now, relative to the smaller radius (of the last compute_forces).
double deepest_overlap(const Scene& s) {
  double deepest = 0.0;
  for (const WallPair& p : s.wall_pairs) {
    const Wall& W = s.walls[std::size_t(p.wall)];
    const double r = s.r[p.ball];
    deepest = std::max(deepest, (r - (s.x[p.ball] - W.point).dot(W.normal)) / r);
  }
  for (const Pair& p : s.pairs)
    if (p.state.active) deepest = std::max(deepest, p.state.Fn / p.law.Kn / std::min(s.r[p.i], s.r[p.j]));
  return deepest;
}

}  // namespace

namespace {

// The balls' sums of one step (advance), J: kinetic energy, boundary, damping and body work.
struct BallSums {
  double kinetic, boundary, damping, body;
};

// One ball of advance, alone: a free ball through integrate_free, a held one (kFix bits) with
// its given velocity, the agent holding it doing the work the pair forces do not get back
// (SPEC 7). Its terms join the sums in the order translation, rotation.
void integrate_one(Scene& s, std::size_t a, BallSums& sum, bool book, bool rotation, bool weightless) {
  const double dt = s.dt;
  const Vec3 weight = weightless ? Vec3::Zero() : Vec3(s.gravity / s.inv_m[a] / s.density_scaling);
  FreeBall<double> b{V3<double>(s.v[a]), V3<double>(s.w[a]), V3<double>(s.f_book[a]),
                     V3<double>(s.m_book[a]), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  integrate_free(b, V3<double>(s.f[a]), V3<double>(s.t[a]), V3<double>(s.f_applied[a] + weight),
                 V3<double>(s.m_applied[a]), s.inv_m[a], s.inv_I[a], s.damping, dt, rotation);
  // One degree of freedom: u its velocity (spin), booked its f_book (m_book), load the pair
  // and wall force (moment), inv its inverse inertia; the rest from integrate_free.
  auto finish = [&](bool held, Vec3& u, Vec3& booked, const Vec3& load, double inv, const V3<double>& u_new,
                    const V3<double>& booked_new, double damping, double body, double kinetic) {
    if (held) {
      sum.boundary -= 0.5 * (booked + load).dot(dt * u);
      booked = load;
      sum.kinetic += 0.5 * u.squaredNorm() / inv;
      return;
    }
    if (book) {
      sum.damping -= damping;
      booked = booked_new.vec();
    }
    sum.body += body;
    sum.kinetic += kinetic;
    u = u_new.vec();
  };
  finish(s.fixed[a] & kFixTranslation, s.v[a], s.f_book[a], s.f[a], s.inv_m[a], b.v, b.f_book,
         b.damping_t, b.body_t, b.kinetic_t);
  if (rotation)
    finish(s.fixed[a] & kFixRotation, s.w[a], s.m_book[a], s.t[a], s.inv_I[a], b.w, b.m_book,
           b.damping_r, b.body_r, b.kinetic_r);
  s.x[a] += dt * s.v[a];
}

// Every ball of advance: W consecutive free balls at a time on lanes, a held ball (or the last
// few) alone; the terms join the sums ball by ball in ball order, so every sum is that of a
// one-at-a-time loop, bit for bit. Returns the first ball that moved more than its radius
// (the caller stops the run; the balls after it in its group of W have moved too), else N.
template <class L>
std::size_t integrate_balls(Scene& s, BallSums& sum, bool book, bool rotation, bool weightless) {
  constexpr int W = L::width;
  const std::size_t N = s.size();
  const double dt = s.dt;
  for (std::size_t a0 = 0; a0 < N;) {
    bool free = a0 + W <= N;
    for (int k = 0; free && k < W; ++k) free = s.fixed[a0 + std::size_t(k)] == 0;
    if (!free) {
      integrate_one(s, a0, sum, book, rotation, weightless);
      if (moved_too_far(s.v[a0], dt, s.r[a0])) return a0;
      ++a0;
      continue;
    }
    auto of3 = [&](const std::vector<Vec3>& u) {
      V3<L> out;
      load_vec3s(u.data() + a0, out);
      return out;
    };
    auto of = [&](const std::vector<double>& u) { return gather<L>([&](int k) { return u[a0 + std::size_t(k)]; }); };
    const L inv_m = of(s.inv_m);
    V3<L> f_body = of3(s.f_applied);
    if (!weightless) {
      const V3<L> g(L(s.gravity.x()), L(s.gravity.y()), L(s.gravity.z()));
      f_body = f_body + (g / inv_m) / L(s.density_scaling);
    } else {  // + 0 as in integrate_one: a -0 component becomes +0, the same bits
      f_body = f_body + V3<L>(L(0.0), L(0.0), L(0.0));
    }
    FreeBall<L> b{of3(s.v), of3(s.w), of3(s.f_book), of3(s.m_book), L(0.0), L(0.0), L(0.0), L(0.0), L(0.0), L(0.0)};
    integrate_free(b, of3(s.f), of3(s.t), f_body, of3(s.m_applied), inv_m, of(s.inv_I), s.damping, dt, rotation);
    store_vec3s(s.x.data() + a0, of3(s.x) + L(dt) * b.v);
    store_vec3s(s.v.data() + a0, b.v);
    if (book) store_vec3s(s.f_book.data() + a0, b.f_book);
    if (rotation) {
      store_vec3s(s.w.data() + a0, b.w);
      if (book) store_vec3s(s.m_book.data() + a0, b.m_book);
    }
    const Spill<L> damping_t(b.damping_t), body_t(b.body_t), kinetic_t(b.kinetic_t);
    const Spill<L> damping_r(b.damping_r), body_r(b.body_r), kinetic_r(b.kinetic_r);
    for (int k = 0; k < W; ++k) {
      if (book) sum.damping -= damping_t.lane[k];
      sum.body += body_t.lane[k];
      sum.kinetic += kinetic_t.lane[k];
      if (rotation) {
        if (book) sum.damping -= damping_r.lane[k];
        sum.body += body_r.lane[k];
        sum.kinetic += kinetic_r.lane[k];
      }
    }
    for (int k = 0; k < W; ++k)
      if (moved_too_far(s.v[a0 + std::size_t(k)], dt, s.r[a0 + std::size_t(k)])) return a0 + std::size_t(k);
    a0 += W;
  }
  return N;
}

[[gnu::flatten]] std::size_t integrate_balls2(Scene& s, BallSums& sum, bool book, bool rotation, bool weightless) {
  return integrate_balls<Lane2>(s, sum, book, rotation, weightless);
}
[[CRUMBLE_AVX, gnu::flatten]] std::size_t integrate_balls4(Scene& s, BallSums& sum, bool book, bool rotation,
                                                          bool weightless) {
  return integrate_balls<Lane4>(s, sum, book, rotation, weightless);
}
[[CRUMBLE_AVX512, gnu::flatten]] std::size_t integrate_balls8(Scene& s, BallSums& sum, bool book, bool rotation,
                                                             bool weightless) {
  return integrate_balls<Lane8>(s, sum, book, rotation, weightless);
}

}  // namespace

void advance(Simulation& sim) {
  Scene& s = sim.scene;
  EnergyLedger& E = sim.ledger;
  const double dt = s.dt;
  const std::size_t N = s.size();
  // A stage starts (or the run): decide what this stage needs (issue 7).
  if (sim.restart_ledger) {
    sim.rotation = !sim.allow_skips || can_spin(s);
    sim.overlap_limit = overlap_limit(deepest_overlap(s));
  }
  check_contacts(s, sim.overlap_limit, s.step % kOverlapStride == 0);
  // Without gravity the weight is exactly +0 (0 / m): the six divisions per ball are skipped.
  const bool weightless = std::memcmp(s.gravity.data(), Vec3::Zero().eval().data(), sizeof(Vec3)) == 0;
  BallSums sum{0.0, E.boundary, E.damping, E.body};
  const std::size_t far =
      kernels_in_use == Kernels::avx512 ? integrate_balls8(s, sum, E.on, sim.rotation, weightless)
      : kernels_in_use == Kernels::avx  ? integrate_balls4(s, sum, E.on, sim.rotation, weightless)
                                        : integrate_balls2(s, sum, E.on, sim.rotation, weightless);
  const double kinetic = sum.kinetic;
  E.boundary = sum.boundary;
  E.damping = sum.damping;
  E.body = sum.body;
  // A ball that moves more than its radius in one step has left the regime the contact
  // detection and the time step assume: the run is unstable (or the scene is wrong).
  if (far < N) {
    if (!finite(s.v[far]) || !finite(s.w[far]))
      diverged(s, DivergenceCause::non_finite, Index(far), "has a non-finite velocity", kLowerDt);
    diverged(s, DivergenceCause::moved_too_far, Index(far),
             "moved " + num(dt * s.v[far].norm() / s.r[far]) + " of its radius in one step", kLowerDt);
  }
  for (Wall& W : s.walls) {
    E.boundary += 0.5 * (W.force_prev + W.force).dot(dt * W.velocity_prev);
    W.point += dt * W.velocity;
    W.force_prev = W.force;
    W.velocity_prev = W.velocity;
    if (!finite(W.point))
      diverged(s, DivergenceCause::non_finite, -1, "wall '" + W.name + "' moved to a non-finite position",
               "check the stage's servo settings (servo_gain, servo_max_speed) and the wall stiffnesses");
  }
  E.kinetic = kinetic;
  if (!std::isfinite(kinetic)) {
    const Index a = first_non_finite(s);
    diverged(s, DivergenceCause::non_finite, a,
             a >= 0 ? "has a non-finite state" : "the kinetic energy became non-finite", kLowerDt);
  }
  if (sim.restart_ledger) {
    refresh_stored_energy(sim);
    E.restart();
    sim.restart_ledger = false;
  }
  if (energy_grew(E)) {
    Index fastest = 0;  // the ball holding the most kinetic energy
    for (std::size_t a = 1; a < N; ++a)
      if (s.v[a].squaredNorm() / s.inv_m[a] > s.v[fastest].squaredNorm() / s.inv_m[fastest]) fastest = Index(a);
    diverged(s, DivergenceCause::energy_growth, fastest,
             "is the fastest while the kinetic energy, |" + num(E.kinetic) + "| J, exceeds " +
                 num(kEnergyMargin) + " times the energy put in since the stage began (" +
                 num(energy_input(E)) + " J)",
             kLowerDt);
  }
  ++s.step;
  s.time += dt;
}

void step(Simulation& sim) {
  update_neighbors(sim);
  compute_forces(sim);
  advance(sim);
}

double unbalanced_force_ratio(const Scene& s) {
  double unbalanced = 0.0, contact = 0.0;
  std::size_t free_balls = 0, contacts = 0;
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (s.fixed[a] & kFixTranslation) continue;
    unbalanced += (s.f[a] + s.f_applied[a] + s.gravity / s.inv_m[a] / s.density_scaling).norm();
    ++free_balls;
  }
  for (const Pair& p : s.pairs)
    if (p.state.active) { contact += std::hypot(p.state.Fn, p.state.Fs.norm()); ++contacts; }
  for (const WallPair& p : s.wall_pairs)
    if (p.state.active) { contact += std::hypot(p.state.Fn, p.state.Fs.norm()); ++contacts; }
  if (free_balls == 0 || contacts == 0 || contact == 0.0) return contacts == 0 ? 0.0 : INFINITY;
  return (unbalanced / double(free_balls)) / (contact / double(contacts));
}

std::uint64_t state_hash(const Scene& s) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, std::size_t n) {
    const unsigned char* c = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) { h ^= c[k]; h *= 1099511628211ull; }
  };
  for (std::size_t a = 0; a < s.size(); ++a) {
    mix(s.x[a].data(), 3 * sizeof(double));
    mix(s.v[a].data(), 3 * sizeof(double));
    mix(s.w[a].data(), 3 * sizeof(double));
  }
  for (const Bond& b : s.bonds) {
    mix(&b.state.Fbn, sizeof(double));
    mix(b.state.Fbs.data(), 3 * sizeof(double));
    const std::uint8_t intact = b.state.intact;
    mix(&intact, 1);
  }
  for (const Wall& W : s.walls) mix(W.point.data(), 3 * sizeof(double));
  return h;
}

}  // namespace crumble
