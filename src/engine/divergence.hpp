// Divergence detection (MODEL section 8): the tests advance() runs to stop a run within a few steps of
// a numerical blow-up, as pure functions the tests call directly. Each is cheap: O(1), or O(1)
// per ball-wall pair (a short list), or one comparison per ball in a loop the step runs anyway;
// the ball-ball overlap test reads stored contact forces, every kOverlapStride steps.
#pragma once
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "core/vec.hpp"
#include "energy/energy_ledger.hpp"

namespace crumble {

enum class DivergenceCause {
  non_finite,     // a position, velocity or spin became inf or NaN
  moved_too_far,  // a ball moved more than its radius in one step
  energy_growth,  // kinetic energy far beyond all the energy put in (see energy_grew)
  overlap,        // a contact overlap beyond overlap_limit() of the smaller radius
  left_box,       // a ball centre beyond a wall plane by more than its radius
};

// Thrown by advance(): the message names the step, the ball, the cause and what to change.
struct Diverged : std::runtime_error {
  Diverged(const std::string& what, DivergenceCause c, std::int64_t step_, Index ball_)
      : std::runtime_error(what), cause(c), step(step_), ball(ball_) {}
  DivergenceCause cause;
  std::int64_t step;
  Index ball;
};

// Overlap limit, fraction of the smaller radius, over the deepest overlap the stage started
// with: sound linear-contact runs keep overlaps to a few percent of r, but a generated specimen
// starts with overlaps between agglomerates of about a radius (1.09 r in the paper's specimen,
// more in smaller cubes; MODEL section 4; `crumble check` prints it), which its preparation
// stage pushes apart. So an overlap may grow by half a radius past
// the deepest one at the stage start (at least half a radius in all) before the run stops: a
// ball sinking into another or into a wall by less than a radius per step is caught here.
constexpr double kMaxOverlapGrowth = 0.5;
inline double overlap_limit(double deepest_at_start) {
  return deepest_at_start > 0.0 ? deepest_at_start + kMaxOverlapGrowth : kMaxOverlapGrowth;
}

inline bool finite(const Vec3& a) { return std::isfinite(a.x() + a.y() + a.z()); }

// v at n+1/2 carries the ball by dt v over the step; true also when v is not finite.
inline bool moved_too_far(const Vec3& v, double dt, double r) {
  return !(dt * dt * v.squaredNorm() <= r * r);
}

// The ball-ball overlap test reads every candidate pair (about 7 per ball, 100 bytes each):
// every step it costs ~10% of the step (bench_engine), every 8th step ~1%. Missed by it: only
// a pair crossing the band past the limit (3 r of relative travel) within 8 steps, i.e. closing
// at more than 0.375 r per step; a blow-up that fast trips moved_too_far or energy_grew. The
// ball-wall test (a short list) runs every step.
constexpr std::int64_t kOverlapStride = 8;

// Un: overlap, m; r_small: the smaller radius of the two bodies (the ball's, against a wall);
// limit: from overlap_limit.
inline bool overlap_too_deep(double Un, double r_small, double limit) { return Un > limit * r_small; }

// centre_gap = (x - point) . n, the signed distance of the centre from the wall plane (inward
// normal), m: a ball beyond the plane by more than its radius has gone through the wall.
inline bool beyond_wall(double centre_gap, double r) { return centre_gap < -r; }

// Energy put in since the ledger's reference (stage start): what was stored then plus the
// works of walls, fixed balls, gravity and applied loads, J. By MODEL (56), E_k = input - stored -
// dissipated + residual <= input + residual, since stored and dissipated terms are >= 0 (for
// the time-centred E_k only up to the swing below).
inline double energy_input(const EnergyLedger& E) {
  return E.kinetic0 + E.strain0 + E.bond0 + E.boundary + E.body;
}
// Leapfrog's E_k = 1/2 m v(n-1/2).v(n+1/2) is not bounded by the input in a sound run near its
// limit: on a spring of energy E it swings down to -E q / (1 - q), q = (omega dt / 2)^2 (and
// v(n+1/2)^2 up by 1 / (1 - q)), so a sound run at 95% of its limit shows |E_k| of ten times the
// input. The test therefore trips at kEnergyMargin times the input's scale (the sum of the
// magnitudes of its terms): every run below 99.5% of its limit passes (q / (1 - q) < 100),
// while an unstable mode grows geometrically (leapfrog's amplification exceeds 1 past omega dt
// = 2), so it trips a few steps after its energy passes the input's. A servo compression or a
// bond break cannot trip it: wall work is input, and released bond energy was stored from input.
// A non-finite term trips it too.
constexpr double kEnergyMargin = 100.0;
inline bool energy_grew(const EnergyLedger& E) {
  const double scale = std::abs(E.kinetic0) + E.strain0 + E.bond0 + std::abs(E.boundary) +
                       std::abs(E.body);
  return !(std::abs(E.kinetic) <= kEnergyMargin * scale);
}

}  // namespace crumble
