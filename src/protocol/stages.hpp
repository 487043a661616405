// The test protocol (SPEC 5): stages run in order on one Simulation. `free` integrates for a
// duration; `isotropic` servo-controls all six box walls to the confining stress until
// equilibrium; `triaxial` drives the platens together while the lateral walls hold the
// confining stress. Output goes through hooks so this floor never touches files.
#pragma once
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/scene_spec.hpp"
#include "protocol/measure.hpp"

namespace crumble {

// A stage that cannot finish (an isotropic stage that never reaches equilibrium).
struct StageFailure : std::runtime_error { using std::runtime_error::runtime_error; };

struct Progress {
  std::string stage;
  std::int64_t stage_step;     // steps done in this stage
  double fraction;             // [0, 1] of the stage, or -1 when unknown (isotropic)
  double steps_per_second;
  std::string detail;          // e.g. strain or unbalanced ratio
};

struct RunHooks {
  std::function<void(const Simulation&, const Row&)> row;  // every history row
  std::function<void(const Simulation&, double strain, const Fragments&)> psd;  // psd_at_strain
  std::function<void(const Simulation&, const Fragments&)> frame;  // VTK frames
  std::function<void(const Progress&)> progress;  // about every 2 s of wall time
  std::function<bool()> should_stop;  // asked every 256 steps; true: stop after this step
};

// A run stopped from outside (SIGINT/SIGTERM) between two steps.
struct Interrupted : StageFailure { using StageFailure::StageFailure; };

struct StageResult {
  std::string name;
  double friction = -1.0;       // contact friction of the stage, -1: the materials' own
  std::int64_t steps = 0;
  double dt = 0.0;              // s, used in this stage
  double seconds = 0.0;         // wall time
  std::int64_t bonds_intact_at_start = 0;
  std::int64_t bonds_broken = 0;  // during the stage
  std::int64_t bonds_overstressed = 0;  // intact bonds at or past their strength at the end
                                        // (they break at the next step that may break them)
  Row last;                     // the final history row
};

// Runs every stage of the scene; throws StageFailure with a message saying how far it got.
std::vector<StageResult> run_stages(Simulation& sim, const SceneSpec& spec, const RunHooks& hooks);

}  // namespace crumble
