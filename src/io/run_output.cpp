#include "io/run_output.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "breakage/psd.hpp"

namespace crumble {

const char* const kHistoryHeader =
    "step,time,stage,axial_strain,volumetric_strain,sigma_1,sigma_3,q,p,stress_ratio,"
    "bonds_intact,bond_broken_ratio,breakage_index,breakage_index_hardin,fragments,E_boundary,"
    "E_body,dE_strain,dE_bond,E_friction,dE_kinetic,E_damping,E_bond_released,E_contact_released,"
    "energy_residual,E_d_paper,E_viscous";

// The header before E_viscous (and before the stored terms' changes were named dE_): the rows of a prepared state written by an earlier crumble.
const char* const kHistoryHeaderBeforeViscous =
    "step,time,stage,axial_strain,volumetric_strain,sigma_1,sigma_3,q,p,stress_ratio,"
    "bonds_intact,bond_broken_ratio,breakage_index,breakage_index_hardin,fragments,E_boundary,"
    "E_body,E_strain,E_bond,E_friction,E_kinetic,E_damping,E_bond_released,E_contact_released,"
    "energy_residual,E_d_paper";

std::string history_in_this_layout(const std::string& text) {
  const std::string old_header = std::string(kHistoryHeaderBeforeViscous) + "\n";
  if (text.rfind(old_header, 0) != 0) return text;
  // The same numbers under this layout's names (the stored terms were changes then too), and
  // each row gains E_viscous: 0 where the energy columns hold values (no dashpots existed),
  // empty where they are empty ([output] energy = false, a row ending in ",,").
  std::string out = std::string(kHistoryHeader) + "\n";
  std::size_t at = old_header.size();
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    const std::string row = text.substr(at, end - at);
    out += row + (row.size() >= 2 && row.compare(row.size() - 2, 2, ",,") == 0 ? "," : ",0") + "\n";
    at = end + 1;
  }
  return out;
}

namespace {

std::FILE* open_file(const std::string& path, const char* mode) {
  std::FILE* f = std::fopen(path.c_str(), mode);
  if (!f) throw std::runtime_error("cannot open " + path + " for writing: " + std::strerror(errno));
  return f;
}

}  // namespace

std::string walls_header(const std::vector<Wall>& walls) {
  std::string h = "step,time";
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const std::string name = walls[k].name.empty() ? "wall" + std::to_string(k) : walls[k].name;
    h += "," + name + "_d," + name + "_Fn," + name + "_Ft";
  }
  return h;
}

RunOutput::RunOutput(const std::string& dir, const std::vector<Wall>& walls) : dir_(dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output folder " + dir + ": " + ec.message());
  history_ = open_file(dir + "/history.csv", "w");
  walls_ = open_file(dir + "/walls.csv", "w");
  std::fprintf(walls_, "%s\n", walls_header(walls).c_str());
  check(walls_, "walls.csv");
  breaks_ = open_file(dir + "/breaks.csv", "w");
  psd_.open(dir + "/psd.csv");
  if (!psd_) throw std::runtime_error("cannot open " + dir + "/psd.csv for writing");
  std::fprintf(history_, "%s\n", kHistoryHeader);
  std::fprintf(breaks_, "step,time,bond,i,j,mode,x,y,z,energy\n");
  write_psd_header(psd_);
  check(history_, "history.csv");
  check(breaks_, "breaks.csv");
  check_psd();
}

namespace {

// Cuts `path` back to `bytes` and opens it for appending.
std::FILE* reopen_at(const std::string& path, std::int64_t bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || std::int64_t(size) < bytes)
    throw std::runtime_error("cannot resume: " + path + (ec ? " is missing" : " is shorter than at the checkpoint") +
                             "; resume in the folder the run wrote");
  std::filesystem::resize_file(path, std::uintmax_t(bytes), ec);
  if (ec) throw std::runtime_error("cannot resume: cannot cut " + path + " back: " + ec.message());
  return open_file(path, "a");
}

std::int64_t position(std::FILE* f) { return std::int64_t(std::ftell(f)); }

// Line ends in the first `limit` bytes of `path`.
std::int64_t lines_in(const std::string& path, std::int64_t limit) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return 0;
  std::int64_t lines = 0;
  for (std::int64_t b = 0; b < limit; ++b) {
    const int c = std::fgetc(f);
    if (c == EOF) break;
    lines += c == '\n';
  }
  std::fclose(f);
  return lines;
}

// Bytes of `path` up to and including its first `lines` line ends (the whole file if shorter).
std::int64_t bytes_of_lines(const std::string& path, std::int64_t lines) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return 0;
  std::int64_t bytes = 0;
  for (int c; lines > 0 && (c = std::fgetc(f)) != EOF;) {
    ++bytes;
    if (c == '\n') --lines;
  }
  std::fclose(f);
  return bytes;
}

}  // namespace

RunOutput::RunOutput(const std::string& dir, const OutputCursor& c) : dir_(dir) {
  const std::string history = dir + "/history.csv";
  if (std::ifstream in(history); in) {
    std::string header;
    std::getline(in, header);
    if (header != kHistoryHeader)
      throw std::runtime_error("cannot resume: " + history + " has the columns of another crumble (its header is not "
                               "this build's, which ends in E_viscous); resume with the build that started the run, "
                               "or start it again");
  }
  history_ = reopen_at(history, c.history_bytes);
  const std::string walls = dir + "/walls.csv";
  if (std::filesystem::exists(walls))  // its header and one row per history row kept
    walls_ = reopen_at(walls, bytes_of_lines(walls, lines_in(dir + "/history.csv", c.history_bytes)));
  breaks_ = reopen_at(dir + "/breaks.csv", c.breaks_bytes);
  std::fclose(reopen_at(dir + "/psd.csv", c.psd_bytes));
  psd_.open(dir + "/psd.csv", std::ios::app);
  if (!psd_) throw std::runtime_error("cannot open " + dir + "/psd.csv for appending");
  breaks_written_ = std::size_t(c.breaks_written);
}

