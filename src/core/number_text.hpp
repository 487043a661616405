// Numbers as text, the project's two forms: exact (the shortest decimal that reads back as the
// same double, std::to_chars' round-trip guarantee: files and values a user may paste back) and
// short (a few significant digits, for messages about derived quantities).
#pragma once
#include <charconv>
#include <cstdio>
#include <string>

namespace crumble {

inline std::string exact_text(double x) {
  char buf[32];  // the longest shortest-round-trip double is 24 characters
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

// A 3-vector in TOML's array form, each component exact: "[x, y, z]".
inline std::string exact_vector_text(double x, double y, double z) {
  return "[" + exact_text(x) + ", " + exact_text(y) + ", " + exact_text(z) + "]";
}

inline std::string short_text(double x, int digits = 4) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

}  // namespace crumble
