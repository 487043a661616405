// VTK frames and the .pvd collection; the layout is documented in vtk_frames.hpp.
#include "io/vtk_frames.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkTypeUInt8Array.h>
#include <vtkXMLPolyDataWriter.h>

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string_view>

#include <fcntl.h>
#include <unistd.h>

#include "core/number_text.hpp"

namespace crumble {
namespace {

// bond_intact of the vertex cells: "not a bond" (see the header).
constexpr std::uint8_t kNotABond = 255;

template <class T>
void check_size(const std::vector<T>* a, std::size_t n, const char* name, const char* per) {
  if (a != nullptr && a->size() != n) {
    throw std::invalid_argument("write_frame_vtp: " + std::string(name) + " has " +
                                std::to_string(a->size()) + " entries, expected one per " + per +
                                " (" + std::to_string(n) + ")");
  }
}

vtkNew<vtkDoubleArray> scalar_array(const char* name, const std::vector<double>& values) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), values[i]);
  return a;
}

vtkNew<vtkDoubleArray> vector_array(const char* name, const std::vector<Vec3>& values) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    a->SetTypedTuple(static_cast<vtkIdType>(i), values[i].data());
  }
  return a;
}

vtkNew<vtkTypeInt32Array> index_array(const char* name, const std::vector<Index>& values) {
  vtkNew<vtkTypeInt32Array> a;
  a->SetName(name);
  a->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), values[i]);
  return a;
}

// A cell array over verts (n_verts entries of `pad`) followed by lines (`values`).
template <class VtkArray, class T>
vtkNew<VtkArray> line_array(const char* name, std::size_t n_verts, T pad,
                            const std::vector<T>& values) {
  vtkNew<VtkArray> a;
  a->SetName(name);
  a->SetNumberOfValues(static_cast<vtkIdType>(n_verts + values.size()));
  for (std::size_t k = 0; k < n_verts; ++k) a->SetValue(static_cast<vtkIdType>(k), pad);
  for (std::size_t k = 0; k < values.size(); ++k) {
    a->SetValue(static_cast<vtkIdType>(n_verts + k), values[k]);
  }
  return a;
}

void add_step_and_time(vtkPolyData* pd, std::int64_t step, double time) {
  vtkNew<vtkTypeInt64Array> s;
  s->SetName("step");
  s->InsertNextValue(step);
  vtkNew<vtkDoubleArray> t;
  t->SetName("TimeValue");
  t->InsertNextValue(time);
  pd->GetFieldData()->AddArray(s);
  pd->GetFieldData()->AddArray(t);
}

// Keeps VTK's first error text (instead of letting VTK print it) for the exception.
class FirstMessage : public vtkCommand {
 public:
  static FirstMessage* New() { return new FirstMessage; }
  void Execute(vtkObject*, unsigned long, void* call_data) override {
    if (!text.empty()) return;
    text = call_data != nullptr ? static_cast<const char*>(call_data) : "";
    if (const auto at = text.find("): "); at != std::string::npos) text.erase(0, at + 3);
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  }
  std::string text;
};

