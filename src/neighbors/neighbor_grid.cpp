#include "neighbors/neighbor_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace crumble {

void NeighborGrid::find_pairs(const std::vector<Vec3>& x, const std::vector<double>& r,
                              double skin, std::vector<std::pair<Index, Index>>& out) {
  out.clear();
  const std::size_t N = x.size();
  if (N < 2) return;

  // Domain and cell edge: the median box edge (2 r + skin), so typical balls touch <= 8 cells.
  Vec3 lo = x[0], hi = x[0];
  std::vector<double> edge(N);
  for (std::size_t a = 0; a < N; ++a) {
    lo = lo.cwiseMin(x[a] - Vec3::Constant(r[a] + 0.5 * skin));
    hi = hi.cwiseMax(x[a] + Vec3::Constant(r[a] + 0.5 * skin));
    edge[a] = 2.0 * r[a] + skin;
  }
  std::nth_element(edge.begin(), edge.begin() + N / 2, edge.end());
  double cell = edge[N / 2];
  // Cap the number of cells at 4 N (spread-out scenes): grow the cell until it fits.
  auto count = [&](double c) {
    const Vec3 span = (hi - lo) / c;
    return std::array<long, 3>{long(span.x()) + 1, long(span.y()) + 1, long(span.z()) + 1};
  };
  std::array<long, 3> nc = count(cell);
  while (double(nc[0]) * double(nc[1]) * double(nc[2]) > 4.0 * double(N) + 64.0) {
    cell *= 1.5;
    nc = count(cell);
  }
  const std::size_t cells = std::size_t(nc[0] * nc[1] * nc[2]);

  // Cell ranges of each ball, packed as (ix, iy, iz) low and high corners.
  ball_lo.resize(3 * N);
  ball_hi.resize(3 * N);
  const double inv = 1.0 / cell;
  for (std::size_t a = 0; a < N; ++a) {
    const double h = r[a] + 0.5 * skin;
    for (int d = 0; d < 3; ++d) {
      const long l = long((x[a][d] - h - lo[d]) * inv);
      const long u = long((x[a][d] + h - lo[d]) * inv);
      ball_lo[3 * a + d] = std::int32_t(std::clamp(l, 0L, nc[d] - 1));
      ball_hi[3 * a + d] = std::int32_t(std::clamp(u, 0L, nc[d] - 1));
    }
  }

  // Counting sort of (cell, ball) insertions; balls stay in index order within a cell.
  cell_start.assign(cells + 1, 0);
  auto for_each_cell = [&](std::size_t a, auto&& fn) {
    for (std::int32_t iz = ball_lo[3 * a + 2]; iz <= ball_hi[3 * a + 2]; ++iz)
      for (std::int32_t iy = ball_lo[3 * a + 1]; iy <= ball_hi[3 * a + 1]; ++iy)
        for (std::int32_t ix = ball_lo[3 * a]; ix <= ball_hi[3 * a]; ++ix)
          fn(std::size_t((long(iz) * nc[1] + iy) * nc[0] + ix));
  };
  for (std::size_t a = 0; a < N; ++a) for_each_cell(a, [&](std::size_t c) { ++cell_start[c + 1]; });
  for (std::size_t c = 0; c < cells; ++c) cell_start[c + 1] += cell_start[c];
  cell_items.resize(std::size_t(cell_start[cells]));
  {
    std::vector<std::int32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t a = 0; a < N; ++a)
      for_each_cell(a, [&](std::size_t c) { cell_items[std::size_t(fill[c]++)] = Index(a); });
  }

  for (long iz = 0; iz < nc[2]; ++iz)
    for (long iy = 0; iy < nc[1]; ++iy)
      for (long ix = 0; ix < nc[0]; ++ix) {
        const std::size_t c = std::size_t((iz * nc[1] + iy) * nc[0] + ix);
        const std::int32_t b0 = cell_start[c], b1 = cell_start[c + 1];
        for (std::int32_t p = b0; p < b1; ++p) {
          const Index a = cell_items[std::size_t(p)];
          for (std::int32_t q = p + 1; q < b1; ++q) {
            const Index b = cell_items[std::size_t(q)];
            // Report the pair only from the lowest cell the two ranges share.
            if (std::max(ball_lo[3 * a], ball_lo[3 * b]) != ix ||
                std::max(ball_lo[3 * a + 1], ball_lo[3 * b + 1]) != iy ||
                std::max(ball_lo[3 * a + 2], ball_lo[3 * b + 2]) != iz)
              continue;
            const double reach = r[std::size_t(a)] + r[std::size_t(b)] + skin;
            if ((x[std::size_t(b)] - x[std::size_t(a)]).squaredNorm() < reach * reach)
              out.emplace_back(a, b);  // a < b: items are in index order
          }
        }
      }
  std::sort(out.begin(), out.end());
}

}  // namespace crumble
