// scene_toml: the strict scene reader (SPEC 8). Each table is read through a Section that knows
// the table's full list of keys, so an unknown key (usually a typo) is reported before anything
// else, with the closest known key as a suggestion. Message format: see scene_toml.hpp.
#include "io/scene_toml.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <string_view>
#include <utility>

namespace crumble {
namespace {

using Keys = std::vector<std::string_view>;  // views of string literals
constexpr double kInf = std::numeric_limits<double>::infinity();

// Shortest text that reads back as the same double (1e-08, 0.5).
std::string num_text(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

// A few significant digits, for derived quantities such as overlap percentages.
std::string short_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& it : items) s += (s.empty() ? "" : ", ") + it;
  return s.empty() ? "(none)" : s;
}

// An interval of allowed reals, each end open or closed; an infinite end is unbounded.
struct Range {
  double lo, hi;
  bool lo_open, hi_open;
  bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
  std::string text() const {
    if (lo == -kInf && hi == kInf) return "any finite number";
    if (hi == kInf) return (lo_open ? "> " : ">= ") + num_text(lo);
    return (lo_open ? "(" : "[") + num_text(lo) + ", " + num_text(hi) + (hi_open ? ")" : "]");
  }
};
constexpr Range kAny{-kInf, kInf, true, true};
constexpr Range kPositive{0, kInf, true, true};
constexpr Range kNonNegative{0, kInf, false, true};
constexpr Range kOpenUnit{0, 1, true, true};      // (0, 1)
constexpr Range kUpperUnit{0, 1, true, false};    // (0, 1]
constexpr Range kLowerUnit{0, 1, false, true};    // [0, 1)
constexpr Range kClosedUnit{0, 1, false, false};  // [0, 1]
constexpr Range kAtLeastOne{1, kInf, false, true};

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date or time";
  }
}

// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Where a node came from: "FILE:LINE", or "--set KEY" for a node an override put there
// (overrides are parsed with that text as their source path).
std::string where(const toml::node& n, const std::string& file) {
  const toml::source_region& s = n.source();
  if (s.path && *s.path != file) return *s.path;
  return file + ":" + std::to_string(s.begin.line);
}

[[noreturn]] void fail(const std::string& at, const std::string& key, const std::string& problem,
                       const std::string& allowed) {
  throw SceneError(at + ": key '" + key + "': " + problem + "; allowed: " + allowed);
}

// One TOML table of the schema: typed, range-checked access to its keys, and messages that
// name the table ('run', 'stage.shear', 'ball[3]').
class Section {
 public:
  // Entry `index` of an array of tables is labelled by its name where it has one. Keys in
  // `elsewhere` but not in `keys` are refused with `elsewhere_problem` rather than as unknown.
  Section(const toml::table& t, const std::string& file, const Keys& keys, std::string base, int index = -1,
          const Keys& elsewhere = {}, const std::string& elsewhere_problem = "")
      : t_(t), file_(file), keys_(keys), base_(std::move(base)), index_(index) {
    label_ = base_;
    if (index >= 0) {
      const auto* name = t_.get_as<std::string>("name");
      const bool named = name && !name->get().empty() && name->get().find('.') == std::string::npos;
      label_ += named ? "." + name->get() : "[" + std::to_string(index) + "]";
    }
    for (auto&& [k, v] : t_) {
      if (allows(k.str())) continue;
      if (std::find(elsewhere.begin(), elsewhere.end(), k.str()) != elsewhere.end())
        fail_at(v, k.str(), elsewhere_problem, key_list(keys_));
      std::string_view best;
      std::size_t best_d = SIZE_MAX;
      for (auto known : keys_) {
        const std::size_t d = edit_distance(k.str(), known);
        if (d < best_d) best_d = d, best = known;
      }
      // Close enough to suggest: at most a third of the shorter word edited, at least one edit.
      const std::size_t close = std::max<std::size_t>(1, std::min(best.size(), k.str().size()) / 3);
      const std::string hint = best_d <= close ? " (did you mean '" + std::string(best) + "'?)" : "";
      fail_at(v, k.str(), "unknown key" + hint, key_list(keys_));
    }
  }

  std::string key(std::string_view k) const {
    return label_.empty() ? std::string(k) : label_ + "." + std::string(k);
  }
  const toml::node* find(std::string_view k) const { return t_.get(k); }
  std::string at() const { return where(t_, file_); }
  int line() const { return static_cast<int>(t_.source().begin.line); }

