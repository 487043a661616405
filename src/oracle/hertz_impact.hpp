// Hertz's elastic impact in closed form (MODEL (58)): the largest overlap, the largest force and
// the contact duration of bodies of effective modulus E* (Pa), radius R* (m) and mass m* (kg)
// closing at v (m/s).
#pragma once
#include <cmath>

namespace crumble {

struct HertzImpact {
  double overlap, force, duration;  // m, N, s
};
inline HertzImpact hertz_impact(double E_star, double R_star, double m_star, double v) {
  const double k = 4.0 / 3.0 * E_star * std::sqrt(R_star);
  const double d = std::pow(15.0 * m_star * v * v / (16.0 * E_star * std::sqrt(R_star)), 0.4);
  // t_c = 2 (d/v) int_0^1 (1 - x^{5/2})^{-1/2} dx = 2.943275 d / v (the integral is (2/5) B(2/5, 1/2))
  return {d, k * std::pow(d, 1.5), 2.943275 * d / v};
}

}  // namespace crumble
