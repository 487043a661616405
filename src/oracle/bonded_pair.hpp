// Two equal balls touching along x and joined by one parallel bond of the paper's Table 1
// (paper_materials.hpp), both held (`fixed = true`: their given velocities and spins are
// prescribed, MODEL (5)), as a crumble scene: ball 0 at the origin, ball 1 at (2 r, 0, 0).
// The pattern of scenes/bonded_pair_tension.toml; the oracle's bond cases and
// validation/test_bond_cases.cpp build their pairs from it.
#pragma once
#include <array>
#include <cstdint>
#include <string>

namespace crumble::oracle {

inline constexpr double kPairRadius = 5.0e-4;  // m, each ball (r = D/10 of the paper's largest agglomerate, 5 mm)
inline constexpr double kPairDt = 1.0e-8;      // s; both balls are held, so no critical step sets it

struct PairDrive {
  std::array<double, 3> v1{};      // m/s, ball 1's velocity (ball 0 does not translate)
  std::array<double, 3> w0{}, w1{};  // rad/s, the balls' spins
};

// The scene text: `comment` (whole "# " lines) first, then [run] with kPairDt
// and no damping, the paper's materials, the two held balls, the bond, one free stage of
// `steps` steps and a history row every step.
std::string bonded_pair_scene(const std::string& comment, const PairDrive& d, std::int64_t steps);

}  // namespace crumble::oracle