  [[noreturn]] void fail_at(const toml::node& n, std::string_view k, const std::string& problem,
                            const std::string& allowed) const {
    fail(where(n, file_), key(k), problem, allowed);
  }
  [[noreturn]] void fail_missing(std::string_view k, const std::string& allowed) const {
    fail(at(), key(k), "required key is missing", allowed);
  }

  double to_number(const toml::node& n, std::string_view k, Range r, const std::string& elem = "") const {
    double x = 0;
    if (const auto* f = n.as_floating_point())
      x = f->get();
    else if (const auto* i = n.as_integer())
      x = static_cast<double>(i->get());
    else
      fail_at(n, k, elem + "expected a number, got " + type_name(n), r.text());
    if (!std::isfinite(x)) fail_at(n, k, elem + num_text(x) + " is not finite", r.text());
    if (!r.contains(x)) fail_at(n, k, elem + num_text(x) + " is out of range", r.text());
    return x;
  }
  std::optional<double> opt_number(std::string_view k, Range r) const {
    const toml::node* n = find(k);
    return n ? std::optional<double>(to_number(*n, k, r)) : std::nullopt;
  }
  double number(std::string_view k, Range r, std::optional<double> def = std::nullopt) const {
    if (auto x = opt_number(k, r)) return *x;
    if (!def) fail_missing(k, r.text());
    return *def;
  }

  std::int64_t to_integer(const toml::node& n, std::string_view k, std::int64_t lo, std::int64_t hi,
                          const std::string& elem = "") const {
    std::string allowed = "an integer >= " + std::to_string(lo);
    if (hi != INT64_MAX) allowed += " and <= " + std::to_string(hi);
    const auto* i = n.as_integer();
    if (!i) fail_at(n, k, elem + "expected an integer, got " + type_name(n), allowed);
    if (i->get() < lo || i->get() > hi)
      fail_at(n, k, elem + std::to_string(i->get()) + " is out of range", allowed);
    return i->get();
  }
  std::optional<std::int64_t> opt_integer(std::string_view k, std::int64_t lo,
                                          std::int64_t hi = INT64_MAX) const {
    const toml::node* n = find(k);
    return n ? std::optional<std::int64_t>(to_integer(*n, k, lo, hi)) : std::nullopt;
  }
  std::int64_t integer(std::string_view k, std::int64_t lo, std::int64_t hi,
                       std::optional<std::int64_t> def = std::nullopt) const {
    if (auto x = opt_integer(k, lo, hi)) return *x;
    if (!def) fail_missing(k, "an integer >= " + std::to_string(lo));
    return *def;
  }

  bool boolean(std::string_view k, bool def) const {
    const toml::node* n = find(k);
    if (!n) return def;
    if (!n->is_boolean()) fail_at(*n, k, "expected a boolean, got " + type_name(*n), "true or false");
    return n->as_boolean()->get();
  }

  // A string key; `choices`, when given, lists its only valid values.
  std::optional<std::string> opt_text(std::string_view k, const Keys& choices = {}) const {
    const toml::node* n = find(k);
    if (!n) return std::nullopt;
    const std::string allowed = choices.size() ? quoted_list(choices) : "a non-empty string";
    if (!n->is_string()) fail_at(*n, k, "expected a string, got " + type_name(*n), allowed);
    const std::string s = n->as_string()->get();
    if (s.empty()) fail_at(*n, k, "empty string", allowed);
    if (choices.size() && std::find(choices.begin(), choices.end(), s) == choices.end())
      fail_at(*n, k, "'" + s + "' is not a valid value", allowed);
    return s;
  }
  std::string text(std::string_view k, const Keys& choices = {}) const {
    if (auto s = opt_text(k, choices)) return *s;
    fail_missing(k, choices.size() ? quoted_list(choices) : "a non-empty string");
  }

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

  std::vector<double> numbers(std::string_view k, Range r) const {
    const toml::node* n = find(k);
    if (!n) fail_missing(k, "an array of numbers, each " + r.text());
    const toml::array* a = n->as_array();
    if (!a)
      fail_at(*n, k, "expected an array, got " + type_name(*n), "an array of numbers, each " + r.text());
    std::vector<double> out;
    for (std::size_t e = 0; e < a->size(); ++e)
      out.push_back(to_number(*a->get(e), k, r, "element " + std::to_string(e) + ": "));
    return out;
  }

