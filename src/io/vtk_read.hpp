// Reading a frame back (`crumble analyze FRAME.vtp`, crumble-render): crumble's own frames and
// any code's .vtp PolyData with the same layout (vtk_frames.hpp):
//   required  points (float32 or float64; the ball centres, m) and a 1-component point array
//             "radius" (m, > 0);
//   optional  lines = bonds (2 points each; other cell types are ignored), cell array
//             "bond_intact" (0 on a line = broken; absent = every bond intact), point arrays
//             "mass" (kg), "fragment" and "agglomerate" (integer ids), field data "step" and
//             "TimeValue" (s).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/vec.hpp"

namespace crumble {

struct FrameRead {
  std::vector<Vec3> x;                // m, ball centres
  std::vector<double> r;              // m, ball radii
  std::vector<Index> bond_i, bond_j;  // bond k joins bond_i[k] < bond_j[k] (swapped if needed)
  std::vector<std::uint8_t> intact;   // 1 intact, 0 broken, one per bond
  std::int64_t step = -1;             // -1: the file has no "step"
  double time = 0.0;                  // s; NaN: the file has no "TimeValue"
  // Per ball; empty when neither the file nor the caller gives them:
  std::vector<double> mass;        // kg: "mass" array, else density * 4/3 pi r^3
  std::vector<Index> fragment;     // "fragment" labels
  std::vector<Index> agglomerate;  // "agglomerate" ids
};

// Reads `path`. `density` (kg/m^3) gives masses when the file has no "mass" array; the file's
// masses win when both exist. Throws std::runtime_error naming the file and what is missing or
// malformed (unreadable or truncated file, no points, no "radius", a non-positive radius, a line
// that is not 2 points, a bond to a missing ball, an array of the wrong size).
FrameRead read_frame_vtp(const std::string& path, std::optional<double> density = std::nullopt);

// The DataSet entries of a .pvd collection in file order: (time s, file), each file as written
// in the collection resolved against the .pvd's folder. Throws std::runtime_error naming the
// file when it is not a VTK Collection or an entry lacks its time or file.
std::vector<std::pair<double, std::string>> read_pvd(const std::string& path);

}  // namespace crumble
