// toml_access: the typed table accessor of the strict scene reader (see toml_access.hpp).
#include "io/toml_access.hpp"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "core/number_text.hpp"

namespace crumble::toml_access {
namespace {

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

std::string key_list(const Keys& keys) {
  std::string s;
  for (auto k : keys) s += (s.empty() ? "" : ", ") + std::string(k);
  return s;
}

std::string quoted_list(const Keys& keys) {
  std::string s;
  for (auto k : keys) s += (s.empty() ? "\"" : " or \"") + std::string(k) + "\"";
  return s;
}

}  // namespace

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& it : items) s += (s.empty() ? "" : ", ") + it;
  return s.empty() ? "(none)" : s;
}

std::string Range::text() const {
  if (lo == -kInf && hi == kInf) return "any finite number";
  if (hi == kInf) return (lo_open ? "> " : ">= ") + exact_text(lo);
  return (lo_open ? "(" : "[") + exact_text(lo) + ", " + exact_text(hi) + (hi_open ? ")" : "]");
}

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

std::string where(const toml::node& n, const std::string& file) {
  const toml::source_region& s = n.source();
  if (s.path && *s.path != file) return *s.path;
  return file + ":" + std::to_string(s.begin.line);
}

void fail(const std::string& at, const std::string& key, const std::string& problem,
          const std::string& allowed) {
  throw SceneError(at + ": key '" + key + "': " + problem + "; allowed: " + allowed);
}

Section::Section(const toml::table& t, const std::string& file, const Keys& keys, std::string base, int index,
                 const Keys& elsewhere, const std::string& elsewhere_problem)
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

bool Section::allows(std::string_view k) const {
  return std::find(keys_.begin(), keys_.end(), k) != keys_.end();
}

double Section::to_number(const toml::node& n, std::string_view k, Range r, const std::string& elem) const {
  double x = 0;
  if (const auto* f = n.as_floating_point())
    x = f->get();
  else if (const auto* i = n.as_integer())
    x = static_cast<double>(i->get());
  else
    fail_at(n, k, elem + "expected a number, got " + type_name(n), r.text());
  if (!std::isfinite(x)) fail_at(n, k, elem + exact_text(x) + " is not finite", r.text());
  if (!r.contains(x)) fail_at(n, k, elem + exact_text(x) + " is out of range", r.text());
  return x;
}

std::optional<double> Section::opt_number(std::string_view k, Range r) const {
  const toml::node* n = find(k);
  return n ? std::optional<double>(to_number(*n, k, r)) : std::nullopt;
}

double Section::number(std::string_view k, Range r, std::optional<double> def) const {
  if (auto x = opt_number(k, r)) return *x;
  if (!def) fail_missing(k, r.text());
  return *def;
}

std::int64_t Section::to_integer(const toml::node& n, std::string_view k, std::int64_t lo, std::int64_t hi,
                                 const std::string& elem) const {
  std::string allowed = "an integer >= " + std::to_string(lo);
  if (hi != INT64_MAX) allowed += " and <= " + std::to_string(hi);
  const auto* i = n.as_integer();
  if (!i) fail_at(n, k, elem + "expected an integer, got " + type_name(n), allowed);
  if (i->get() < lo || i->get() > hi)
    fail_at(n, k, elem + std::to_string(i->get()) + " is out of range", allowed);
  return i->get();
}

std::optional<std::int64_t> Section::opt_integer(std::string_view k, std::int64_t lo, std::int64_t hi) const {
  const toml::node* n = find(k);
  return n ? std::optional<std::int64_t>(to_integer(*n, k, lo, hi)) : std::nullopt;
}

std::int64_t Section::integer(std::string_view k, std::int64_t lo, std::int64_t hi,
                              std::optional<std::int64_t> def) const {
  if (auto x = opt_integer(k, lo, hi)) return *x;
  if (!def) fail_missing(k, "an integer >= " + std::to_string(lo));
  return *def;
}

bool Section::boolean(std::string_view k, bool def) const {
  const toml::node* n = find(k);
  if (!n) return def;
  if (!n->is_boolean()) fail_at(*n, k, "expected a boolean, got " + type_name(*n), "true or false");
  return n->as_boolean()->get();
}

std::optional<std::string> Section::opt_text(std::string_view k, const Keys& choices) const {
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

std::string Section::text(std::string_view k, const Keys& choices) const {
  if (auto s = opt_text(k, choices)) return *s;
  fail_missing(k, choices.size() ? quoted_list(choices) : "a non-empty string");
}

std::string Section::file_path(std::string_view k) const {
  namespace fs = std::filesystem;
  const std::string allowed = "an existing file, its path absolute or relative to the scene file's folder";
  const fs::path p = fs::path(file_).parent_path() / text(k);
  std::error_code ec;
  if (!fs::exists(p, ec)) fail_at(*find(k), k, "'" + p.string() + "' does not exist", allowed);
  if (!fs::is_regular_file(p, ec)) fail_at(*find(k), k, "'" + p.string() + "' is not a file", allowed);
  return p.string();
}

std::vector<double> Section::numbers(std::string_view k, Range r) const {
  const toml::node* n = find(k);
  if (!n) fail_missing(k, "an array of numbers, each " + r.text());
  const toml::array* a = n->as_array();
  if (!a) fail_at(*n, k, "expected an array, got " + type_name(*n), "an array of numbers, each " + r.text());
  std::vector<double> out;
  for (std::size_t e = 0; e < a->size(); ++e)
    out.push_back(to_number(*a->get(e), k, r, "element " + std::to_string(e) + ": "));
  return out;
}

Array3 Section::vec3(std::string_view k, std::optional<Array3> def, Range r) const {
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

const toml::table* Section::sub_table(std::string_view k) const {
  const toml::node* n = find(k);
  if (n && !n->is_table())
    fail_at(*n, k, "expected a table, got " + type_name(*n), "a [" + std::string(k) + "] table");
  return n ? n->as_table() : nullptr;
}

std::vector<const toml::table*> Section::table_array(std::string_view k) const {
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

}  // namespace crumble::toml_access