  Array3 vec3(std::string_view k, std::optional<Array3> def = std::nullopt, Range r = kAny) const {
    const std::string allowed = "an array of 3 numbers" + (r.lo == -kInf ? "" : ", each " + r.text());
    const toml::node* n = find(k);
    if (!n && def) return *def;
    if (!n) fail_missing(k, allowed);
    const toml::array* a = n->as_array();
    if (!a) fail_at(*n, k, "expected an array, got " + type_name(*n), allowed);
    if (a->size() != 3) fail_at(*n, k, "has " + std::to_string(a->size()) + " elements", allowed);
    Array3 v{};
    for (std::size_t e = 0; e < 3; ++e)
      v[e] = to_number(*a->get(e), k, r, "element " + std::to_string(e) + ": ");
    return v;
  }

  const toml::table* sub_table(std::string_view k) const {
    const toml::node* n = find(k);
    if (n && !n->is_table())
      fail_at(*n, k, "expected a table, got " + type_name(*n), "a [" + std::string(k) + "] table");
    return n ? n->as_table() : nullptr;
  }
  std::vector<const toml::table*> table_array(std::string_view k) const {
    std::vector<const toml::table*> out;
    const toml::node* n = find(k);
    if (!n) return out;
    const std::string allowed = "[[" + std::string(k) + "]] entries (an array of tables)";
    if (!n->is_array()) fail_at(*n, k, "expected an array of tables, got " + type_name(*n), allowed);
    for (const toml::node& e : *n->as_array()) {
      if (!e.is_table()) fail_at(e, k, "an entry is " + type_name(e), allowed);
      out.push_back(e.as_table());
    }
    return out;
  }

 private:
  bool allows(std::string_view k) const { return std::find(keys_.begin(), keys_.end(), k) != keys_.end(); }
  static std::string key_list(const Keys& keys) {
    std::string s;
    for (auto k : keys) s += (s.empty() ? "" : ", ") + std::string(k);
    return s;
  }
  static std::string quoted_list(const Keys& keys) {
    std::string s;
    for (auto k : keys) s += (s.empty() ? "\"" : " or \"") + std::string(k) + "\"";
    return s;
  }

  const toml::table& t_;
  const std::string& file_;
  Keys keys_;
  std::string base_, label_;
  int index_;
};

const Keys kTopKeys = {"run",      "material", "bond_material", "ball",   "bond",  "wall",
                       "specimen", "walls",    "stage",         "output", "import"};
// Top-level arrays of tables, whose entries --set addresses by name.
const Keys kNamedArrays = {"material", "bond_material", "ball", "bond", "wall", "stage"};
const Keys kBallKeys = {"material", "position", "radius", "velocity",
                        "angular_velocity", "fixed", "force", "moment"};
const Keys kStageKeys = {"name", "kind", "duration", "steps", "confining_stress", "friction",
                         "intra_friction", "stress_tolerance", "unbalanced_ratio", "max_steps",
                         "platen_velocity", "axial_strain", "servo_gain", "servo_max_speed",
                         "unbreakable_bonds"};
const Keys kFreeKeys = {"name", "kind", "duration", "steps", "unbreakable_bonds"};
const Keys kIsotropicKeys = {"name", "kind", "confining_stress", "friction", "intra_friction",
                             "stress_tolerance", "unbalanced_ratio", "max_steps", "servo_gain",
                             "servo_max_speed", "unbreakable_bonds"};
const Keys kTriaxialKeys = {"name", "kind", "confining_stress", "friction", "intra_friction",
                            "platen_velocity", "axial_strain", "servo_gain", "servo_max_speed",
                            "max_steps"};

bool is_named_array(std::string_view k) {
  return std::find(kNamedArrays.begin(), kNamedArrays.end(), k) != kNamedArrays.end();
}

class SceneReader {
 public:
  explicit SceneReader(const std::string& file) : file_(file) { spec_.path = file; }

