// The files of a run: history.csv, walls.csv, breaks.csv, psd.csv, final.csv, summary.json.
// Every row is flushed as it is written, so a run killed part-way leaves complete rows behind.
#pragma once
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "protocol/stages.hpp"

namespace crumble {

class RunOutput {
 public:
  // Creates `dir` (and parents) and opens the CSV files with their headers, walls.csv with a
  // column triple for each of `walls`. Throws std::runtime_error naming the path if it cannot.
  RunOutput(const std::string& dir, const std::vector<Wall>& walls);
  // Continues the files of a run from a checkpoint: each CSV file is cut back to the bytes it
  // had when the checkpoint was written (rows written after it are written again) and appended;
  // walls.csv, one row per history row, to as many rows as history.csv keeps (a run begun by a
  // crumble that wrote no walls.csv continues without it).
  // Throws std::runtime_error naming the file if one is missing or shorter than the cursor.
  RunOutput(const std::string& dir, const OutputCursor& resume);
  ~RunOutput();
  RunOutput(const RunOutput&) = delete;
  RunOutput& operator=(const RunOutput&) = delete;

  void history_row(const Row& row);
  // walls.csv's row for the history row just written: each wall's plane offset and force at
  // the row's step.
  void walls_row(const Scene& s, const Row& row);
  void new_breaks(const Simulation& sim);  // appends the breaks not yet written
  void psd_snapshot(double strain, const Fragments& f);
  void final_state(const Scene& s, const Fragments& f) const;
  void summary(const std::string& json) const;
  const std::string& dir() const { return dir_; }
  // Where each file is now (every row flushed), for a checkpoint.
  OutputCursor cursor();

 private:
  std::string dir_;
  std::FILE* history_ = nullptr;
  std::FILE* breaks_ = nullptr;
  std::FILE* walls_ = nullptr;  // absent when resuming a run that began without walls.csv
  std::ofstream psd_;
  std::size_t breaks_written_ = 0;  // how many of the run's breaks breaks.csv holds
  void check(std::FILE* f, const char* what) const;
  void check_psd();
};

// The columns of history.csv, in order (the ledger's terms, MODEL section 7, then the paper's E_d by subtraction).
extern const char* const kHistoryHeader;
// history.csv text of an earlier layout (before E_viscous) in this one; other text unchanged.
std::string history_in_this_layout(const std::string& text);

// walls.csv's header: step, time, then for each wall (by its name, or wall<k> without one)
// <name>_d (m: the plane is n.x = d, n the inward unit normal), <name>_Fn (N: the normal force
// the wall exerts on the balls along n, compression positive) and <name>_Ft (N: the magnitude
// of its tangential part).
std::string walls_header(const std::vector<Wall>& walls);

}  // namespace crumble