// Inline binary, zlib, 64-bit headers (the header's "Encoding"), written to path + ".tmp" and
// renamed, so that `path` is always either absent or complete.
void write_polydata(vtkPolyData* pd, const std::string& path) {
  const std::string tmp = path + ".tmp";
  vtkNew<vtkXMLPolyDataWriter> writer;
  vtkNew<FirstMessage> message;
  writer->AddObserver(vtkCommand::ErrorEvent, message);
  writer->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, message);
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(pd);
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToZLib();
  writer->SetCompressionLevel(1);  // 40% faster than zlib's default 5, files 2.5% larger
  writer->SetHeaderTypeToUInt64();
  if (writer->Write() != 1 || writer->GetErrorCode() != vtkErrorCode::NoError) {
    throw std::runtime_error(path + ": cannot write VTK file (" +
                             vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode()) + ": " +
                             message->text + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(path + ": cannot replace the VTK file: " + ec.message());
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The .pvd layout (see PvdWriter in the header).
constexpr std::int64_t kPvdPage = 4096;  // bytes; Linux copies writes to the page cache per page
constexpr std::string_view kPvdHeader =
    "<?xml version=\"1.0\"?>\n"
    "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    "  <Collection>\n";
constexpr std::string_view kPvdTail = "  </Collection>\n</VTKFile>\n";

std::string dataset_line(double time, const std::string& file) {
  return "    <DataSet timestep=\"" + exact_text(time) + "\" group=\"\" part=\"0\" file=\"" +
         xml_escape(file) + "\"/>\n";
}

// Whether a line of n bytes at byte `at`, and the tail after it, end in the page of `at`.
bool fits_in_page(std::int64_t at, std::size_t n) {
  return at % kPvdPage + std::int64_t(n + kPvdTail.size()) <= kPvdPage;
}

// Bytes of padding before a line of n bytes at `at`: to the next page start when the line and
// the tail would cross into it (0 when they fit, or when they could not fit in any page).
std::int64_t padding_before(std::int64_t at, std::size_t n) {
  if (fits_in_page(at, n) || std::int64_t(n + kPvdTail.size()) > kPvdPage) return 0;
  return kPvdPage - at % kPvdPage;
}

// n >= 0 bytes of whitespace: spaces ending in a newline.
std::string padding(std::int64_t n) {
  if (n == 0) return {};
  return std::string(std::size_t(n - 1), ' ') + "\n";
}

}  // namespace

void write_frame_vtp(const std::string& path, const FrameData& f) {
  if (f.x == nullptr || f.r == nullptr) {
    throw std::invalid_argument("write_frame_vtp: " + path +
                                ": positions x and radii r are required");
  }
  const std::size_t n = f.x->size();
  check_size(f.r, n, "r", "ball");
  check_size(f.v, n, "v", "ball");
  check_size(f.w, n, "w", "ball");
  check_size(f.fragment, n, "fragment", "ball");
  check_size(f.agglomerate, n, "agglomerate", "ball");
  check_size(f.fragment_D, n, "fragment_D", "ball");
  check_size(f.mass, n, "mass", "ball");
  if ((f.bond_i == nullptr) != (f.bond_j == nullptr)) {
    throw std::invalid_argument("write_frame_vtp: bond_i and bond_j must be given together");
  }
  const std::size_t nb = f.bond_i != nullptr ? f.bond_i->size() : 0;
  check_size(f.bond_j, nb, "bond_j", "bond");
  check_size(f.bond_intact, nb, "bond_intact", "bond");
  check_size(f.bond_sigma_ratio, nb, "bond_sigma_ratio", "bond");
  check_size(f.bond_tau_ratio, nb, "bond_tau_ratio", "bond");

  vtkNew<vtkPolyData> pd;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();  // float32 otherwise: positions must round-trip bit for bit
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  for (std::size_t i = 0; i < n; ++i) points->SetPoint(static_cast<vtkIdType>(i), (*f.x)[i].data());
  pd->SetPoints(points);

  // Vertex cell k holds ball k: offsets 0..n, connectivity 0..n-1.
  vtkNew<vtkIdTypeArray> vert_offsets;
  vtkNew<vtkIdTypeArray> vert_ids;
  vert_offsets->SetNumberOfValues(static_cast<vtkIdType>(n + 1));
  vert_ids->SetNumberOfValues(static_cast<vtkIdType>(n));
  for (vtkIdType i = 0; i <= static_cast<vtkIdType>(n); ++i) vert_offsets->SetValue(i, i);
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(n); ++i) vert_ids->SetValue(i, i);
  vtkNew<vtkCellArray> verts;
  verts->SetData(vert_offsets, vert_ids);
  pd->SetVerts(verts);

  vtkNew<vtkCellArray> lines;
  lines->AllocateExact(static_cast<vtkIdType>(nb), static_cast<vtkIdType>(2 * nb));
  for (std::size_t k = 0; k < nb; ++k) {
    const Index i = (*f.bond_i)[k];
    const Index j = (*f.bond_j)[k];
    if (i < 0 || j < 0 || static_cast<std::size_t>(i) >= n || static_cast<std::size_t>(j) >= n ||
        i == j) {
      throw std::invalid_argument("write_frame_vtp: bond " + std::to_string(k) + " joins balls " +
                                  std::to_string(i) + " and " + std::to_string(j) + " of " +
                                  std::to_string(n));
    }
    const vtkIdType ids[2] = {i, j};
    lines->InsertNextCell(2, ids);
  }
  pd->SetLines(lines);

  vtkPointData* pdata = pd->GetPointData();
  pdata->AddArray(scalar_array("radius", *f.r));
  if (f.v != nullptr) pdata->AddArray(vector_array("velocity", *f.v));
  if (f.w != nullptr) pdata->AddArray(vector_array("angular_velocity", *f.w));
  if (f.fragment != nullptr) pdata->AddArray(index_array("fragment", *f.fragment));
  if (f.agglomerate != nullptr) pdata->AddArray(index_array("agglomerate", *f.agglomerate));
  if (f.fragment_D != nullptr) pdata->AddArray(scalar_array("fragment_D", *f.fragment_D));
  if (f.mass != nullptr) pdata->AddArray(scalar_array("mass", *f.mass));

  vtkCellData* cdata = pd->GetCellData();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (f.bond_intact != nullptr) {
    cdata->AddArray(line_array<vtkTypeUInt8Array>("bond_intact", n, kNotABond, *f.bond_intact));
  }
  if (f.bond_sigma_ratio != nullptr) {
    cdata->AddArray(line_array<vtkDoubleArray>("sigma_ratio", n, nan, *f.bond_sigma_ratio));
  }
  if (f.bond_tau_ratio != nullptr) {
    cdata->AddArray(line_array<vtkDoubleArray>("tau_ratio", n, nan, *f.bond_tau_ratio));
  }

  add_step_and_time(pd, f.step, f.time);
  write_polydata(pd, path);
  if (!f.walls.empty()) write_walls_vtp(walls_path_for(path), f.walls, f.step, f.time);
}

