// A run's VTK time series: frames.pvd + frames/frame_NNNNNN.vtp (balls and bonds) and
// walls.pvd + frames/walls_NNNNNN.vtp, written from the engine's Scene.
#pragma once
#include <string>

#include "breakage/fragments.hpp"
#include "engine/engine.hpp"
#include "io/vtk_frames.hpp"

namespace crumble {

class FrameSeries {
 public:
  // Creates dir/frames; a resumed run passes the frames listed so far (OutputCursor).
  explicit FrameSeries(const std::string& dir,
                       std::vector<std::pair<double, std::string>> frames = {},
                       std::vector<std::pair<double, std::string>> walls = {});
  // Writes one frame of the scene as it is now, with its fragments.
  void write(const Scene& s, const Fragments& f);
  const std::vector<std::pair<double, std::string>>& frames() const { return balls_pvd_.entries(); }
  const std::vector<std::pair<double, std::string>>& walls() const { return walls_pvd_.entries(); }

 private:
  std::string dir_;
  PvdWriter balls_pvd_, walls_pvd_;
};

}  // namespace crumble
