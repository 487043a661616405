// A run's VTK time series (SPEC 8): frames.pvd + frames/frame_NNNNNN.vtp (balls and bonds) and
// walls.pvd + frames/walls_NNNNNN.vtp, written from the engine's Scene.
#pragma once
#include <string>

#include "breakage/fragments.hpp"
#include "engine/engine.hpp"
#include "io/vtk_frames.hpp"

namespace crumble {

class FrameSeries {
 public:
  explicit FrameSeries(const std::string& dir);  // creates dir/frames
  // Writes one frame of the scene as it is now, with its fragments.
  void write(const Scene& s, const Fragments& f);

 private:
  std::string dir_;
  PvdWriter balls_pvd_, walls_pvd_;
};

}  // namespace crumble
