// csv_import: packings written by other codes (scene [import]), read as strictly as
// scene files. A file starts with a header line naming its columns (in any order, each once),
// then one record per line; fields are separated by ',' and may be padded with spaces or tabs;
// blank lines are skipped; CRLF line ends and a UTF-8 byte-order mark are accepted.
//   balls: x, y, z (m, the centre), r (m, > 0) and optionally agg (agglomerate id, an integer
//          >= -1, -1: none); one ball per line, 0-based ball index = record order.
//   bonds: i, j (0-based ball indices, different); one bond per pair of balls.
// Every problem is a SceneError whose message reads
//   "FILE:LINE: column N 'NAME': <problem>; allowed: <what is allowed>"
// (N the 1-based field position; "columns 'x', 'y', 'z'" where a problem involves several).
// Parsing uses std::from_chars: the 28,662-ball, 102,257-bond peer scene reads in under 0.1 s.
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "input/scene_spec.hpp"
#include "io/scene_toml.hpp"

namespace crumble {

// The balls of the CSV file at `path`, each with material index `material`, its agglomerate id
// (-1 without an agg column) and its CSV line in BallSpec::line. Refuses, besides malformed
// fields, an empty table and two balls overlapping by more than `max_overlap` of the smaller
// radius (by default 10%, the scene reader's limit for [[ball]] entries; below 2, so that two
// balls never share a centre).
std::vector<BallSpec> read_balls_csv(const std::string& path, int material, double max_overlap = 0.1);

// The bonds of the CSV file at `path` between `n_balls` balls, stored with i < j, each with
// bond material index `material` and its CSV line. Refuses indices out of [0, n_balls), a
// bond from a ball to itself and a second bond of one pair (in either order). An empty table
// (header only) is valid.
std::vector<BondSpec> read_bonds_csv(const std::string& path, std::size_t n_balls, int material);

struct BallOverlap {
  std::size_t i = 0, j = 0;  // ball indices, i < j
  double overlap = 0.0;      // m, r_i + r_j - |x_j - x_i|
};

// Among the pairs of `balls` overlapping by more than `fraction` of the smaller radius, the
// first by (i, j); none if there is no such pair. Cell grid of edge 2 r_max, O(N log N) for
// packings (a random gas of N balls in a box is fine too).
std::optional<BallOverlap> first_excess_overlap(const std::vector<BallSpec>& balls, double fraction);

}  // namespace crumble
