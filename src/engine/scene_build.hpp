// From the validated SceneSpec to the runtime Simulation: explicit balls, bonds and walls, or
// the generated specimen of MODEL section 4 or an imported packing inside six box walls.
#pragma once
#include <string>

#include "engine/engine.hpp"
#include "input/scene_spec.hpp"

namespace crumble {

// What was built, for `crumble check` and summary.json.
struct BuildReport {
  bool generated = false;           // the specimen of [specimen]
  double exo_scale_factor = 0.0;    // common factor on the drawn diameters
  double exo_void_ratio = 0.0;
  double exo_mean_overlap = 0.0;    // relative to the smaller radius
  double exo_max_overlap = 0.0;
  double max_ball_overlap_rel = 0.0;  // between agglomerates, relative to r
  double build_seconds = 0.0;
};

// Throws SceneError (io/scene_toml.hpp) for what only the built scene tells: a time step that
// is not finite (every ball fixed and no run.dt), or a free stage's duration below one time
// step or above an int64 count of steps.
Simulation build_simulation(const SceneSpec& spec, BuildReport* report = nullptr);

// True if the walls are the six box walls of a [specimen] or an [import] box, in the order x-, x+, y-, y+, z-, z+
// (z+ is the top platen).
bool has_box(const Scene& s);
// Box edge lengths from the six box walls, m; zero if there is no box.
Vec3 box_lengths(const Scene& s);

}  // namespace crumble
