// Seeded random numbers for building a specimen (MODEL section 4: everything random comes from one
// seeded generator, the same seed gives the same specimen bit for bit).
//
// std::mt19937_64 is fully specified by the C++ standard (its seeding too), so its 64-bit words
// are the same everywhere; the std distributions are not, so words are converted here by hand.
// Nothing here calls sin/cos/log (glibc picks CPU-specific code paths for them): only
// + - * / and sqrt, which IEEE 754 rounds exactly.
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>

#include "core/vec.hpp"

namespace crumble {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  // One raw 64-bit word.
  std::uint64_t word() { return engine_(); }

  // Uniform in [0, 1): the top 53 bits of a word, times 2^-53 (every value a multiple of 2^-53).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // Uniform integer in [0, n), n >= 1, without modulo bias: words below 2^64 mod n are
  // rejected, so the accepted range holds a whole number of copies of every residue.
  std::uint64_t below(std::uint64_t n) {
    if (n == 0) throw std::invalid_argument("Rng::below: n must be at least 1");
    const std::uint64_t reject_under = (0 - n) % n;  // (2^64 - n) mod n = 2^64 mod n
    for (;;) {
      const std::uint64_t w = engine_();
      if (w >= reject_under) return w % n;
    }
  }

 private:
  std::mt19937_64 engine_;
};

// Uniform point in the axis-aligned box [lo, hi] (m); draws x, then y, then z (named
// statements, because the evaluation order of constructor arguments is unspecified).
inline Vec3 uniform_point(Rng& rng, const Vec3& lo, const Vec3& hi) {
  const double ux = rng.uniform();
  const double uy = rng.uniform();
  const double uz = rng.uniform();
  return Vec3(lo.x() + ux * (hi.x() - lo.x()), lo.y() + uy * (hi.y() - lo.y()),
              lo.z() + uz * (hi.z() - lo.z()));
}

// Rotation matrix of the unit quaternion (w, x, y, z) (Hamilton convention, active rotation).
inline Eigen::Matrix3d rotation_from_quaternion(double w, double x, double y, double z) {
  Eigen::Matrix3d R;
  R << 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
       2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
       2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y);
  return R;
}

// Uniform random rotation on SO(3) (Haar measure) without trigonometry: a point uniform in the
// cube [-1, 1]^4, kept only inside the unit 4-ball, is uniform in the ball, so its direction is
// uniform on the 3-sphere; unit quaternions uniform on S^3 map to uniform rotations. Points with
// |q|^2 <= 1e-6 are also rejected (a tiny isotropic core, so uniformity is kept) to avoid
// normalising a vector whose direction is dominated by rounding. Acceptance is pi^2/32 ~ 0.31.
inline Eigen::Matrix3d random_rotation(Rng& rng) {
  double q[4];
  double n2 = 0.0;
  do {
    n2 = 0.0;
    for (double& c : q) {
      c = 2.0 * rng.uniform() - 1.0;
      n2 += c * c;
    }
  } while (!(n2 > 1.0e-6 && n2 <= 1.0));
  const double inv = 1.0 / std::sqrt(n2);
  return rotation_from_quaternion(q[0] * inv, q[1] * inv, q[2] * inv, q[3] * inv);
}

}  // namespace crumble
