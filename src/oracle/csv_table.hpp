// A CSV file of numbers read by column name: the results the oracle's judge reads (the other
// code's trace.csv, crumble's history.csv, walls.csv, breaks.csv, final.csv).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace crumble::oracle {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;  // a field that is not a number (a stage name, a mode) is NaN
  std::vector<std::vector<std::string>> fields;  // each row's fields as written (the stage names)
  std::string path;
  // The index of the column; throws naming the file when it has none of that name.
  std::size_t col(const std::string& name) const;
  // The column of that name, a value per row; throws as col does.
  std::vector<double> column(const std::string& name) const;
};

// Throws std::runtime_error naming the file when it cannot be read, is empty or has no rows,
// or naming the line when a row has another number of fields than the header. With
// allow_no_rows, a header alone is a table without rows (breaks.csv of a run without breaks).
Table read_table(const std::string& path, bool allow_no_rows = false);

}  // namespace crumble::oracle
