// The natural logarithm from +, -, *, / and frexp only, so that it gives the same bits on every
// x86-64 CPU (glibc's log picks CPU-specific code paths). Used where a scene's input passes
// through a logarithm (a coefficient of restitution to a damping ratio, MODEL (61)).
#pragma once
#include <cmath>
#include <limits>

namespace crumble {

// x > 0 finite: x = m 2^k with m in [sqrt(1/2), sqrt(2)) (frexp and one exact doubling), then
// ln x = k ln 2 + 2 atanh(s), s = (m - 1)/(m + 1), |s| <= 0.172, summed as
// 2 (s + s^3/3 + s^5/5 + ...) until a term no longer changes the sum (about 12 terms).
// Within a few ulp of the exact value. x = 0 gives -inf; x < 0 or NaN gives NaN.
inline double portable_log(double x) {
  if (!(x >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return -std::numeric_limits<double>::infinity();
  if (x == std::numeric_limits<double>::infinity()) return x;
  int k = 0;
  double m = std::frexp(x, &k);  // m in [1/2, 1)
  if (m < 0.70710678118654752) { m *= 2.0; --k; }
  const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
  double term = s, sum = 0.0;
  for (int odd = 1; odd < 200; odd += 2) {
    const double next = sum + term / odd;
    if (next == sum) break;
    sum = next;
    term *= s2;
  }
  constexpr double kLn2 = 0.69314718055994530942;
  return double(k) * kLn2 + 2.0 * sum;
}

}  // namespace crumble
