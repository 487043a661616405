// Prepared specimens: prepare once, shear many. `crumble run SCENE --prepare STAGE` runs the
// scene's stages up to and including STAGE and saves the state there as DIR/prepared.bin (a
// checkpoint with a PreparedSection, io/checkpoint.hpp); `crumble run SCENE --from FILE` starts
// from it with the stages after STAGE, under its own --set values for those stages and for the
// output. The continuation is bit for bit the run that went through the preparation itself,
// because the saved state is the whole state and nothing else acts before the saved point.
//
// What acts before the saved point is every scene key except [output] and the stages after it:
// [run], the materials, bond materials, [specimen], [walls], [[wall]], [[ball]], [[bond]],
// [import] and the stages up to STAGE. Those are written as "key = value" lines (keys as --set
// addresses them, numbers to 17 digits) into the prepared state, and a run from it must give
// the same lines, or it is refused with the first that differs.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "input/scene_spec.hpp"

namespace crumble {

// The keys of `spec` that act up to the end of stage `last_stage`, one "key = value" line each.
std::vector<std::string> prepared_keys(const SceneSpec& spec, std::size_t last_stage);

// Index of the stage named `name` in spec, or throws std::runtime_error listing the names.
std::size_t stage_index(const SceneSpec& spec, const std::string& name, const std::string& option);

// Reads a prepared specimen file and checks it against `spec`: a prepared section (not a plain
// checkpoint), its stage present in spec with a stage after it, and the same keys up to there.
// Throws CheckpointError naming `path` and, on a mismatch, the first differing key with both
// values.
Checkpoint read_prepared_file(const std::string& path, const SceneSpec& spec);

// DIR/prepared.bin
std::string prepared_path(const std::string& dir);

}  // namespace crumble