  SceneSpec read(const toml::table& root_table) {
    const Section root(root_table, file_, kTopKeys, "");
    if (const toml::node* n = root.find("import"))
      root.fail_at(*n, "import", "not yet supported (issue 7)", "scenes without [import] for now");
    if (root.find("specimen")) {
      if (const toml::node* n = root.find("ball"))
        root.fail_at(*n, "ball", "[[ball]] and [specimen] are mutually exclusive",
                     "either explicit [[ball]] entries or a generated [specimen], not both");
      if (const toml::node* n = root.find("wall"))
        root.fail_at(*n, "wall", "[[wall]] given together with [specimen], which makes its own six walls",
                     "[walls] (kn, ks, friction of the six box walls) with [specimen]");
    }
    read_run(root.sub_table("run"));
    read_materials(root);
    read_balls(root);
    read_bonds(root);
    read_walls(root);
    read_specimen(root);
    read_stages(root);
    read_output(root.sub_table("output"));
    if (spec_.balls.empty() && !spec_.specimen)
      fail(root.at(), "ball", "the scene has no balls", "[[ball]] entries or a [specimen]");
    return std::move(spec_);
  }

 private:
  void read_run(const toml::table* t) {
    if (!t) return;
    const Section s(
        *t, file_,
        {"dt", "dt_safety", "seed", "gravity", "local_damping", "neighbor_skin", "density_scaling"}, "run");
    RunSpec& r = spec_.run;
    r.dt = s.opt_number("dt", kPositive);
    r.dt_safety = s.number("dt_safety", kUpperUnit, r.dt_safety);
    r.seed = static_cast<std::uint64_t>(s.integer("seed", 0, INT64_MAX, static_cast<std::int64_t>(r.seed)));
    r.gravity = s.vec3("gravity", r.gravity);
    r.local_damping = s.number("local_damping", kLowerUnit, r.local_damping);
    r.neighbor_skin = s.number("neighbor_skin", Range{0, 2, true, false}, r.neighbor_skin);
    r.density_scaling = s.number("density_scaling", kAtLeastOne, r.density_scaling);
  }

  void read_materials(const Section& root) {
    const auto materials = root.table_array("material");
    for (std::size_t k = 0; k < materials.size(); ++k) {
      const Section s(*materials[k], file_, {"name", "density", "kn", "ks", "friction"}, "material", int(k));
      MaterialSpec m;
      m.name = *s.name(spec_.materials, true);
      m.density = s.number("density", kPositive);
      m.kn = s.number("kn", kPositive);
      m.ks = s.number("ks", kPositive);
      m.friction = s.number("friction", kNonNegative);
      spec_.materials.push_back(m);
    }
    const auto bond_materials = root.table_array("bond_material");
    for (std::size_t k = 0; k < bond_materials.size(); ++k) {
      const Section s(*bond_materials[k], file_,
                      {"name", "kn", "ks", "normal_strength", "shear_strength", "radius_factor", "breakable"},
                      "bond_material", int(k));
      BondMaterialSpec m;
      m.name = *s.name(spec_.bond_materials, true);
      m.kn = s.number("kn", kPositive);
      m.ks = s.number("ks", kPositive);
      m.normal_strength = s.number("normal_strength", kPositive);
      m.shear_strength = s.number("shear_strength", kPositive);
      m.radius_factor = s.number("radius_factor", kUpperUnit, m.radius_factor);
      m.breakable = s.boolean("breakable", m.breakable);
      spec_.bond_materials.push_back(m);
    }
  }

  void read_balls(const Section& root) {
    const auto balls = root.table_array("ball");
    for (std::size_t k = 0; k < balls.size(); ++k) {
      const Section s(*balls[k], file_, kBallKeys, "ball", int(k));
      BallSpec b;
      b.material = s.lookup("material", spec_.materials, "material");
      b.position = s.vec3("position");
      b.radius = s.number("radius", kPositive);
      b.velocity = s.vec3("velocity", Array3{});
      b.angular_velocity = s.vec3("angular_velocity", Array3{});
      b.force = s.vec3("force", Array3{});
      b.moment = s.vec3("moment", Array3{});
      if (const toml::node* n = s.find("fixed")) {
        if (n->is_boolean())
          b.fixed = n->as_boolean()->get() ? Fixity::both : Fixity::none;
        else if (s.text("fixed", {"translation", "rotation"}) == "translation")
          b.fixed = Fixity::translation;
        else
          b.fixed = Fixity::rotation;
      }
      b.line = s.line();
      spec_.balls.push_back(b);
    }
    check_overlaps(balls);
  }

