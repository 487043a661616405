// The agglomerate template of the paper (section 2.1; MODEL (30)): 57 equal balls of radius r on a
// hexagonal close packed lattice, cut by the agglomerate's sphere of radius R = 5 r.
#pragma once
#include <utility>
#include <vector>

#include "core/vec.hpp"

namespace crumble {

struct AgglomerateTemplate {
  std::vector<Vec3> sites;                    // m, ball centres relative to the agglomerate centre
  std::vector<std::pair<int, int>> touching;  // pairs (a, b), a < b, at centre distance 2 r
};

// Counts of the template (MODEL section 4) (57 sites, 228 touching pairs: mean coordination 8).
inline constexpr int kTemplateSites = 57;
inline constexpr int kTemplateTouching = 228;

// Relative tolerance on "centre distance 2 r" for touching pairs and bonds (MODEL (31)). Lattice
// neighbours beyond the first shell are at 2 r sqrt(2) or more, so any small value separates
// them; 1e-6 leaves room for the rounding of a rotated and translated template.
inline constexpr double kTouchingTolerance = 1.0e-6;

// Template for ball radius r (m, > 0). Sites (MODEL (30))
//   r (2i + ((j + k) mod 2),  sqrt(3) (j + (k mod 2) / 3),  (2 sqrt(6) / 3) k)
// with mathematical mod (0 or 1, also for negative j + k), so layers k = -1 and k = +1 sit
// over the same hollows (the ABA stacking of HCP) and the site i = j = k = 0 is the centre.
// Kept: |x| <= R - r = 4 r, relative tolerance 1e-9. Site order: k, then j, then i ascending.
// Touching pairs are listed in (a, b) order.
AgglomerateTemplate hcp_template(double r);

}  // namespace crumble
