// The files of a run: history.csv, breaks.csv, psd.csv, final.csv, summary.json.
// Every row is flushed as it is written, so a run killed part-way leaves complete rows behind.
#pragma once
#include <cstdio>
#include <fstream>
#include <string>

#include "io/checkpoint.hpp"
#include "protocol/stages.hpp"

namespace crumble {

class RunOutput {
 public:
  // Creates `dir` (and parents) and opens the CSV files with their headers. Throws
  // std::runtime_error naming the path if it cannot.
  explicit RunOutput(const std::string& dir);
  // Continues the files of a run from a checkpoint: each CSV file is cut back to the bytes it
  // had when the checkpoint was written (rows written after it are written again) and appended.
  // Throws std::runtime_error naming the file if one is missing or shorter than the cursor.
  RunOutput(const std::string& dir, const OutputCursor& resume);
  ~RunOutput();
  RunOutput(const RunOutput&) = delete;
  RunOutput& operator=(const RunOutput&) = delete;

  void history_row(const Row& row);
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
  std::ofstream psd_;
  std::size_t breaks_written_ = 0;  // how many of the run's breaks breaks.csv holds
  void check(std::FILE* f, const char* what) const;
  void check_psd();
};

// The columns of history.csv, in order (the ledger's terms, MODEL section 7, then the paper's E_d by subtraction).
extern const char* const kHistoryHeader;

}  // namespace crumble