  // Balls may overlap by at most 10% of the smaller radius: more is almost surely a typo in a
  // position, and would start the run with a large stored energy. Cell grid of edge 2 r_max, so
  // touching balls share or neighbour a cell; balls sorted by cell, each looks up its 27
  // neighbour cells by binary search: O(N log N) for packings. The reported pair is the first
  // by (i, j). Cell coordinates are floor() values kept as doubles (exact below 2^53 cells).
  void check_overlaps(const std::vector<const toml::table*>& tables) const {
    const auto& b = spec_.balls;
    if (b.empty()) return;
    double r_max = 0;
    Array3 lo = b[0].position;
    for (const BallSpec& ball : b) {
      r_max = std::max(r_max, ball.radius);
      for (int e = 0; e < 3; ++e) lo[e] = std::min(lo[e], ball.position[e]);
    }
    using Cell = std::array<double, 3>;
    auto cell_of = [&](const BallSpec& ball) {
      Cell c;
      for (int e = 0; e < 3; ++e) c[e] = std::floor((ball.position[e] - lo[e]) / (2 * r_max));
      return c;
    };
    std::vector<std::pair<Cell, std::size_t>> cells;  // (cell, ball), sorted
    for (std::size_t i = 0; i < b.size(); ++i) cells.emplace_back(cell_of(b[i]), i);
    std::sort(cells.begin(), cells.end());
    std::optional<std::pair<std::size_t, std::size_t>> worst;
    double worst_overlap = 0;
    for (std::size_t i = 0; i < b.size(); ++i) {
      const Cell c = cell_of(b[i]);
      for (int off = 0; off < 27; ++off) {
        const Cell nc{c[0] + off % 3 - 1, c[1] + off / 3 % 3 - 1, c[2] + off / 9 - 1};
        auto it = std::lower_bound(cells.begin(), cells.end(), std::pair{nc, std::size_t{0}});
        for (; it != cells.end() && it->first == nc; ++it) {
          const std::size_t j = it->second;
          if (j <= i) continue;
          double d2 = 0;
          for (int e = 0; e < 3; ++e)
            d2 += (b[j].position[e] - b[i].position[e]) * (b[j].position[e] - b[i].position[e]);
          const double overlap = b[i].radius + b[j].radius - std::sqrt(d2);
          if (overlap > 0.1 * std::min(b[i].radius, b[j].radius) && (!worst || std::pair{i, j} < *worst))
            worst = std::pair{i, j}, worst_overlap = overlap;
        }
      }
    }
    if (!worst) return;
    const auto [i, j] = *worst;
    const double r_min = std::min(b[i].radius, b[j].radius);
    const Section s(*tables[j], file_, kBallKeys, "ball", int(j));
    s.fail_at(*s.find("position"), "position",
              "overlaps ball " + std::to_string(i) + " by " + short_text(worst_overlap) + " m, " +
                  short_text(100 * worst_overlap / r_min) + "% of the smaller radius",
              "an overlap of at most 10% of the smaller radius");
  }

  void read_bonds(const Section& root) {
    const auto bonds = root.table_array("bond");
    std::map<std::pair<int, int>, int> seen;  // ball pair -> line of its bond
    const std::int64_t n_balls = static_cast<std::int64_t>(spec_.balls.size());
    for (std::size_t k = 0; k < bonds.size(); ++k) {
      const Section s(*bonds[k], file_, {"balls", "material"}, "bond", int(k));
      const std::string allowed =
          "[i, j], two different 0-based ball indices below " + std::to_string(n_balls);
      const toml::node* n = s.find("balls");
      if (!n) s.fail_missing("balls", allowed);
      if (n_balls < 2)
        s.fail_at(*n, "balls", "fewer than 2 [[ball]] entries to bond",
                  "[[bond]] between explicit [[ball]] entries");
      const toml::array* a = n->as_array();
      if (!a || a->size() != 2) s.fail_at(*n, "balls", "expected an array of 2 integers", allowed);
      const auto i = s.to_integer(*a->get(0), "balls", 0, n_balls - 1, "element 0: ");
      const auto j = s.to_integer(*a->get(1), "balls", 0, n_balls - 1, "element 1: ");
      if (i == j) s.fail_at(*n, "balls", "both ends are ball " + std::to_string(i), allowed);
      BondSpec bond{int(std::min(i, j)), int(std::max(i, j)), -1, s.line()};
      const auto [it, fresh] = seen.emplace(std::pair{bond.i, bond.j}, bond.line);
      if (!fresh)
        s.fail_at(*n, "balls", "duplicate of the bond at line " + std::to_string(it->second),
                  "one bond per pair of balls");
      bond.material = s.lookup("material", spec_.bond_materials, "bond_material");
      spec_.bonds.push_back(bond);
    }
  }

