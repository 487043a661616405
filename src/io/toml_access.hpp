// toml_access: typed, range-checked access to one TOML table of a scene file, for the strict
// reader (scene_toml). A Section knows its table's full list of keys, so an unknown key (usually
// a typo) is reported before anything else, with the closest known key as a suggestion. Every
// failure is a SceneError reading "FILE:LINE: key 'table.key': <problem>; allowed: <what is
// allowed>" (scene_toml.hpp). Used only inside crumble_io: it exposes toml++ types.
#pragma once
#include <toml++/toml.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "input/scene_spec.hpp"
#include "io/scene_toml.hpp"

namespace crumble::toml_access {

using Keys = std::vector<std::string_view>;  // views of string literals
inline constexpr double kInf = std::numeric_limits<double>::infinity();

std::string join(const std::vector<std::string>& items);  // "a, b, c", or "(none)"
std::string type_name(const toml::node& n);               // "a string", "an array", ...

// Where a node came from: "FILE:LINE", or "--set KEY" for a node an override put there
// (overrides are parsed with that text as their source path).
std::string where(const toml::node& n, const std::string& file);

// Throws the SceneError "AT: key 'KEY': PROBLEM; allowed: ALLOWED".
[[noreturn]] void fail(const std::string& at, const std::string& key, const std::string& problem,
                       const std::string& allowed);

// An interval of allowed reals, each end open or closed; an infinite end is unbounded.
struct Range {
  double lo, hi;
  bool lo_open, hi_open;
  bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
  std::string text() const;  // "> 0", "(0, 1]", "any finite number"
};
inline constexpr Range kAny{-kInf, kInf, true, true};
inline constexpr Range kPositive{0, kInf, true, true};
inline constexpr Range kNonNegative{0, kInf, false, true};
inline constexpr Range kOpenUnit{0, 1, true, true};      // (0, 1)
inline constexpr Range kUpperUnit{0, 1, true, false};    // (0, 1]
inline constexpr Range kLowerUnit{0, 1, false, true};    // [0, 1)
inline constexpr Range kClosedUnit{0, 1, false, false};  // [0, 1]
inline constexpr Range kAtLeastOne{1, kInf, false, true};

// One TOML table of the schema; its messages name the table ('run', 'stage.shear', 'ball[3]').
// It keeps references to the table and the file name: both must outlive it.
class Section {
 public:
  // Entry `index` of an array of tables is labelled by its name where it has one. Keys in
  // `elsewhere` but not in `keys` are refused with `elsewhere_problem` rather than as unknown.
  // Throws on the first key of the table not in `keys`.
  Section(const toml::table& t, const std::string& file, const Keys& keys, std::string base, int index = -1,
          const Keys& elsewhere = {}, const std::string& elsewhere_problem = "");

  std::string key(std::string_view k) const {
    return label_.empty() ? std::string(k) : label_ + "." + std::string(k);
  }
  const toml::node* find(std::string_view k) const { return t_.get(k); }
  std::string at() const { return where(t_, file_); }
  int line() const { return static_cast<int>(t_.source().begin.line); }
  const std::string& file() const { return file_; }

  [[noreturn]] void fail_at(const toml::node& n, std::string_view k, const std::string& problem,
                            const std::string& allowed) const {
    fail(where(n, file_), key(k), problem, allowed);
  }
  [[noreturn]] void fail_missing(std::string_view k, const std::string& allowed) const {
    fail(at(), key(k), "required key is missing", allowed);
  }

  // Numbers: integers are accepted as reals; NaN, infinities and values outside r are refused.
  // `elem` prefixes the problem for array elements ("element 2: ").
  double to_number(const toml::node& n, std::string_view k, Range r, const std::string& elem = "") const;
  std::optional<double> opt_number(std::string_view k, Range r) const;
  double number(std::string_view k, Range r, std::optional<double> def = std::nullopt) const;

  std::int64_t to_integer(const toml::node& n, std::string_view k, std::int64_t lo, std::int64_t hi,
                          const std::string& elem = "") const;
  std::optional<std::int64_t> opt_integer(std::string_view k, std::int64_t lo,
                                          std::int64_t hi = INT64_MAX) const;
  std::int64_t integer(std::string_view k, std::int64_t lo, std::int64_t hi,
                       std::optional<std::int64_t> def = std::nullopt) const;

  bool boolean(std::string_view k, bool def) const;

  // A non-empty string key; `choices`, when given, lists its only valid values.
  std::optional<std::string> opt_text(std::string_view k, const Keys& choices = {}) const;
  std::string text(std::string_view k, const Keys& choices = {}) const;
  // A string key naming a file, absolute or relative to the scene file's folder; returns the
  // resolved path, refused unless it is an existing regular file.
  std::string file_path(std::string_view k) const;

  // A `name` key: no '.' (--set addresses entries as TABLE.NAME.KEY), unique among `taken`.
  template <class Spec>
  std::optional<std::string> name(const std::vector<Spec>& taken, bool required) const {
    const std::optional<std::string> s = required ? text("name") : opt_text("name");
    if (!s) return s;
    if (s->find('.') != std::string::npos)
      fail_at(*find("name"), "name", "'" + *s + "' contains a '.'",
              "a name without '.', so --set can address it");
    for (std::size_t other = 0; other < taken.size(); ++other)
      if (taken[other].name == *s)
        fail(where(*find("name"), file_), base_ + "[" + std::to_string(index_) + "].name",
             "duplicate name '" + *s + "', also the name of entry " + std::to_string(other),
             "a name no other [[" + base_ + "]] uses");
    return s;
  }

  // Index of the entry of `specs` whose name is the value of key k.
  template <class Spec>
  int lookup(std::string_view k, const std::vector<Spec>& specs, const std::string& table) const {
    const std::string s = text(k);
    std::vector<std::string> names;
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (specs[i].name == s) return static_cast<int>(i);
      names.push_back("'" + specs[i].name + "'");
    }
    fail_at(*find(k), k, "unknown " + table + " '" + s + "'", "the name of a " + table + ": " + join(names));
  }

  std::vector<double> numbers(std::string_view k, Range r) const;  // a required array
  Array3 vec3(std::string_view k, std::optional<Array3> def = std::nullopt, Range r = kAny) const;

  const toml::table* sub_table(std::string_view k) const;                 // null when absent
  std::vector<const toml::table*> table_array(std::string_view k) const;  // empty when absent

 private:
  bool allows(std::string_view k) const;

  const toml::table& t_;
  const std::string& file_;
  Keys keys_;
  std::string base_, label_;
  int index_;
};

}  // namespace crumble::toml_access
