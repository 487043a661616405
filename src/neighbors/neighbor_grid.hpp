// Broad phase: all pairs of balls whose gap is below the Verlet skin, from a uniform cell grid.
//
// Each ball is inserted into every cell its box [x - r - skin/2, x + r + skin/2] touches, so a
// few large balls among many small ones cost a few extra insertions instead of forcing a cell
// size that makes the search quadratic. A pair sharing several cells is reported only by the
// cell at the lowest corner of the intersection of the two balls' cell ranges, so no pair is
// found twice and no hashing is needed. Cost O(N) for bounded size ratios, plus the final sort.
#pragma once
#include <utility>
#include <vector>

#include "core/vec.hpp"

namespace crumble {

// Appends to `out` every pair (i, j), i < j, with |x_i - x_j| < r_i + r_j + skin, sorted by
// (i, j). `out` is cleared first. Scratch vectors are kept in `grid` to avoid reallocation.
struct NeighborGrid {
  std::vector<std::int32_t> cell_start, cell_items, ball_lo, ball_hi;
  void find_pairs(const std::vector<Vec3>& x, const std::vector<double>& r, double skin,
                  std::vector<std::pair<Index, Index>>& out);
};

}  // namespace crumble