  void read_walls(const Section& root) {
    const auto walls = root.table_array("wall");
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const Section s(*walls[k], file_, {"name", "point", "normal", "velocity", "kn", "ks", "friction"},
                      "wall", int(k));
      WallSpec w;
      w.name = s.name(spec_.walls, false).value_or("");
      w.point = s.vec3("point");
      w.normal = s.vec3("normal");
      const double length =
          std::sqrt(w.normal[0] * w.normal[0] + w.normal[1] * w.normal[1] + w.normal[2] * w.normal[2]);
      if (!(length > 0))
        s.fail_at(*s.find("normal"), "normal", "zero-length normal", "a nonzero vector (it is normalised)");
      for (double& c : w.normal) c /= length;
      w.velocity = s.vec3("velocity", Array3{});
      w.kn = s.number("kn", kPositive);
      w.ks = s.number("ks", kPositive);
      w.friction = s.number("friction", kNonNegative);
      w.line = s.line();
      spec_.walls.push_back(w);
    }
  }

  void read_specimen(const Section& root) {
    const toml::table* t = root.sub_table("specimen");
    const toml::table* tw = root.sub_table("walls");
    if (!t) {
      if (tw)
        root.fail_at(*root.find("walls"), "walls",
                     "[walls] sets the six box walls of a [specimen], and there is none",
                     "[walls] only together with [specimen]");
      return;
    }
    const Section s(
        *t, file_,
        {"box", "agglomerates", "void_ratio", "psd", "ball_material", "bond_material", "removed_fraction"},
        "specimen");
    SpecimenSpec sp;
    sp.box = s.vec3("box", std::nullopt, kPositive);
    sp.agglomerates = int(s.integer("agglomerates", 1, INT_MAX));
    sp.void_ratio = s.number("void_ratio", kPositive);
    sp.psd = {{2.8e-3, 5.0e-3}, {0.0, 1.0}, PsdSpec::By::count};  // SPEC 4 default: uniform by count
    if (const toml::table* p = s.sub_table("psd")) sp.psd = read_psd(*p);
    sp.ball_material = s.lookup("ball_material", spec_.materials, "material");
    sp.bond_material = s.lookup("bond_material", spec_.bond_materials, "bond_material");
    sp.removed_fraction = s.number("removed_fraction", kLowerUnit, sp.removed_fraction);
    spec_.specimen = sp;
    if (!tw)
      fail(s.at(), "walls", "required key is missing: [specimen] needs [walls]",
           "a [walls] table with kn, ks, friction");
    const Section w(*tw, file_, {"kn", "ks", "friction"}, "walls");
    spec_.box_walls = BoxWallsSpec{w.number("kn", kPositive), w.number("ks", kPositive),
                                   w.number("friction", kNonNegative)};
  }

  PsdSpec read_psd(const toml::table& t) const {
    const Section s(t, file_, {"diameter", "passing", "by"}, "specimen.psd");
    PsdSpec psd;
    psd.diameter = s.numbers("diameter", kPositive);
    const std::string d_rule = "at least 2 diameters (m, > 0), strictly increasing";
    if (psd.diameter.size() < 2)
      s.fail_at(*s.find("diameter"), "diameter", "has fewer than 2 entries", d_rule);
    for (std::size_t e = 1; e < psd.diameter.size(); ++e)
      if (!(psd.diameter[e] > psd.diameter[e - 1]))
        s.fail_at(*s.find("diameter"), "diameter",
                  "element " + std::to_string(e) + " is not above the one before", d_rule);
    psd.passing = s.numbers("passing", kClosedUnit);
    const std::string p_rule = "one fraction per diameter in [0, 1], non-decreasing, first 0 and last 1";
    const toml::node& pn = *s.find("passing");
    if (psd.passing.size() != psd.diameter.size())
      s.fail_at(pn, "passing",
                std::to_string(psd.passing.size()) + " entries for " + std::to_string(psd.diameter.size()) +
                    " diameters",
                p_rule);
    for (std::size_t e = 1; e < psd.passing.size(); ++e)
      if (psd.passing[e] < psd.passing[e - 1])
        s.fail_at(pn, "passing", "element " + std::to_string(e) + " is below the one before", p_rule);
    if (psd.passing.front() != 0.0 || psd.passing.back() != 1.0)
      s.fail_at(pn, "passing", "does not run from 0 to 1", p_rule);
    psd.by = s.text("by", {"count", "mass"}) == "mass" ? PsdSpec::By::mass : PsdSpec::By::count;
    return psd;
  }

  void read_stages(const Section& root) {
    const auto stages = root.table_array("stage");
    if (stages.empty()) root.fail_missing("stage", "at least one [[stage]] with name and kind");
    for (std::size_t k = 0; k < stages.size(); ++k) {
      // The keys of the stage's kind; with an invalid kind, all stage keys (the kind is refused below).
      const auto* kind_node = stages[k]->get_as<std::string>("kind");
      const std::string kind_name = kind_node ? kind_node->get() : "";
      const Keys& keys = kind_name == "free"        ? kFreeKeys
                         : kind_name == "isotropic" ? kIsotropicKeys
                         : kind_name == "triaxial"  ? kTriaxialKeys
                                                    : kStageKeys;
      const Section s(*stages[k], file_, keys, "stage", int(k), kStageKeys,
                      "not valid for kind '" + kind_name + "'");
      StageSpec st;
      st.name = *s.name(spec_.stages, true);
      st.line = s.line();
      const std::string kind = s.text("kind", {"free", "isotropic", "triaxial"});
      if (kind == "free") {
        st.kind = StageKind::free;
        st.duration = s.opt_number("duration", kPositive);
        st.steps = s.opt_integer("steps", 1);
        const std::string one = "exactly one of duration (s, > 0) and steps (an integer > 0)";
        if (st.duration && st.steps)
          s.fail_at(*s.find("steps"), "steps", "given together with duration", one);
        if (!st.duration && !st.steps) s.fail_missing("duration", one);
        st.unbreakable_bonds = s.boolean("unbreakable_bonds", false);
        spec_.stages.push_back(st);
        continue;
      }
      st.kind = kind == "isotropic" ? StageKind::isotropic : StageKind::triaxial;
      if (!root.find("specimen"))
        s.fail_at(*s.find("kind"), "kind", "a servo stage needs the six box walls of a [specimen]",
                  "\"free\" for scenes with explicit [[ball]] entries");
      st.confining_stress = s.number("confining_stress", kPositive);
      st.friction = s.opt_number("friction", kNonNegative);
      st.intra_friction = s.opt_number("intra_friction", kNonNegative);
      st.stress_tolerance = s.number("stress_tolerance", kOpenUnit, st.stress_tolerance);
      st.unbalanced_ratio = s.number("unbalanced_ratio", kOpenUnit, st.unbalanced_ratio);
      st.max_steps = s.integer("max_steps", 1, INT64_MAX, st.max_steps);
      st.platen_velocity = s.number("platen_velocity", kPositive, st.platen_velocity);
      st.axial_strain = s.number("axial_strain", kOpenUnit, st.axial_strain);
      st.servo_gain = s.number("servo_gain", kUpperUnit, st.servo_gain);
      st.servo_max_speed = s.number("servo_max_speed", kPositive, st.servo_max_speed);
      if (st.kind == StageKind::isotropic) st.unbreakable_bonds = s.boolean("unbreakable_bonds", false);
      spec_.stages.push_back(st);
    }
  }

  void read_output(const toml::table* t) {
    if (!t) return;
    const Section s(
        *t, file_,
        {"history_every", "frames_every", "frames_every_strain", "psd_at_strain", "checkpoint_every"},
        "output");
    OutputSpec& o = spec_.output;
    o.history_every = s.integer("history_every", 1, INT64_MAX, o.history_every);
    o.frames_every = s.integer("frames_every", 0, INT64_MAX, o.frames_every);
    o.frames_every_strain = s.number("frames_every_strain", kNonNegative, o.frames_every_strain);
    if (s.find("psd_at_strain")) o.psd_at_strain = s.numbers("psd_at_strain", kClosedUnit);
    for (std::size_t e = 1; e < o.psd_at_strain.size(); ++e)
      if (!(o.psd_at_strain[e] > o.psd_at_strain[e - 1]))
        s.fail_at(*s.find("psd_at_strain"), "psd_at_strain",
                  "element " + std::to_string(e) + " is not above the one before",
                  "axial strains in [0, 1], strictly increasing");
    o.checkpoint_every = s.integer("checkpoint_every", 0, INT64_MAX, o.checkpoint_every);
    if (o.checkpoint_every > 0)
      s.fail_at(*s.find("checkpoint_every"), "checkpoint_every",
                "checkpoints are not yet supported (issue 8)", "0");
  }

  const std::string& file_;
  SceneSpec spec_;
};