namespace {

// A sibling file of a frame: `prefix` + the frame's file name without a leading "frame_".
std::string sibling_path(const std::string& frame_path, const std::string& prefix) {
  const std::filesystem::path p(frame_path);
  std::string name = p.filename().string();
  if (name.starts_with("frame_")) name.erase(0, 6);
  return (p.parent_path() / (prefix + name)).string();
}

}  // namespace

std::string walls_path_for(const std::string& frame_path) {
  return sibling_path(frame_path, "walls_");
}

std::string contacts_path_for(const std::string& frame_path) {
  return sibling_path(frame_path, "contacts_");
}

void write_contacts_vtp(const std::string& path, const ContactFrameData& c) {
  if (c.x == nullptr) throw std::invalid_argument("write_contacts_vtp: " + path + ": x is required");
  const std::size_t n = c.i.size(), balls = c.x->size();
  for (const auto& [size, name] : {std::pair{c.j.size(), "j"}, {c.normal_force.size(), "normal_force"},
                                   {c.shear_force.size(), "shear_force"}, {c.sliding.size(), "sliding"},
                                   {c.same_agglomerate.size(), "same_agglomerate"}}) {
    if (size != n) {
      throw std::invalid_argument("write_contacts_vtp: " + std::string(name) + " has " +
                                  std::to_string(size) + " entries, expected one per contact (" +
                                  std::to_string(n) + ")");
    }
  }
  vtkNew<vtkPolyData> pd;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(2 * n));
  vtkNew<vtkCellArray> lines;
  lines->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(2 * n));
  std::vector<double> point_force(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const Index i = c.i[k], j = c.j[k];
    if (i < 0 || j < 0 || std::size_t(i) >= balls || std::size_t(j) >= balls || i == j) {
      throw std::invalid_argument("write_contacts_vtp: contact " + std::to_string(k) +
                                  " joins balls " + std::to_string(i) + " and " +
                                  std::to_string(j) + " of " + std::to_string(balls));
    }
    points->SetPoint(static_cast<vtkIdType>(2 * k), (*c.x)[std::size_t(i)].data());
    points->SetPoint(static_cast<vtkIdType>(2 * k + 1), (*c.x)[std::size_t(j)].data());
    const vtkIdType ids[2] = {vtkIdType(2 * k), vtkIdType(2 * k + 1)};
    lines->InsertNextCell(2, ids);
    point_force[2 * k] = point_force[2 * k + 1] = c.normal_force[k];
  }
  pd->SetPoints(points);
  pd->SetLines(lines);
  vtkCellData* cdata = pd->GetCellData();
  cdata->AddArray(index_array("ball_i", c.i));
  cdata->AddArray(index_array("ball_j", c.j));
  cdata->AddArray(scalar_array("normal_force", c.normal_force));
  cdata->AddArray(scalar_array("shear_force", c.shear_force));
  cdata->AddArray(line_array<vtkTypeUInt8Array>("sliding", 0, std::uint8_t(0), c.sliding));
  cdata->AddArray(
      line_array<vtkTypeUInt8Array>("same_agglomerate", 0, std::uint8_t(0), c.same_agglomerate));
  pd->GetPointData()->AddArray(scalar_array("normal_force", point_force));
  add_step_and_time(pd, c.step, c.time);
  write_polydata(pd, path);
}

