// The error of a scene that cannot be run as written: its message names the file (or the
// --set override), the line, the key and what is allowed. Thrown by the scene reader and by the
// checks of building a simulation from a scene.
#pragma once
#include <stdexcept>

namespace crumble {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace crumble
