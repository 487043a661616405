// A run's VTK time series: frames.pvd + frames/frame_NNNNNN.vtp (balls and bonds),
// walls.pvd + frames/walls_NNNNNN.vtp and, with `[output] frame_contacts`, contacts.pvd +
// frames/contacts_NNNNNN.vtp (the ball-ball contact network), written from the engine's Scene.
#pragma once
#include <optional>
#include <string>

#include "breakage/fragments.hpp"
#include "engine/engine.hpp"
#include "io/vtk_frames.hpp"

namespace crumble {

class FrameSeries {
 public:
  // Creates dir/frames; a resumed run passes the frames listed so far (OutputCursor). The
  // contacts collection lists the contacts file of every frame that has one.
  FrameSeries(const std::string& dir, bool contacts,
              std::vector<std::pair<double, std::string>> frames = {},
              std::vector<std::pair<double, std::string>> walls = {});
  // Writes one frame of the scene as it is now, with its fragments.
  void write(const Scene& s, const Fragments& f);
  const std::vector<std::pair<double, std::string>>& frames() const { return balls_pvd_.entries(); }
  const std::vector<std::pair<double, std::string>>& walls() const { return walls_pvd_.entries(); }

 private:
  std::string dir_;
  PvdWriter balls_pvd_, walls_pvd_;
  std::optional<PvdWriter> contacts_pvd_;
};

}  // namespace crumble