void write_walls_vtp(const std::string& path, const std::vector<std::array<Vec3, 4>>& walls,
                     std::int64_t step, double time) {
  vtkNew<vtkPolyData> pd;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> quads;
  vtkNew<vtkTypeInt32Array> id;
  id->SetName("wall");
  for (std::size_t k = 0; k < walls.size(); ++k) {
    vtkIdType corner[4];
    for (int c = 0; c < 4; ++c) corner[c] = points->InsertNextPoint(walls[k][c].data());
    quads->InsertNextCell(4, corner);
    id->InsertNextValue(static_cast<Index>(k));
  }
  pd->SetPoints(points);
  pd->SetPolys(quads);
  pd->GetCellData()->AddArray(id);
  add_step_and_time(pd, step, time);
  write_polydata(pd, path);
}

std::string frame_file_name(std::int64_t step) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "frame_%06lld.vtp", static_cast<long long>(step));
  return buf;
}

PvdWriter::PvdWriter(std::string pvd_path, std::vector<std::pair<double, std::string>> entries)
    : path_(std::move(pvd_path)), entries_(std::move(entries)) {
  rewrite();
}

PvdWriter::~PvdWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void PvdWriter::add(double time, const std::string& relative_file) {
  if (!std::isfinite(time) || (!entries_.empty() && !(time > entries_.back().first))) {
    throw std::invalid_argument(path_ + ": frame time " + exact_text(time) +
                                " s must be finite and greater than the previous one");
  }
  const std::string line = dataset_line(time, relative_file);
  entries_.emplace_back(time, relative_file);
  try {
    if (fits_in_page(tail_at_, line.size())) {
      const std::string bytes = line + std::string(kPvdTail);
      if (::pwrite(fd_, bytes.data(), bytes.size(), tail_at_) != ::ssize_t(bytes.size())) {
        throw std::runtime_error(path_ + ": cannot append to the .pvd collection: " +
                                 std::strerror(errno));
      }
      tail_at_ += std::int64_t(line.size());
    } else {
      rewrite();
    }
  } catch (...) {
    entries_.pop_back();  // keep the list equal to what the file on disk says
    try {
      rewrite();  // a short in-page write (disk full) may have spoilt the file
    } catch (...) {
    }
    throw;
  }
}

void PvdWriter::rewrite() {
  std::string bytes(kPvdHeader);
  for (const auto& [t, file] : entries_) {
    const std::string line = dataset_line(t, file);
    bytes += padding(padding_before(std::int64_t(bytes.size()), line.size()));
    bytes += line;
  }
  const std::int64_t tail_at = std::int64_t(bytes.size());
  bytes += kPvdTail;
  const std::string tmp = path_ + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (out.fail()) throw std::runtime_error(tmp + ": cannot write the .pvd collection");
  }
  // rename(2) replaces path_ atomically: readers (and a killed run) see the old or the new file.
  std::error_code ec;
  std::filesystem::rename(tmp, path_, ec);
  if (ec) throw std::runtime_error(path_ + ": cannot replace the .pvd collection: " + ec.message());
  // The old descriptor still points at the replaced file: open the new one.
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::runtime_error(path_ + ": cannot open the .pvd collection: " + std::strerror(errno));
  }
  tail_at_ = tail_at;
}

}  // namespace crumble