OutputCursor RunOutput::cursor() {
  check(history_, "history.csv");
  check(breaks_, "breaks.csv");
  check_psd();
  OutputCursor c;
  c.history_bytes = position(history_);
  c.breaks_bytes = position(breaks_);
  c.psd_bytes = std::int64_t(psd_.tellp());
  c.breaks_written = std::int64_t(breaks_written_);
  return c;
}

RunOutput::~RunOutput() {
  for (std::FILE* f : {history_, breaks_, walls_})
    if (f) std::fclose(f);
}

void RunOutput::check(std::FILE* f, const char* what) const {
  if (std::fflush(f) != 0 || std::ferror(f))
    throw std::runtime_error("cannot write " + dir_ + "/" + what + ": " + std::strerror(errno) +
                             " (disk full or folder not writable?)");
}

void RunOutput::check_psd() {
  psd_.flush();
  if (!psd_) throw std::runtime_error("cannot write " + dir_ + "/psd.csv (disk full or folder not writable?)");
}

namespace {
// A breakage index as a CSV field: %.17g, or empty where it does not apply (NaN).
void index_field(std::FILE* f, double x) {
  if (std::isnan(x)) std::fputc(',', f);
  else std::fprintf(f, "%.17g,", x);
}
}  // namespace

void RunOutput::walls_row(const Scene& s, const Row& r) {
  if (!walls_) return;
  std::fprintf(walls_, "%lld,%.17g", (long long)r.step, r.time);
  for (const Wall& W : s.walls) {
    // The row reports step n, after advance moved the walls on: back by one step (box_stress).
    const double d = W.normal.dot(W.point - s.dt * W.velocity_prev);
    const double Fn = W.force.dot(W.normal);
    std::fprintf(walls_, ",%.17g,%.17g,%.17g", d, Fn, (W.force - Fn * W.normal).norm());
  }
  std::fputc('\n', walls_);
  check(walls_, "walls.csv");
}

void RunOutput::history_row(const Row& r) {
  const EnergyLedger& E = r.E;
  std::fprintf(history_, "%lld,%.17g,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%lld,",
               (long long)r.step, r.time, r.stage.c_str(), r.axial_strain, r.volumetric_strain,
               r.sigma_1, r.sigma_3, r.q, r.p, r.stress_ratio, (long long)r.bonds_intact);
  index_field(history_, r.bond_broken_ratio);
  index_field(history_, r.breakage_index);
  index_field(history_, r.breakage_index_hardin);
  std::fprintf(history_, "%lld,", (long long)r.fragments);
  if (E.on)
    std::fprintf(history_, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                 E.boundary, E.body, E.strain - E.strain0, E.bond - E.bond0, E.friction,
                 E.kinetic - E.kinetic0, E.damping, E.bond_released, E.contact_released,
                 E.residual(), E.paper_damping(), E.viscous);
  else  // [output] energy = false: the twelve energy columns are there, empty
    std::fprintf(history_, ",,,,,,,,,,,\n");
  check(history_, "history.csv");
}

void RunOutput::new_breaks(const Simulation& sim) {
  for (; breaks_written_ < sim.breaks.size(); ++breaks_written_) {
    const BreakRecord& b = sim.breaks[breaks_written_];
    std::fprintf(breaks_, "%lld,%.17g,%d,%d,%d,%s,%.17g,%.17g,%.17g,%.17g\n", (long long)b.step,
                 b.time, b.bond, b.i, b.j, b.mode == BreakMode::tensile ? "tensile" : "shear",
                 b.position.x(), b.position.y(), b.position.z(), b.energy);
  }
  check(breaks_, "breaks.csv");
}

void RunOutput::psd_snapshot(double strain, const Fragments& f) {
  write_psd_rows(psd_, strain, mass_psd(f.list));
  check_psd();
}

void RunOutput::final_state(const Scene& s, const Fragments& f) const {
  const std::string path = dir_ + "/final.csv";
  std::FILE* out = open_file(path, "w");
  std::fprintf(out, "id,x,y,z,r,vx,vy,vz,wx,wy,wz,fragment\n");
  for (std::size_t a = 0; a < s.size(); ++a)
    std::fprintf(out, "%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", a,
                 s.x[a].x(), s.x[a].y(), s.x[a].z(), s.r[a], s.v[a].x(), s.v[a].y(), s.v[a].z(),
                 s.w[a].x(), s.w[a].y(), s.w[a].z(), f.label[a]);
  const bool ok = std::fflush(out) == 0 && !std::ferror(out);
  std::fclose(out);
  if (!ok) throw std::runtime_error("cannot write " + path);
}

void RunOutput::summary(const std::string& json) const {
  // Written to a temporary file and renamed, so summary.json is either absent or complete.
  const std::string path = dir_ + "/summary.json", tmp = path + ".tmp";
  std::FILE* out = open_file(tmp, "w");
  std::fputs(json.c_str(), out);
  const bool ok = std::fflush(out) == 0 && !std::ferror(out);
  std::fclose(out);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot write " + path);
}

}  // namespace crumble
