// Reading a .vtp frame into plain arrays; the accepted layout is in vtk_read.hpp.
#include "io/vtk_read.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace crumble {
namespace {

// Collects VTK's error and warning messages (which VTK would otherwise only print) so that a
// malformed file becomes an exception instead of a partial frame.
class MessageCollector : public vtkCommand {
 public:
  static MessageCollector* New() { return new MessageCollector; }
  // VTK's text is "ERROR: In FILE, line N\nvtkClass (0x...): message\n\n": keep the message.
  void Execute(vtkObject*, unsigned long, void* call_data) override {
    std::string text = call_data != nullptr ? static_cast<const char*>(call_data) : "(no text)";
    if (const auto at = text.find("): "); at != std::string::npos) text.erase(0, at + 3);
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    messages.push_back(text);
  }
  std::vector<std::string> messages;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

// A point array with one value per ball, or null if absent; throws if present but malformed.
vtkDataArray* ball_array(const std::string& path, vtkPolyData* pd, const char* name) {
  vtkDataArray* a = pd->GetPointData()->GetArray(name);
  if (a == nullptr) return nullptr;
  if (a->GetNumberOfComponents() != 1 || a->GetNumberOfTuples() != pd->GetNumberOfPoints()) {
    fail(path,
         std::string("point array \"") + name + "\" must have 1 component and one value per point");
  }
  return a;
}

std::vector<Index> index_values(const std::string& path, vtkDataArray* a, const char* name) {
  std::vector<Index> out(static_cast<std::size_t>(a->GetNumberOfTuples()));
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i) {
    const double v = a->GetComponent(i, 0);
    if (!(v == std::floor(v)) || v < std::numeric_limits<Index>::min() ||
        v > std::numeric_limits<Index>::max()) {
      fail(path, std::string("\"") + name + "\" of point " + std::to_string(i) +
                     " is not a 32-bit integer");
    }
    out[static_cast<std::size_t>(i)] = static_cast<Index>(v);
  }
  return out;
}

// A complete VTK XML file ends with its root's closing tag; VTK itself does not notice a file cut
// short inside its last data block (an interrupted write), so check the tail.
bool ends_with_closing_tag(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 64);
  std::string end(static_cast<std::size_t>(tail), '\0');
  in.seekg(size - tail);
  in.read(end.data(), tail);
  while (!end.empty() && std::isspace(static_cast<unsigned char>(end.back()))) end.pop_back();
  return in && end.ends_with("</VTKFile>");
}

}  // namespace

