// scene_toml: the strict reader of scene files (SPEC section 8) into a SceneSpec.
// Every key is checked: an unknown key, a wrong type, a missing required key, a non-finite or
// out-of-range value, a dangling material name or an inconsistent table is a SceneError whose
// message reads "FILE:LINE: key 'table.key': <problem>; allowed: <what is allowed>".
// Entries of arrays of tables are named by their `name` where they have one
// ('stage.shear.friction'), otherwise by their 0-based index ('ball[3].radius').
// [import] loads its CSV files here too (csv_import.hpp): their errors read
// "CSVFILE:LINE: column N 'NAME': <problem>; allowed: ...".
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "io/scene_spec.hpp"

namespace crumble {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Reads and validates the scene file at `path`. `overrides` are the "KEY=VALUE" strings of
// `--set` (SPEC 8): KEY a dotted path whose array-of-tables entries are addressed by their
// `name` (stage.shear.friction), VALUE in TOML syntax. They are applied to the parsed document
// before validation, so they pass the same checks; their errors name "--set KEY" in place of
// "FILE:LINE". Throws SceneError when the file is missing or unreadable, is not TOML, or fails
// a check.
SceneSpec read_scene(const std::string& path, const std::vector<std::string>& overrides = {});

// Same, from the text of a scene; `path` is used in messages, stored in SceneSpec::path, and
// its folder is the one [import] paths are relative to.
SceneSpec read_scene_text(const std::string& text, const std::string& path,
                          const std::vector<std::string>& overrides = {});

}  // namespace crumble
