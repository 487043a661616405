// Small vector vocabulary shared by every floor of crumble.
// Units: SI throughout (m, kg, s, N, Pa, J).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <cstddef>
#include <cstdint>

namespace crumble {

using Vec3 = Eigen::Vector3d;

// Index of a ball in the Scene arrays (0-based, file order for explicit balls).
using Index = std::int32_t;

inline double sq(double a) { return a * a; }

}  // namespace crumble
