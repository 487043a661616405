// Scene: the runtime state of a simulation as plain arrays (MODEL sections 1-3). Balls are a structure
// of arrays indexed by ball; pairs, bonds and walls are vectors of small structs, stored with
// i < j and sorted by (i, j) so every loop runs in one fixed order (determinism).
#pragma once
#include <string>
#include <vector>

#include "core/vec.hpp"
#include "physics/bond_parallel.hpp"
#include "physics/contact_law.hpp"
#include "physics/contact_linear.hpp"

namespace crumble {

// Bits of Scene::fixed: a prescribed degree of freedom keeps its given velocity.
enum FixedBits : std::uint8_t { kFixTranslation = 1, kFixRotation = 2 };

// A candidate pair of the Verlet list (gap < skin at the last rebuild) and its contact state.
struct Pair {
  Index i, j;                // i < j
  LinearContactParams law;   // Kn, Ks (N/m, in series) and the friction under the current stage
  bool same_agglomerate;
  ContactState state;
};

// A candidate ball-wall pair.
struct WallPair {
  Index ball;
  int wall;
  double Kn, Ks, mu;
  ContactState state;
};

struct Bond {
  Index i, j;  // i < j
  int material;
  BondState state;
};

struct Wall {
  std::string name;
  Vec3 point;     // m, a point on the plane (moves with the wall)
  Vec3 normal;    // unit, inward
  Vec3 velocity;  // m/s, over the current step
  double kn, ks, mu;
  Vec3 force = Vec3::Zero();       // N, total force of the wall on the balls at this step
  Vec3 force_prev = Vec3::Zero();  // N, the same at the previous step (trapezoidal work)
  Vec3 velocity_prev = Vec3::Zero();  // m/s, velocity over the previous step
  int contacts = 0;                // number of balls touching it at this step
};

// Distance from a ball's surface to a wall plane (negative: overlap), m.
inline double wall_gap(const Wall& W, const Vec3& x, double r) { return (x - W.point).dot(W.normal) - r; }

struct Scene {
  // Balls. v and w live at half steps (n-1/2 before the update), x at integer steps.
  std::vector<Vec3> x, v, w;
  std::vector<Vec3> f, t;            // N, N m: pair and wall forces at this step
  std::vector<Vec3> f_applied, m_applied;  // N, N m: constant loads from the scene
  // N, N m: each ball's local damping force and moment of the last step, for the trapezoidal
  // damping work of the ledger (MODEL section 7; physics/leapfrog.hpp)
  std::vector<Vec3> f_damping_last, m_damping_last;
  std::vector<double> r;             // m
  std::vector<double> mass;          // kg, true mass (fragments, PSD)
  std::vector<double> inv_m, inv_I;  // 1/kg, 1/(kg m^2) of the integrated (density-scaled) inertia
  std::vector<double> kn, ks, mu;    // ball stiffnesses N/m and friction
  std::vector<std::uint8_t> fixed;   // FixedBits
  std::vector<Index> agglomerate;    // -1: not part of an agglomerate

  std::vector<Pair> pairs;           // sorted by (i, j)
  std::vector<WallPair> wall_pairs;  // sorted by (wall, ball)
  std::vector<Bond> bonds;           // sorted by (i, j)
  std::vector<BondParams> bond_params;  // by bond material
  std::vector<Wall> walls;

  // Contact laws beyond the plain linear one (MODEL sections 2b, 2c). Empty when every contact
  // is linear without dashpots: such a scene runs the lane kernels. Otherwise one law per
  // ordered pair of ball materials, at material[i] * M + material[j] (M materials), then one per
  // ball material and wall, at M * M + material * walls + wall; every pair and wall pair then
  // keeps a ContactExtra beside it, in the same order.
  std::vector<ContactLaw> contact_laws;
  std::uint32_t law_materials = 0;        // M
  std::vector<std::uint16_t> material;    // ball material index, with contact_laws
  std::vector<ContactExtra> pair_extra;   // parallel to pairs
  std::vector<ContactExtra> wall_pair_extra;  // parallel to wall_pairs

  Vec3 gravity = Vec3::Zero();  // m/s^2
  double damping = 0.0;         // local damping alpha
  double density_scaling = 1.0;
  double dt = 0.0;              // s
  double time = 0.0;            // s
  std::int64_t step = 0;

  // Friction that the current stage gives ball-ball contacts (MODEL section 5); negative: min(mu_i, mu_j).
  double stage_friction = -1.0;
  double stage_intra_friction = -1.0;
  // Set by a stage with unbreakable_bonds: bonds deform but cannot break.
  bool suspend_breakage = false;

  std::size_t size() const { return x.size(); }
};

}  // namespace crumble
