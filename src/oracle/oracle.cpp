#include "oracle/oracle.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/number_text.hpp"
#include "oracle/families.hpp"

namespace crumble::oracle {

namespace {

std::vector<Case> make_cases() {
  std::vector<Case> v;
  for (std::vector<Case> (*family)() : {impact_cases, bond_cases, crush_cases, triaxial_cases})
    for (Case& c : family()) v.push_back(std::move(c));
  return v;
}

}  // namespace

const std::vector<Case>& cases() {
  static const std::vector<Case> all = make_cases();
  return all;
}

const Case* find_case(const std::string& name) {
  for (const Case& c : cases())
    if (c.name == name) return &c;
  return nullptr;
}

std::string expected_json(const Case& c) {
  std::ostringstream s;
  s << "{\n  \"case\": \"" << c.name << "\",\n  \"summary\": \"" << c.summary << "\",\n  \"quantities\": [\n";
  for (std::size_t k = 0; k < c.quantities.size(); ++k) {
    const Quantity& q = c.quantities[k];
    s << "    {\"name\": \"" << q.name << "\", \"unit\": \"" << q.unit << "\", \"expected\": " << exact_text(q.expected)
      << ", \"tolerance\": " << exact_text(q.tolerance) << ", \"relative\": " << (q.relative ? "true" : "false")
      << ", \"reason\": \"" << q.reason << "\"}" << (k + 1 < c.quantities.size() ? "," : "") << "\n";
  }
  s << "  ],\n  \"results\": \"" << c.results << "\"\n}\n";
  return s.str();
}

Observed observe(const Case& c, const std::string& dir) { return c.observer(c, dir); }

std::string scene_comment(const std::string& name, const std::string& summary) {
  return "# " + summary + "\n# Exported by `crumble oracle export " + name +
         "`; run `crumble run scene.toml --out out` in this\n# folder, then `crumble oracle judge " + name +
         " .` (the expected values: expected.json).\n";
}

std::string deck_comment(const std::string& name, const std::string& summary, const std::string& peer,
                         const std::string& run) {
  return "# " + summary + "\n# Exported by `crumble oracle export " + name + " DIR --for " + peer + "`; run `" + run +
         "` in this\n# folder (it writes trace.csv), then `crumble oracle judge " + name + " .`.\n";
}

std::string yade_trace_writer(const std::string& columns) {
  return "with open(\"trace.csv\", \"w\") as out:\n    out.write(\"" + columns +
         "\\n\")\n    for row in rows:\n        out.write(\",\".join(\"%.17g\" % x for x in row) + \"\\n\")\n"
         "print(\"case.py: wrote trace.csv, %d rows\" % len(rows))\n";
}

std::string trace_in(const std::string& dir) {
  const std::string path = dir + "/trace.csv";
  return std::ifstream(path) ? path : std::string();
}

Observed in_quantity_order(const Case& c, const std::vector<double>& values, std::string source) {
  Observed o;
  o.source = std::move(source);
  for (std::size_t k = 0; k < c.quantities.size(); ++k) o.values.push_back({c.quantities[k].name, values.at(k)});
  return o;
}

int judge(const Case& c, const Observed& o, std::FILE* out) {
  int failed = 0;
  std::fprintf(out, "%s: %s\nread: %s\n", c.name.c_str(), c.summary.c_str(), o.source.c_str());
  for (const Quantity& q : c.quantities) {
    double v = NAN;
    for (const auto& [name, value] : o.values)
      if (name == q.name) v = value;
    const double err = q.relative ? std::abs(v - q.expected) / std::abs(q.expected) : std::abs(v - q.expected);
    const bool pass = err <= q.tolerance;  // NaN (not observed) fails
    failed += !pass;
    std::fprintf(out, "%-18s expected %-14s observed %-14s %s error %-10s tolerance %-8s %s  (%s)\n", q.name.c_str(),
                 short_text(q.expected, 6).c_str(), short_text(v, 6).c_str(), q.relative ? "rel." : "abs.",
                 short_text(err, 3).c_str(), short_text(q.tolerance, 3).c_str(), pass ? "PASS" : "FAIL", q.unit.c_str());
  }
  std::fprintf(out, "%s: %d of %zu quantities pass, %d fail\n", c.name.c_str(), int(c.quantities.size()) - failed,
               c.quantities.size(), failed);
  return failed;
}

}  // namespace crumble::oracle
