// scene_toml: the strict reader of scene files into a SceneSpec.
// Every key is checked: an unknown key, a wrong type, a missing required key, a non-finite or
// out-of-range value, a dangling material name or an inconsistent table is a SceneError whose
// message reads "FILE:LINE: key 'table.key': <problem>; allowed: <what is allowed>".
// Entries of arrays of tables are named by their `name` where they have one
// ('stage.shear.friction'), otherwise by their 0-based index ('ball[3].radius').
// [import] loads its CSV files here too (csv_import.hpp): their errors read
// "CSVFILE:LINE: column N 'NAME': <problem>; allowed: ...".
// Geometry is checked too: two balls with one centre (their contact normal is
// undefined) or overlapping by more than 10% of the smaller radius, a ball behind a wall or
// overlapping it by more than 10% of its radius, a wall with every ball behind it (its normal
// points outwards), and counts whose run would not fit in memory (run_memory_bytes).
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "input/scene_error.hpp"
#include "input/scene_spec.hpp"

namespace crumble {

// Bytes of physical memory of this machine: the memory limit of read_scene.
std::uint64_t physical_memory_bytes();

// An upper estimate of the memory a run of `balls` balls and `bonds` bonds needs, bytes: the
// engine's per-ball arrays, candidate pairs and contacts, bonds (test_edge_cases checks it
// against what build_simulation and the first steps allocate).
std::uint64_t run_memory_bytes(std::uint64_t balls, std::uint64_t bonds);

// Reads and validates the scene file at `path`. `overrides` are the "KEY=VALUE" strings of
// `--set`: KEY a dotted path whose array-of-tables entries are addressed by their
// `name` (stage.shear.friction), VALUE in TOML syntax. They are applied to the parsed document
// before validation, so they pass the same checks; their errors name "--set KEY" in place of
// "FILE:LINE". Throws SceneError when the file is missing or unreadable, is not TOML, or fails
// a check.
SceneSpec read_scene(const std::string& path, const std::vector<std::string>& overrides = {});

// Same, from the text of a scene; `path` is used in messages, stored in SceneSpec::path, and
// its folder is the one [import] paths are relative to. A scene whose run would need more than
// `memory_limit` bytes (run_memory_bytes) is refused before anything of that size is allocated.
SceneSpec read_scene_text(const std::string& text, const std::string& path,
                          const std::vector<std::string>& overrides = {},
                          std::uint64_t memory_limit = physical_memory_bytes());

}  // namespace crumble
