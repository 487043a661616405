// The test protocol (MODEL section 5): stages run in order on one Simulation. `free` integrates for a
// duration; `isotropic` servo-controls all six box walls to the confining stress until
// equilibrium; `triaxial` drives the platens together while the lateral walls hold the
// confining stress. Output goes through hooks so this floor never touches files.
#pragma once
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "input/scene_spec.hpp"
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

struct RunProgress;

struct RunHooks {
  std::function<void(const Simulation&, const Row&)> row;  // every history row
  std::function<void(const Simulation&, double strain, const Fragments&)> psd;  // psd_at_strain
  std::function<void(const Simulation&, const Fragments&)> frame;  // VTK frames
  std::function<void(const Progress&)> progress;  // about every 2 s of wall time
  std::function<bool()> should_stop;  // asked every 256 steps; true: stop after this step
  // After every complete step (its rows, snapshots and frames written): the state is then a
  // consistent point to continue from. `stopping`: the run is about to stop on a signal;
  // `stage_seconds`: wall time of the stage so far, earlier processes included.
  std::function<void(const Simulation&, const RunProgress&, bool stopping, double stage_seconds)> checkpoint;
  // After each stage has finished, with `next` positioned at the start of the following stage
  // (what run_stages would continue from): true stops the run there, and run_stages returns the
  // results of the stages done. A prepared specimen is saved from here.
  std::function<bool(const Simulation&, const RunProgress& next)> stage_end;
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

// Where a run is in its list of stages: everything besides the Simulation that the stage loops
// carry from one step to the next. A checkpoint stores it; run_stages continues from it.
struct RunProgress {
  std::size_t stage = 0;       // index into SceneSpec::stages of the stage under way
  bool begun = false;          // the stage's begin() ran (its references are set)
  std::int64_t steps_in_stage = 0;  // steps done in this stage
  StageReference ref;          // the stage's references (box, N_p, initial PSD)
  std::int64_t bonds_intact_at_start = 0;
  std::size_t next_psd = 0;    // next entry of psd_at_strain to write
  double next_frame_strain = 0.0;  // axial strain of the next frame
  bool done = false;           // isotropic: equilibrium reached
  double worst = 0.0, ratio = 0.0;  // isotropic: last equilibrium check (for messages)
  double seconds_before = 0.0;  // wall time of this stage in earlier (interrupted) processes
  Row last;                    // the stage's latest history row
  std::vector<StageResult> results;  // stages finished
};

// The contact friction the stage gives ball-ball contacts (MODEL section 5), from its
// `friction` and `intra_friction` (absent: -1, the materials' own min(mu_i, mu_j)), into
// Scene::stage_friction and stage_intra_friction, the one place the engine reads it from (each
// pair's mu is derived from it, engine/verlet_list.cpp).
void set_stage_friction(Scene& s, const StageSpec& st);

// Runs the stages of the scene from `progress` (a fresh RunProgress: from the start) and
// returns the results of every stage; throws StageFailure with a message saying how far it got.
std::vector<StageResult> run_stages(Simulation& sim, const SceneSpec& spec, const RunHooks& hooks,
                                    RunProgress progress = {});

}  // namespace crumble