// Applies one "--set KEY=VALUE" to the parsed document (SPEC 8). The value is parsed with the
// source path "--set KEY", so every message about it names the override, not a file line.
void apply_override(toml::table& root, const std::string& arg) {
  const std::size_t eq = arg.find('=');
  std::string key = arg.substr(0, std::min(eq, arg.size()));
  while (!key.empty() && key.back() == ' ') key.pop_back();  // "KEY = VALUE" as one shell word
  const std::string at = "--set " + key;
  const std::string example = "e.g. --set stage.shear.friction=0.6";
  if (eq == std::string::npos) throw SceneError(at + ": expected KEY=VALUE, " + example);
  std::vector<std::string> path(1);
  for (char c : key) {
    if (c == '.')
      path.emplace_back();
    else
      path.back().push_back(c);
  }
  for (const auto& p : path)
    if (p.empty()) throw SceneError(at + ": KEY must be a dotted path of non-empty names, " + example);
  toml::table doc;
  const std::string value = arg.substr(eq + 1);
  try {
    doc = toml::parse(std::string_view("v = " + value), std::string_view(at));
  } catch (const toml::parse_error& e) {
    throw SceneError(at + ": value '" + value + "' is not a TOML value (" + std::string(e.description()) +
                     "); strings need quotes, e.g. by='\"mass\"'");
  }
  if (doc.size() != 1) throw SceneError(at + ": value '" + value + "' is more than one TOML value");

  toml::table* t = &root;
  std::string walked;  // the part of KEY resolved so far, for messages
  for (std::size_t s = 0; s + 1 < path.size(); ++s) {
    walked += (walked.empty() ? "" : ".") + path[s];
    toml::node* n = t->get(path[s]);
    if (t == &root && is_named_array(path[s])) {
      if (s + 2 >= path.size())
        throw SceneError(at + ": [[" + path[s] + "]] entries are addressed as " + path[s] + ".NAME.KEY");
      const std::string& name = path[++s];
      std::vector<std::string> names;
      toml::table* entry = nullptr;
      if (toml::array* a = n ? n->as_array() : nullptr)
        for (toml::node& e : *a)
          if (const auto entry_name = e.is_table() ? e.as_table()->get_as<std::string>("name") : nullptr) {
            if (entry_name->get() == name && !entry) entry = e.as_table();
            names.push_back("'" + entry_name->get() + "'");
          }
      if (!entry)
        throw SceneError(at + ": no [[" + path[s - 1] + "]] entry is named '" + name +
                         "'; names: " + join(names));
      walked += "." + name;
      t = entry;
    } else if (!n) {  // an absent optional table: insert it, with this override as its source
      toml::table made = toml::parse("t = {}", std::string_view(at));
      t = t->insert_or_assign(path[s], std::move(*made.get_as<toml::table>("t"))).first->second.as_table();
    } else if (n->is_table()) {
      t = n->as_table();
    } else {
      throw SceneError(at + ": '" + walked + "' is " + type_name(*n) + ", not a table");
    }
  }
  if (t == &root && is_named_array(path.back()))
    throw SceneError(at + ": [[" + path.back() + "]] entries are addressed as " + path.back() + ".NAME.KEY");
  doc.get("v")->visit([&](auto&& v) { t->insert_or_assign(path.back(), std::move(v)); });
}

}  // namespace

SceneSpec read_scene_text(const std::string& text, const std::string& path,
                          const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(path));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw SceneError(path + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                     ": TOML syntax error: " + std::string(e.description()));
  }
  for (const std::string& o : overrides) apply_override(root, o);
  return SceneReader(path).read(root);
}

SceneSpec read_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw SceneError(path + ": cannot read the scene file: no such file");
  if (std::filesystem::is_directory(path, ec))
    throw SceneError(path + ": cannot read the scene file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot read the scene file: it cannot be opened");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw SceneError(path + ": cannot read the scene file: read error");
  return read_scene_text(text, path, overrides);
}

}  // namespace crumble
