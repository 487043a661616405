#include "specimen/hcp_template.hpp"

#include <cmath>
#include <stdexcept>

namespace crumble {

namespace {

// Mathematical remainder in {0, 1} for any integer (C++ % keeps the sign of the dividend).
int mod2(int a) { return ((a % 2) + 2) % 2; }

}  // namespace

AgglomerateTemplate hcp_template(double r) {
  if (!(r > 0.0) || !std::isfinite(r)) {
    throw std::invalid_argument("hcp_template: ball radius must be positive and finite");
  }
  // Lattice in units of r: x needs |i| <= 3, y needs |j| <= 3, z needs |k| <= 2 (the layer
  // spacing 2 sqrt(6)/3 = 1.633 puts k = 3 at 4.9 > 4); a margin of 5 costs nothing.
  const int n = 5;
  const double s3 = std::sqrt(3.0);
  const double layer = 2.0 * std::sqrt(6.0) / 3.0;
  const double keep = 4.0 * (1.0 + 1.0e-9);  // R - r = 4 r, relative tolerance 1e-9 (MODEL (30))

  AgglomerateTemplate t;
  for (int k = -n; k <= n; ++k) {
    for (int j = -n; j <= n; ++j) {
      for (int i = -n; i <= n; ++i) {
        const Vec3 u(2.0 * i + mod2(j + k), s3 * (j + mod2(k) / 3.0), layer * k);
        if (u.squaredNorm() <= keep * keep) t.sites.push_back(r * u);
      }
    }
  }
  const double d0 = 2.0 * r;
  for (int a = 0; a < static_cast<int>(t.sites.size()); ++a) {
    for (int b = a + 1; b < static_cast<int>(t.sites.size()); ++b) {
      const double d = (t.sites[b] - t.sites[a]).norm();
      if (std::abs(d - d0) <= kTouchingTolerance * d0) t.touching.emplace_back(a, b);
    }
  }
  return t;
}

}  // namespace crumble
