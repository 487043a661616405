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
// Encoding: binary inline in each DataArray (base64 of zlib-compressed blocks, UInt64 block
// headers), not appended raw data: Debian 12's ParaView 5.11 with its current libexpat (2.5.0
// with the reparse-deferral fix) cannot read files whose raw data follow the XML, and the inline
// form reads everywhere at about 1.3 x the size. Every file is written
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

// The contact network of a frame (`[output] frame_contacts`), in its own file so that ParaView
// shows it as an object of its own: two points per ball-ball contact (the centres of i and j,
// points 2k and 2k+1) and one line per contact (cell k); cell data "ball_i", "ball_j" (Int32),
// "normal_force" (N), "shear_force" (N, magnitude), "sliding" (UInt8, 1 where the shear force
// has reached the Coulomb limit mu Fn), "same_agglomerate" (UInt8); point data "normal_force"
// (the contact's value on both of its points, so a Tube filter can follow it); field data step
// and TimeValue. The forces are those of the step's force evaluation, made before its leapfrog
// moved the centres on by v dt (MODEL section 1): the points are the frame's centres. All arrays
// have one entry per contact; x has one entry per ball.
struct ContactFrameData {
  std::int64_t step = 0;
  double time = 0.0;                  // s
  const std::vector<Vec3>* x = nullptr;  // m, ball centres
  std::vector<Index> i, j;
  std::vector<double> normal_force, shear_force;  // N
  std::vector<std::uint8_t> sliding, same_agglomerate;
};

// Throws std::invalid_argument on inconsistent sizes or ball indices, std::runtime_error when
// the file cannot be written.
void write_contacts_vtp(const std::string& path, const ContactFrameData& contacts);

// The contacts file of a frame file: "frames/frame_000120.vtp" -> "frames/contacts_000120.vtp".
std::string contacts_path_for(const std::string& frame_path);

// "frame_000120.vtp": the frame file name of a step, at least 6 digits, in step order.
std::string frame_file_name(std::int64_t step);

// A ParaView .pvd time collection that is valid at every instant, even if the process is
// killed, and costs about the same per frame however many frames it lists. Times must strictly
// increase (ParaView keys frames by time); file names are relative to the .pvd's directory.
//
// Layout: the XML header, one DataSet line per frame, the closing tail. A line is placed so that
// it and the tail end within the same 4096-byte page of the file; a line that would not is moved
// to the start of the next page by a run of spaces (whitespace between elements is valid XML).
// The bytes are a function of the list alone, so a resumed run's file equals a straight run's.
// add() then writes the new line and the tail over the old tail in one pwrite(2) that stays
// inside one page: Linux copies a write to a regular file page by page and a fatal signal can
// stop it only between pages, so a kill leaves the old or the new collection. When the new line
// starts a page, the whole file is rewritten instead, through pvd_path + ".tmp" and a rename;
// that happens once per ~40 frames.
class PvdWriter {
 public:
  // Writes the collection with `entries` (a resumed run's frames so far; replaces any file).
  explicit PvdWriter(std::string pvd_path, std::vector<std::pair<double, std::string>> entries = {});
  ~PvdWriter();
  PvdWriter(const PvdWriter&) = delete;
  PvdWriter& operator=(const PvdWriter&) = delete;
  const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }
  // Lists `relative_file` at `time` (s). Throws std::invalid_argument if time is not finite
  // or not greater than the previous time, std::runtime_error if the file cannot be written.
  void add(double time, const std::string& relative_file);

 private:
  void rewrite();

  std::string path_;
  std::vector<std::pair<double, std::string>> entries_;  // (time s, relative file)
  int fd_ = -1;                // open on path_ for the in-page writes
  std::int64_t tail_at_ = 0;   // byte offset of the closing tail
};

}  // namespace crumble
