// Fragments: the connected pieces of bonded balls (MODEL (42), paper section 2.3).
//
// The graph has one vertex per ball and one edge per intact parallel bond; its connected
// components are the fragments, and a ball without an intact bond is a fragment by itself.
// Each fragment is labelled by its smallest ball index, so labels depend only on the state
// (positions, bonds), never on the order a graph traversal happens to visit the balls.
//
// Fragment size (paper Eq. 3): D = L_max + 2 r, L_max the largest centre-to-centre distance of
// two balls of the fragment and r the common ball radius of an agglomerate. crumble generalises
// it to unequal radii as D = max over pairs a, b of (|x_a - x_b| + r_a + r_b), a = b included
// (so D = 2 r for a lone ball and D is never below the diameter of any of its balls); for equal
// radii this is exactly Eq. 3. An intact 57-ball template has D = 10 r.
#pragma once
#include "core/vec.hpp"

#include <cstdint>
#include <vector>

namespace crumble {

struct Fragment {
  Index label = 0;    // smallest ball index in the fragment
  Index balls = 0;    // number of balls
  double mass = 0.0;  // kg, summed in ascending ball order
  double D = 0.0;     // m, fragment size, paper Eq. 3 (generalised as above)
};

struct Fragments {
  std::vector<Index> label;     // per ball: the label of its fragment
  std::vector<Fragment> list;   // one entry per fragment, sorted by label (ascending)
};

// x (m), r (m), mass (kg): per ball, equal sizes. bond_i, bond_j, intact: per bond, equal
// sizes; a bond joins bond_i[b] and bond_j[b] while intact[b] != 0.
// Throws std::invalid_argument on mismatched sizes or a bond index out of range.
// Cost: O(n + m) for the components (Boost.Graph connected_components on a compressed sparse
// row graph), plus O(k^2) pair distances per fragment of k balls; fragments of more than 64
// balls first discard balls that provably cannot be an end of the largest pair (exact, see
// fragments.cpp), which makes compact fragments close to O(k) (elongated ones stay O(k^2)).
// Measured: ~2.1 ms for 28,700 balls and 102,000 bonds (validation/bench/fragments_timing.cpp).
Fragments find_fragments(const std::vector<Vec3>& x, const std::vector<double>& r,
                         const std::vector<double>& mass, const std::vector<Index>& bond_i,
                         const std::vector<Index>& bond_j, const std::vector<std::uint8_t>& intact);

}  // namespace crumble
