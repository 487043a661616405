// What the golden and protocol tests print beside their energy bounds: the largest
// |residual| / |E_boundary| over a run's history rows (MODEL (56)), rows with no boundary work
// left out.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "protocol/measure.hpp"

namespace crumble::test {

inline double largest_residual_ratio(const std::vector<Row>& rows) {
  double worst = 0.0;
  for (const Row& r : rows)
    if (r.E.boundary != 0.0) worst = std::max(worst, std::abs(r.E.residual() / r.E.boundary));
  return worst;
}

}  // namespace crumble::test
