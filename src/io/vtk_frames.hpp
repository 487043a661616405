// VTK output for ParaView: one .vtp PolyData per frame, walls in a sibling
// .vtp, and a hand-written .pvd collection (VTK 9.1 has no .pvd writer).
//
// Frame layout (what read_frame_vtp and crumble-render read back, and what another code must
// write for `crumble analyze`):
//   points       ball centres, float64 (bit-exact round trip), m
//   verts        one vertex cell per ball, cell k = ball k
//   lines        one 2-point line per bond (broken bonds stay listed with bond_intact = 0)
//   point data   "radius" m, "velocity" m/s, "angular_velocity" rad/s, "fragment" (label =
//                smallest ball index of the fragment, MODEL section 6), "agglomerate" (original
//                agglomerate id), "fragment_D" m (the fragment's D, paper Eq. 3), "mass" kg
//   cell data    on the lines: "bond_intact" (1 intact, 0 broken), "sigma_ratio"
//                (sigma_max / sigma_c), "tau_ratio" (tau_max / tau_c). A PolyData cell array
//                also covers the vertex cells, which come first: there bond_intact = 255
//                ("not a bond", so a ParaView Threshold at 0 or 1 keeps only bonds) and the
//                ratios are NaN.
//   field data   "step" (Int64), "TimeValue" (s; the name ParaView reads as the frame time)
// Encoding: appended raw binary, zlib compressed, UInt64 block headers. Every file is written
// under a temporary name (+ ".tmp") and renamed: a killed run leaves no partial file under a
// frame's name.
//
// Walls go to a separate small file (walls_path_for) so that ParaView colours balls and walls
// independently: quads with the 4 corners in the given order (counter-clockwise seen from inside,
// so the right-hand normal points into the specimen), cell data "wall" = the wall's index.
// The caller lists them in their own collection (walls.pvd) beside frames.pvd.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/vec.hpp"

namespace crumble {

// What one frame shows. The pointers borrow the caller's arrays for the duration of the write;
// x and r are required, every other pointer may be null (the array is then not written). Ball
// arrays have one entry per ball, bond arrays one entry per bond.
struct FrameData {
  std::int64_t step = 0;
  double time = 0.0;  // s
  // balls
  const std::vector<Vec3>* x = nullptr;             // m, centres
  const std::vector<Vec3>* v = nullptr;             // m/s
  const std::vector<Vec3>* w = nullptr;             // rad/s
  const std::vector<double>* r = nullptr;           // m, radii (> 0)
  const std::vector<Index>* fragment = nullptr;     // fragment label of each ball
  const std::vector<Index>* agglomerate = nullptr;  // agglomerate id of each ball
  const std::vector<double>* fragment_D = nullptr;  // m, D of the ball's fragment
  // bonds: ball indices (bond_i and bond_j come together), state and stress ratios
  const std::vector<Index>* bond_i = nullptr;
  const std::vector<Index>* bond_j = nullptr;
  const std::vector<std::uint8_t>* bond_intact = nullptr;  // 1 intact, 0 broken
  const std::vector<double>* bond_sigma_ratio = nullptr;   // sigma_max / sigma_c
  const std::vector<double>* bond_tau_ratio = nullptr;     // tau_max / tau_c
  // walls as quads, corners counter-clockwise seen from inside; empty = no walls file
  std::vector<std::array<Vec3, 4>> walls;
  const std::vector<double>* mass = nullptr;  // kg per ball (lets `analyze` weigh the PSD)
};

// Writes balls + bonds to `path` and, when frame.walls is not empty, the walls to
// walls_path_for(path). Throws std::invalid_argument on inconsistent sizes or bond indices
// (naming the array) and std::runtime_error when a file cannot be written.
void write_frame_vtp(const std::string& path, const FrameData& frame);

// The walls file of a frame file: same directory, file name "walls_" + the frame's file name
// with a leading "frame_" removed ("frames/frame_000120.vtp" -> "frames/walls_000120.vtp").
std::string walls_path_for(const std::string& frame_path);

// Writes only the walls file (same layout as above) with the frame's step and time.
void write_walls_vtp(const std::string& path, const std::vector<std::array<Vec3, 4>>& walls,
                     std::int64_t step, double time);

// "frame_000120.vtp": the frame file name of a step, at least 6 digits, in step order.
std::string frame_file_name(std::int64_t step);

// A ParaView .pvd time collection, rewritten whole on every add() through a temporary file
// (pvd_path + ".tmp") and a rename, so that at any instant, even if the process is killed,
// pvd_path is a complete collection listing every frame added so far. The constructor writes an
// empty collection (replacing an existing file). Times must strictly increase (ParaView keys
// frames by time); file names are relative to the .pvd's directory.
class PvdWriter {
 public:
  // Starts the collection with `entries` (a resumed run's frames so far) and writes it.
  explicit PvdWriter(std::string pvd_path, std::vector<std::pair<double, std::string>> entries = {});
  const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }
  // Lists `relative_file` at `time` (s). Throws std::invalid_argument if time is not finite
  // or not greater than the previous time, std::runtime_error if the file cannot be written.
  void add(double time, const std::string& relative_file);

 private:
  void rewrite() const;

  std::string path_;
  std::vector<std::pair<double, std::string>> entries_;  // (time s, relative file)
};

}  // namespace crumble