FrameRead read_frame_vtp(const std::string& path, std::optional<double> density) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "no such file");

  vtkNew<vtkXMLPolyDataReader> reader;
  vtkNew<MessageCollector> messages;
  reader->AddObserver(vtkCommand::ErrorEvent, messages);
  reader->AddObserver(vtkCommand::WarningEvent, messages);
  reader->SetParserErrorObserver(messages);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, messages);
  if (reader->CanReadFile(path.c_str()) == 0) fail(path, "not a VTK XML PolyData (.vtp) file");
  if (!ends_with_closing_tag(path)) {
    fail(path, "truncated (no closing </VTKFile>; an interrupted write?)");
  }
  reader->SetFileName(path.c_str());
  reader->Update();
  if (!messages->messages.empty()) fail(path, "VTK cannot read it: " + messages->messages.front());
  vtkPolyData* pd = reader->GetOutput();
  if (pd == nullptr || pd->GetPoints() == nullptr || pd->GetNumberOfPoints() == 0) {
    fail(path, "no points (ball centres)");
  }

  FrameRead f;
  const vtkIdType n = pd->GetNumberOfPoints();
  f.x.resize(static_cast<std::size_t>(n));
  for (vtkIdType i = 0; i < n; ++i) {
    pd->GetPoint(i, f.x[static_cast<std::size_t>(i)].data());
    if (!f.x[static_cast<std::size_t>(i)].allFinite()) {
      fail(path, "point " + std::to_string(i) + " is not finite");
    }
  }

  vtkDataArray* radius = ball_array(path, pd, "radius");
  if (radius == nullptr) fail(path, "no point array \"radius\" (ball radii, m)");
  f.r.resize(static_cast<std::size_t>(n));
  for (vtkIdType i = 0; i < n; ++i) {
    const double r = radius->GetComponent(i, 0);
    if (!(r > 0.0) || !std::isfinite(r)) {
      fail(path, "radius of point " + std::to_string(i) + " is not positive");
    }
    f.r[static_cast<std::size_t>(i)] = r;
  }

  if (vtkDataArray* mass = ball_array(path, pd, "mass")) {
    f.mass.resize(static_cast<std::size_t>(n));
    for (vtkIdType i = 0; i < n; ++i) {
      const double m = mass->GetComponent(i, 0);
      if (!(m > 0.0) || !std::isfinite(m)) {
        fail(path, "mass of point " + std::to_string(i) + " is not positive");
      }
      f.mass[static_cast<std::size_t>(i)] = m;
    }
  } else if (density) {
    if (!(*density > 0.0) || !std::isfinite(*density)) fail(path, "the density must be positive");
    f.mass.resize(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < f.r.size(); ++i) {
      f.mass[i] = *density * (4.0 / 3.0) * std::numbers::pi * f.r[i] * f.r[i] * f.r[i];  // kg
    }
  }
  if (vtkDataArray* a = ball_array(path, pd, "fragment")) {
    f.fragment = index_values(path, a, "fragment");
  }
  if (vtkDataArray* a = ball_array(path, pd, "agglomerate")) {
    f.agglomerate = index_values(path, a, "agglomerate");
  }

  // Cell data of a PolyData runs over verts, then lines, polys, strips: line k is cell n_verts + k.
  const vtkIdType n_verts = pd->GetNumberOfVerts();
  vtkDataArray* intact = pd->GetCellData()->GetArray("bond_intact");
  if (intact != nullptr && (intact->GetNumberOfComponents() != 1 ||
                            intact->GetNumberOfTuples() != pd->GetNumberOfCells())) {
    fail(path, "cell array \"bond_intact\" must have 1 component and one value per cell");
  }
  vtkCellArray* lines = pd->GetLines();
  const vtkIdType n_lines = lines != nullptr ? lines->GetNumberOfCells() : 0;
  f.bond_i.reserve(static_cast<std::size_t>(n_lines));
  f.bond_j.reserve(static_cast<std::size_t>(n_lines));
  f.intact.reserve(static_cast<std::size_t>(n_lines));
  for (vtkIdType k = 0; k < n_lines; ++k) {
    vtkIdType count = 0;
    const vtkIdType* ids = nullptr;
    lines->GetCellAtId(k, count, ids);
    if (count != 2) {
      fail(path,
           "line " + std::to_string(k) + " has " + std::to_string(count) + " points, a bond has 2");
    }
    if (ids[0] < 0 || ids[0] >= n || ids[1] < 0 || ids[1] >= n || ids[0] == ids[1]) {
      fail(path, "line " + std::to_string(k) + " does not join two different points");
    }
    f.bond_i.push_back(static_cast<Index>(std::min(ids[0], ids[1])));
    f.bond_j.push_back(static_cast<Index>(std::max(ids[0], ids[1])));
    f.intact.push_back(intact == nullptr || intact->GetComponent(n_verts + k, 0) != 0.0 ? 1 : 0);
  }

  vtkFieldData* fd = pd->GetFieldData();
  vtkDataArray* step = fd != nullptr ? fd->GetArray("step") : nullptr;
  vtkDataArray* time = fd != nullptr ? fd->GetArray("TimeValue") : nullptr;
  f.step = step != nullptr && step->GetNumberOfTuples() > 0
               ? static_cast<std::int64_t>(step->GetComponent(0, 0))
               : -1;
  f.time = time != nullptr && time->GetNumberOfTuples() > 0
               ? time->GetComponent(0, 0)
               : std::numeric_limits<double>::quiet_NaN();
  return f;
}

std::vector<std::pair<double, std::string>> read_pvd(const std::string& path) {
  vtkNew<vtkXMLDataParser> parser;
  vtkNew<MessageCollector> messages;
  parser->AddObserver(vtkCommand::ErrorEvent, messages);
  parser->SetFileName(path.c_str());
  if (!std::filesystem::is_regular_file(path)) fail(path, "no such file");
  if (parser->Parse() != 1) {
    fail(path, "not well-formed XML" +
                   (messages->messages.empty() ? std::string() : " (" + messages->messages[0] + ")"));
  }
  vtkXMLDataElement* root = parser->GetRootElement();
  const char* type = root != nullptr ? root->GetAttribute("type") : nullptr;
  vtkXMLDataElement* collection =
      root != nullptr ? root->FindNestedElementWithName("Collection") : nullptr;
  if (type == nullptr || std::string(type) != "Collection" || collection == nullptr) {
    fail(path, "not a VTK Collection (.pvd) file");
  }
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::vector<std::pair<double, std::string>> out;
  for (int k = 0; k < collection->GetNumberOfNestedElements(); ++k) {
    vtkXMLDataElement* e = collection->GetNestedElement(k);
    const char* t = e->GetAttribute("timestep");
    const char* file = e->GetAttribute("file");
    if (std::string(e->GetName()) != "DataSet" || t == nullptr || file == nullptr) {
      fail(path, "entry " + std::to_string(k) + " is not a DataSet with a timestep and a file");
    }
    out.emplace_back(std::strtod(t, nullptr), (folder / file).string());
  }
  return out;
}

}  // namespace crumble
