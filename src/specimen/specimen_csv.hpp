// A specimen as the two CSV files a scene's [import] reads (io/csv_import.hpp): balls.csv with
// the columns x, y, z, r (m) and agg (the agglomerate), one ball per line in ball order, and
// bonds.csv with i, j (0-based ball indices), one bond per line in bond order. Every number is
// written exactly (the shortest decimal that reads back as the same double), so a scene that
// imports the files builds the same balls and bonds bit for bit.
#pragma once
#include <string>

#include "specimen/specimen.hpp"

namespace crumble {

std::string balls_csv(const Specimen& s);
std::string bonds_csv(const Specimen& s);

}  // namespace crumble
