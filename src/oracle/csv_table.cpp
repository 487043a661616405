#include "oracle/csv_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace crumble::oracle {

std::size_t Table::col(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw std::runtime_error(path + ": no column '" + name + "'");
  return std::size_t(it - header.begin());
}

std::vector<double> Table::column(const std::string& name) const {
  const std::size_t c = col(name);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& row : rows) v.push_back(row[c]);
  return v;
}

Table read_table(const std::string& path, bool allow_no_rows) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  Table t;
  t.path = path;
  std::string line;
  auto split = [](const std::string& s) {
    std::vector<std::string> f(1);
    for (char ch : s) {
      if (ch == ',') f.emplace_back();
      else if (ch != '\r') f.back().push_back(ch);
    }
    return f;
  };
  if (!std::getline(in, line)) throw std::runtime_error(path + " is empty (no header)");
  t.header = split(line);
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const auto f = split(line);
    if (f.size() != t.header.size())
      throw std::runtime_error(path + ":" + std::to_string(n) + ": " + std::to_string(f.size()) + " fields, the header has " +
                               std::to_string(t.header.size()));
    std::vector<double> row;
    for (const std::string& x : f) {
      try {
        row.push_back(x.empty() ? NAN : std::stod(x));
      } catch (const std::exception&) {
        row.push_back(NAN);  // a text column (the stage name)
      }
    }
    t.rows.push_back(row);
    t.fields.push_back(f);
  }
  if (t.rows.empty() && !allow_no_rows) throw std::runtime_error(path + " has no rows");
  return t;
}

}  // namespace crumble::oracle
