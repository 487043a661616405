// The second half of a step: the ball update (ball_pass.cpp) under what the stage needs (spins
// or not), the walls' motion and work, and the checks that stop a diverging run (MODEL section 8).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/divergence_checks.hpp"
#include "engine/engine.hpp"
#include "engine/kernels.hpp"

namespace crumble {

using divergence::check_contacts;
using divergence::deepest_overlap;
using divergence::diverged;
using divergence::first_non_finite;
using divergence::kLowerDt;
using divergence::num;

bool can_spin(const Scene& s) {
  // Ball-ball friction: the stage's values (pair_params), else min(mu_i, mu_j) > 0 for a pair.
  const auto rough = std::count_if(s.mu.begin(), s.mu.end(), [](double m) { return m > 0.0; });
  const bool pair_friction = s.stage_intra_friction > 0.0 ||
                             (s.stage_friction >= 0.0 ? s.stage_friction > 0.0 : rough >= 2);
  bool wall_friction = false;
  for (const Wall& W : s.walls) wall_friction = wall_friction || (rough > 0 && W.mu > 0.0);
  if (pair_friction || wall_friction) return true;
  for (const Bond& b : s.bonds)
    if (b.state.intact) return true;
  for (std::size_t a = 0; a < s.size(); ++a)
    if (!s.m_applied[a].isZero(0.0) || !s.w[a].isZero(0.0)) return true;
  return false;
}

void advance(Simulation& sim) {
  Scene& s = sim.scene;
  EnergyLedger& E = sim.ledger;
  const double dt = s.dt;
  const std::size_t N = s.size();
  // A stage starts (or the run): decide what this stage needs.
  if (sim.restart_ledger) {
    sim.rotation = !sim.allow_skips || can_spin(s);
    sim.overlap_limit = overlap_limit(deepest_overlap(s));
  }
  check_contacts(s, sim.overlap_limit, s.step % kOverlapStride == 0);
  // Without gravity the weight is exactly +0 (0 / m): the six divisions per ball are skipped.
  const bool weightless = std::memcmp(s.gravity.data(), Vec3::Zero().eval().data(), sizeof(Vec3)) == 0;
  BallSums sum{0.0, E.boundary, E.damping, E.body};
  const std::size_t far =
      kernels_for(sim.instruction_set).balls(s, sum, E.on, sim.rotation, weightless);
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

}  // namespace crumble
