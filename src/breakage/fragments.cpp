// Fragments as connected components of the intact-bond graph (MODEL section 6); see the header
// for the definitions. Choices made here:
// - Graph: Boost's compressed_sparse_row_graph, built once per call from an edge list holding
//   each intact bond in both directions (a handful of allocations, O(n + m) counting sort),
//   instead of adjacency_list, whose per-vertex edge vectors cost ~n reallocations per call.
// - Components: boost::connected_components (its two-argument overload), which runs one
//   depth-first search from every unvisited vertex in index order. On a graph that stores both
//   directions of every edge, the vertices reached from a root are exactly its undirected
//   component. (The named-parameter overload insists on an undirected_tag, which the CSR graph
//   does not offer; it would give the same result.)
// - Labels: renumbered afterwards by smallest ball index, whatever order the search used.
// - Size D: the largest pair span |x_a - x_b| + (r_a + r_b) over the fragment. The span is
//   written so that swapping a and b gives the same bits, so D does not depend on ball order.
#include "breakage/fragments.hpp"

#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/graph/connected_components.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace crumble {
namespace {

using Vertex = std::uint32_t;
using BondGraph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property,
                                                     boost::no_property, boost::no_property,
                                                     Vertex, Vertex>;

// m^2. Written out (not Eigen's reduction) so that dist2(a, b) and dist2(b, a) are the same
// bits: the differences only change sign.
double dist2(const Vec3& a, const Vec3& b) {
  const double dx = a[0] - b[0];
  const double dy = a[1] - b[1];
  const double dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

// m: centre distance plus both radii, (r_a + r_b) grouped so the value is symmetric in a, b.
double span(const std::vector<Vec3>& x, const std::vector<double>& r, Index a, Index b) {
  return std::sqrt(dist2(x[a], x[b])) + (r[a] + r[b]);
}

// Largest pair span over the balls ids[0..k), k >= 1, a = b included (span(a, a) = 2 r_a).
// With one common radius, max(sqrt(d2) + 2r) = sqrt(max d2) + 2r exactly (sqrt and + are
// monotone in IEEE arithmetic), so only the largest squared distance is searched.
double largest_span(const std::vector<Vec3>& x, const std::vector<double>& r, const Index* ids,
                    std::size_t k) {
  const double r0 = r[ids[0]];
  bool equal_radii = true;
  for (std::size_t a = 1; a < k && equal_radii; ++a) equal_radii = r[ids[a]] == r0;
  if (equal_radii) {
    double d2_max = 0.0;
    for (std::size_t a = 0; a < k; ++a) {
      const Vec3& xa = x[ids[a]];
      for (std::size_t b = a + 1; b < k; ++b) d2_max = std::max(d2_max, dist2(xa, x[ids[b]]));
    }
    return std::sqrt(d2_max) + (r0 + r0);
  }
  double D = r0 + r0;
  for (std::size_t a = 0; a < k; ++a) {
    D = std::max(D, r[ids[a]] + r[ids[a]]);
    for (std::size_t b = a + 1; b < k; ++b) D = std::max(D, span(x, r, ids[a], ids[b]));
  }
  return D;
}

// Ball of ids[0..k) whose span with ball a is largest.
Index farthest_from(const std::vector<Vec3>& x, const std::vector<double>& r, Index a,
                    const Index* ids, std::size_t k) {
  Index best = a;
  double best_span = -1.0;
  for (std::size_t j = 0; j < k; ++j) {
    const double s = span(x, r, a, ids[j]);
    if (s > best_span) {
      best_span = s;
      best = ids[j];
    }
  }
  return best;
}

// Exact reduction for big fragments (k > 64). Two farthest-ball sweeps find a pair (a, b) with
// span L <= D. With c the midpoint of a and b and M = max_j (|x_j - c| + r_j), the triangle
// inequality gives span(p, q) <= (|x_p - c| + r_p) + M for any pair, so a ball p with
// |x_p - c| + r_p < L - M cannot be an end of a pair of span >= L, hence not of the largest
// pair. The kept balls are written to `kept`. The margin (1e-9 of L + |c|) covers the rounding
// of these few sums and differences (~1e-16 relative each) many times over, so the largest
// pair always survives and D is bit-identical to the plain O(k^2) search.
void keep_possible_ends(const std::vector<Vec3>& x, const std::vector<double>& r,
                        const Index* ids, std::size_t k, std::vector<Index>& kept) {
  const Index b = farthest_from(x, r, ids[0], ids, k);
  const Index a = farthest_from(x, r, b, ids, k);
  const double L = span(x, r, a, b);
  const Vec3 c = 0.5 * (x[a] + x[b]);
  double M = 0.0;
  for (std::size_t j = 0; j < k; ++j) M = std::max(M, std::sqrt(dist2(x[ids[j]], c)) + r[ids[j]]);
  const double margin = 1e-9 * (L + c.cwiseAbs().maxCoeff());
  const double threshold = L - M - margin;
  kept.clear();
  for (std::size_t j = 0; j < k; ++j) {
    if (std::sqrt(dist2(x[ids[j]], c)) + r[ids[j]] >= threshold) kept.push_back(ids[j]);
  }
}

constexpr std::size_t kDirectSearchMax = 64;  // balls; below this the plain search is cheaper

}  // namespace

Fragments find_fragments(const std::vector<Vec3>& x, const std::vector<double>& r,
                         const std::vector<double>& mass, const std::vector<Index>& bond_i,
                         const std::vector<Index>& bond_j,
                         const std::vector<std::uint8_t>& intact) {
  const std::size_t n = x.size();
  if (r.size() != n || mass.size() != n) {
    throw std::invalid_argument("find_fragments: x, r and mass must have one entry per ball (" +
                                std::to_string(n) + ", " + std::to_string(r.size()) + ", " +
                                std::to_string(mass.size()) + ")");
  }
  if (bond_j.size() != bond_i.size() || intact.size() != bond_i.size()) {
    throw std::invalid_argument("find_fragments: bond_i, bond_j and intact must have one entry "
                                "per bond (" + std::to_string(bond_i.size()) + ", " +
                                std::to_string(bond_j.size()) + ", " +
                                std::to_string(intact.size()) + ")");
  }
  if (n > static_cast<std::size_t>(std::numeric_limits<Index>::max())) {
    throw std::invalid_argument("find_fragments: too many balls for Index");
  }
  const auto in_range = [n](Index i) { return i >= 0 && static_cast<std::size_t>(i) < n; };

  // Every bond is checked, broken or not: a bad index is a bug upstream, whatever its state.
  std::size_t intact_count = 0;
  for (std::size_t b = 0; b < intact.size(); ++b) {
    if (!in_range(bond_i[b]) || !in_range(bond_j[b])) {
      throw std::invalid_argument("find_fragments: bond " + std::to_string(b) + " joins balls " +
                                  std::to_string(bond_i[b]) + " and " + std::to_string(bond_j[b]) +
                                  ", outside [0, " + std::to_string(n) + ")");
    }
    intact_count += intact[b] != 0;
  }
  std::vector<std::pair<Vertex, Vertex>> edges;  // both directions of every intact bond
  edges.reserve(2 * intact_count);
  for (std::size_t b = 0; b < intact.size(); ++b) {
    if (intact[b] == 0) continue;
    const auto i = static_cast<Vertex>(bond_i[b]);
    const auto j = static_cast<Vertex>(bond_j[b]);
    edges.emplace_back(i, j);
    edges.emplace_back(j, i);
  }
  const BondGraph graph(boost::edges_are_unsorted_multi_pass, edges.begin(), edges.end(),
                        static_cast<Vertex>(n));
  std::vector<Vertex> component(n);
  const Vertex count = boost::connected_components(graph, component.data());

  // Renumber: fragment f is the f-th component met in ascending ball order, so the list comes
  // out sorted by label (= its first ball) and masses are summed in ascending ball order.
  Fragments out;
  out.label.resize(n);
  out.list.reserve(count);
  std::vector<Index> rank(count, -1);  // component id -> position in out.list
  for (std::size_t i = 0; i < n; ++i) {
    Index& f = rank[component[i]];
    if (f < 0) {
      f = static_cast<Index>(out.list.size());
      out.list.push_back(Fragment{static_cast<Index>(i), 0, 0.0, 0.0});
    }
    Fragment& frag = out.list[f];
    out.label[i] = frag.label;
    ++frag.balls;
    frag.mass += mass[i];
  }

  // Group ball indices by fragment (counting sort, ascending within each), then size each one.
  std::vector<Index> first(out.list.size() + 1, 0);
  for (std::size_t f = 0; f < out.list.size(); ++f) first[f + 1] = first[f] + out.list[f].balls;
  std::vector<Index> members(n);
  std::vector<Index> next(first.begin(), first.end() - 1);
  for (std::size_t i = 0; i < n; ++i) members[next[rank[component[i]]]++] = static_cast<Index>(i);
  std::vector<Index> kept;
  for (std::size_t f = 0; f < out.list.size(); ++f) {
    const Index* ids = members.data() + first[f];
    const auto k = static_cast<std::size_t>(out.list[f].balls);
    if (k > kDirectSearchMax) {
      keep_possible_ends(x, r, ids, k, kept);
      out.list[f].D = largest_span(x, r, kept.data(), kept.size());
    } else {
      out.list[f].D = largest_span(x, r, ids, k);
    }
  }
  return out;
}

}  // namespace crumble
