// rapidcheck generators shared by the property tests of the contact laws.
#pragma once
#include <rapidcheck.h>

#include <cstdint>

#include "core/vec.hpp"

namespace crumble::test {

// Doubles in [lo, hi] from a 32-bit integer, so shrinking stays in range.
inline rc::Gen<double> in_range(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange<std::int64_t>(0, 1 << 30), [lo, hi](std::int64_t k) {
    return lo + (hi - lo) * double(k) / double(1 << 30);
  });
}

// Vectors with each component in [-a, a].
inline rc::Gen<Vec3> vec_in(double a) {
  return rc::gen::apply([](double x, double y, double z) { return Vec3(x, y, z); },
                        in_range(-a, a), in_range(-a, a), in_range(-a, a));
}

// v normalised, or x when it is too short to give a direction.
inline Vec3 unit(const Vec3& v) { return v.norm() > 1e-3 ? v.normalized() : Vec3(1, 0, 0); }

}  // namespace crumble::test
