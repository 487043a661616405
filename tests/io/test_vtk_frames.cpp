// VTK frames: what crumble writes is what VTK reads (bit for bit), read_frame_vtp returns it,
// the .pvd stays valid after every add and when its writer is killed, and the renderer draws
// distinct fragments where the printed camera says they are (RenderFrame.*, ctest render_frame).
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "io/vtk_frames.hpp"
#include "io/vtk_read.hpp"

namespace crumble {
namespace {

namespace fs = std::filesystem;

std::uint64_t bits(double d) { return std::bit_cast<std::uint64_t>(d); }

// A fresh directory per test, under the build tree.
fs::path test_dir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::path(CRUMBLE_BINARY_DIR) / "test_out" / "vtk_frames" /
                     (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Balls, bonds and per-ball data of a small synthetic state; frame() points into it.
struct State {
  std::vector<Vec3> x, v, w;
  std::vector<double> r, D, mass, sigma, tau;
  std::vector<Index> fragment, agglomerate, bi, bj;
  std::vector<std::uint8_t> intact;
  FrameData frame(std::int64_t step, double time) const {
    return FrameData{step, time, &x,  &v,      &w,     &r,   &fragment, &agglomerate,
                     &D,   &bi,  &bj, &intact, &sigma, &tau, {},        &mass};
  }
};

// Five balls: {0,1,2} bonded in a triangle, 2-3 broken, 3-4 intact: fragments {0,1,2}, {3,4}.
// Coordinates chosen not to be representable in float32.
State five_balls() {
  State s;
  s.x = {{0.1, 1.0 / 3.0, -2.5e-3},
         {0.1 + 2e-3, 1.0 / 3.0, std::nextafter(-2.5e-3, 0.0)},
         {0.101, 1.0 / 3.0 + 1.7e-3, -2.5e-3},
         {0.103, 0.337, 1e-300},
         {0.105, 0.337, -0.0}};
  for (int i = 0; i < 5; ++i) {
    s.v.push_back(Vec3(0.01 * i, -1.0 / 7.0, 3e-9 * i));
    s.w.push_back(Vec3(-2.0 * i, 1.0 / 9.0, 5.5));
    s.r.push_back(1e-3 * (1.0 + i / 7.0));
    s.mass.push_back(1e-5 / (i + 3.0));  // kg
  }
  s.fragment = {0, 0, 0, 3, 3};
  s.agglomerate = {0, 0, 0, 0, 0};
  s.D = {4.1e-3, 4.1e-3, 4.1e-3, 3.9e-3, 3.9e-3};
  s.bi = {0, 1, 0, 2, 3};
  s.bj = {1, 2, 2, 3, 4};
  s.intact = {1, 1, 1, 0, 1};
  s.sigma = {0.1, 0.25, 1.0 / 3.0, 1.0, 0.0};
  s.tau = {0.2, 0.05, 0.125, 0.7, 0.0};
  return s;
}

vtkSmartPointer<vtkPolyData> vtk_read(const fs::path& p) {
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(p.c_str());
  reader->Update();
  return reader->GetOutput();
}

template <class F>
void expect_error(F&& f, const std::vector<std::string>& words) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one saying " << words.back();
  } catch (const std::exception& e) {
    for (const auto& word : words)
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
  }
}

TEST(WriteFrame, VtkReaderSeesTheSameBallsAndBonds) {
  const fs::path p = test_dir() / "frame.vtp";
  const State s = five_balls();
  write_frame_vtp(p, s.frame(123456789012, 0.0123456789));
  EXPECT_FALSE(fs::exists(p.string() + ".tmp"));  // written under a temporary name, renamed
  auto pd = vtk_read(p);
  ASSERT_EQ(pd->GetNumberOfPoints(), 5);
  ASSERT_EQ(pd->GetNumberOfVerts(), 5);
  ASSERT_EQ(pd->GetNumberOfLines(), 5);
  EXPECT_EQ(pd->GetPoints()->GetDataType(), VTK_DOUBLE);
  for (vtkIdType i = 0; i < 5; ++i) {
    double p3[3];
    pd->GetPoint(i, p3);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(bits(p3[a]), bits(s.x[i][a])) << i << " " << a;
    auto* pdata = pd->GetPointData();
    EXPECT_EQ(bits(pdata->GetArray("radius")->GetTuple1(i)), bits(s.r[i]));
    EXPECT_EQ(bits(pdata->GetArray("fragment_D")->GetTuple1(i)), bits(s.D[i]));
    EXPECT_EQ(bits(pdata->GetArray("mass")->GetTuple1(i)), bits(s.mass[i]));
    EXPECT_EQ(pdata->GetArray("fragment")->GetTuple1(i), s.fragment[i]);
    EXPECT_EQ(pdata->GetArray("agglomerate")->GetTuple1(i), s.agglomerate[i]);
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(bits(pdata->GetArray("velocity")->GetComponent(i, a)), bits(s.v[i][a]));
      EXPECT_EQ(bits(pdata->GetArray("angular_velocity")->GetComponent(i, a)), bits(s.w[i][a]));
    }
    // Vertex cells come first in the cell arrays and are marked "not a bond".
    EXPECT_EQ(pd->GetCellData()->GetArray("bond_intact")->GetTuple1(i), 255);
    EXPECT_TRUE(std::isnan(pd->GetCellData()->GetArray("sigma_ratio")->GetTuple1(i)));
  }
  vtkCellArray* lines = pd->GetLines();
  for (vtkIdType k = 0; k < 5; ++k) {
    vtkIdType n = 0;
    const vtkIdType* ids = nullptr;
    lines->GetCellAtId(k, n, ids);
    ASSERT_EQ(n, 2);
    EXPECT_EQ(ids[0], s.bi[k]);
    EXPECT_EQ(ids[1], s.bj[k]);
    EXPECT_EQ(pd->GetCellData()->GetArray("bond_intact")->GetTuple1(5 + k), s.intact[k]);
    EXPECT_EQ(bits(pd->GetCellData()->GetArray("sigma_ratio")->GetTuple1(5 + k)), bits(s.sigma[k]));
    EXPECT_EQ(bits(pd->GetCellData()->GetArray("tau_ratio")->GetTuple1(5 + k)), bits(s.tau[k]));
  }
  EXPECT_EQ(pd->GetFieldData()->GetArray("step")->GetDataType(), VTK_LONG_LONG);
  EXPECT_EQ(pd->GetFieldData()->GetArray("step")->GetTuple1(0), 123456789012.0);
  EXPECT_EQ(bits(pd->GetFieldData()->GetArray("TimeValue")->GetTuple1(0)), bits(0.0123456789));
  // Encoding: inline binary, zlib; no appended raw data (which some ParaView builds cannot read).
  std::ifstream in(p);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_NE(text.find("format=\"binary\""), std::string::npos);
  EXPECT_EQ(text.find("<AppendedData"), std::string::npos);
  EXPECT_NE(text.find("header_type=\"UInt64\""), std::string::npos);
}

TEST(ReadFrame, ReturnsWhatWasWritten) {
  const fs::path p = test_dir() / "frame.vtp";
  const State s = five_balls();
  write_frame_vtp(p, s.frame(42, 0.5));
  const FrameRead f = read_frame_vtp(p);
  ASSERT_EQ(f.x.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    for (int a = 0; a < 3; ++a) EXPECT_EQ(bits(f.x[i][a]), bits(s.x[i][a]));
    EXPECT_EQ(bits(f.r[i]), bits(s.r[i]));
    EXPECT_EQ(bits(f.mass[i]), bits(s.mass[i]));
  }
  EXPECT_EQ(f.fragment, s.fragment);
  EXPECT_EQ(f.agglomerate, s.agglomerate);
  EXPECT_EQ(f.bond_i, s.bi);
  EXPECT_EQ(f.bond_j, s.bj);
  EXPECT_EQ(f.intact, s.intact);
  EXPECT_EQ(f.step, 42);
  EXPECT_EQ(f.time, 0.5);
}

// Any finite doubles (subnormals, -0, huge) and any bond list survive write + read exactly.
RC_GTEST_PROP(ReadFrame, RoundTripIsBitExact, ()) {
  static const fs::path dir = fs::path(CRUMBLE_BINARY_DIR) / "test_out" / "vtk_frames" / "rc";
  fs::create_directories(dir);
  const int n = *rc::gen::inRange(1, 40);
  State s;
  for (int i = 0; i < n; ++i) {
    Vec3 x;
    for (int a = 0; a < 3; ++a) {
      const auto word = *rc::gen::arbitrary<std::uint64_t>();
      x[a] = std::bit_cast<double>(word & ~(1ULL << 62));  // top exponent bit clear: finite
    }
    s.x.push_back(x);
    const auto word = *rc::gen::arbitrary<std::uint64_t>();
    s.r.push_back(1e-6 + 1e-2 * (double(word >> 11) * 0x1.0p-53));  // m, positive
  }
  const int nb = n >= 2 ? *rc::gen::inRange(0, 3 * n) : 0;
  for (int k = 0; k < nb; ++k) {
    const int a = *rc::gen::inRange(0, n);
    const int b = (a + 1 + *rc::gen::inRange(0, n - 1)) % n;  // b != a
    s.bi.push_back(std::min(a, b));
    s.bj.push_back(std::max(a, b));
    s.intact.push_back(*rc::gen::arbitrary<bool>() ? 1 : 0);
  }
  const std::int64_t step = *rc::gen::inRange<std::int64_t>(0, 1LL << 50);
  const double time = double(step) * 1e-7;
  FrameData fd;
  fd.step = step;
  fd.time = time;
  fd.x = &s.x;
  fd.r = &s.r;
  fd.bond_i = &s.bi;
  fd.bond_j = &s.bj;
  fd.bond_intact = &s.intact;
  write_frame_vtp(dir / "frame.vtp", fd);
  const FrameRead f = read_frame_vtp(dir / "frame.vtp");
  RC_ASSERT(f.x.size() == s.x.size());
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) RC_ASSERT(bits(f.x[i][a]) == bits(s.x[i][a]));
    RC_ASSERT(bits(f.r[i]) == bits(s.r[i]));
  }
  RC_ASSERT(f.bond_i == s.bi);
  RC_ASSERT(f.bond_j == s.bj);
  RC_ASSERT(f.intact == s.intact);
  RC_ASSERT(f.step == step);
  RC_ASSERT(bits(f.time) == bits(time));
  RC_ASSERT(f.mass.empty());
}

// Another code's layout: float32 points and radii, lines without "bond_intact", no verts, no
// field data; masses from a density.
TEST(ReadFrame, AcceptsAnotherCodesLayout) {
  const fs::path p = test_dir() / "other.vtp";
  vtkNew<vtkPolyData> pd;
  vtkNew<vtkPoints> pts;  // float32 by default
  vtkNew<vtkFloatArray> radius;
  radius->SetName("radius");
  for (int i = 0; i < 3; ++i) {
    pts->InsertNextPoint(0.1 * i, 0.2, 0.3);
    radius->InsertNextValue(0.01f * (i + 1));
  }
  pd->SetPoints(pts);
  pd->GetPointData()->AddArray(radius);
  vtkNew<vtkCellArray> lines;
  const vtkIdType a[2] = {2, 0}, b[2] = {1, 2};
  lines->InsertNextCell(2, a);
  lines->InsertNextCell(2, b);
  pd->SetLines(lines);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(p.c_str());
  writer->SetInputData(pd);
  ASSERT_EQ(writer->Write(), 1);

  const double rho = 2600.0;  // kg/m^3
  const FrameRead f = read_frame_vtp(p, rho);
  ASSERT_EQ(f.x.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(f.x[i][0], double(float(0.1 * i)));
    EXPECT_EQ(f.r[i], double(0.01f * (i + 1)));
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * std::pow(f.r[i], 3);
    EXPECT_NEAR(f.mass[i], m, 1e-14 * m);  // same formula, operations in another order
  }
  EXPECT_EQ(f.bond_i, (std::vector<Index>{0, 1}));  // stored as i < j
  EXPECT_EQ(f.bond_j, (std::vector<Index>{2, 2}));
  EXPECT_EQ(f.intact, (std::vector<std::uint8_t>{1, 1}));
  EXPECT_EQ(f.step, -1);
  EXPECT_TRUE(std::isnan(f.time));
  EXPECT_TRUE(f.fragment.empty());
  EXPECT_TRUE(read_frame_vtp(p).mass.empty());

  // A polyline is not a bond.
  const vtkIdType three[3] = {0, 1, 2};
  lines->InsertNextCell(3, three);
  pd->SetLines(lines);
  ASSERT_EQ(writer->Write(), 1);
  expect_error([&] { read_frame_vtp(p); }, {p.string(), "line 2 has 3 points"});
}

TEST(ReadFrame, ErrorsNameTheFileAndWhatIsMissing) {
  const fs::path d = test_dir();
  expect_error([&] { read_frame_vtp(d / "absent.vtp"); }, {"absent.vtp", "no such file"});
  std::ofstream(d / "garbage.vtp") << "not xml at all\n";
  expect_error([&] { read_frame_vtp(d / "garbage.vtp"); },
               {"garbage.vtp", "not a VTK XML PolyData"});

  State s = five_balls();
  write_frame_vtp(d / "good.vtp", s.frame(1, 1.0));
  std::ifstream in(d / "good.vtp", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  // Cut inside the last data block (VTK alone reads that without complaint) and mid-file.
  std::ofstream(d / "tail.vtp", std::ios::binary) << bytes.substr(0, bytes.size() - 40);
  expect_error([&] { read_frame_vtp(d / "tail.vtp"); }, {"tail.vtp", "truncated"});
  std::ofstream(d / "half.vtp", std::ios::binary)
      << bytes.substr(0, bytes.size() / 2) << "</VTKFile>";
  expect_error([&] { read_frame_vtp(d / "half.vtp"); }, {"half.vtp", "VTK cannot read it"});

  vtkNew<vtkPolyData> pd;  // points but no radius
  vtkNew<vtkPoints> pts;
  pts->InsertNextPoint(0, 0, 0);
  pd->SetPoints(pts);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName((d / "noradius.vtp").c_str());
  writer->SetInputData(pd);
  ASSERT_EQ(writer->Write(), 1);
  expect_error([&] { read_frame_vtp(d / "noradius.vtp"); }, {"noradius.vtp", "\"radius\""});

  s.r[3] = 0.0;
  write_frame_vtp(d / "zero.vtp", s.frame(1, 1.0));
  expect_error([&] { read_frame_vtp(d / "zero.vtp"); }, {"zero.vtp", "radius of point 3"});
}

TEST(WriteFrame, RejectsInconsistentInput) {
  const fs::path d = test_dir();
  State s = five_balls();
  s.r.pop_back();
  expect_error([&] { write_frame_vtp(d / "a.vtp", s.frame(0, 0)); }, {"r has 4 entries", "(5)"});
  s = five_balls();
  s.bj[1] = 5;
  expect_error([&] { write_frame_vtp(d / "a.vtp", s.frame(0, 0)); },
               {"bond 1 joins balls 1 and 5"});
  s = five_balls();
  s.intact.push_back(1);
  expect_error([&] { write_frame_vtp(d / "a.vtp", s.frame(0, 0)); }, {"bond_intact has 6"});
  s = five_balls();
  expect_error([&] { write_frame_vtp(d / "no" / "dir.vtp", s.frame(0, 0)); },
               {"dir.vtp", "cannot write"});
}

TEST(WriteFrame, WallsGoToTheirOwnFileInTheGivenCornerOrder) {
  EXPECT_EQ(frame_file_name(120), "frame_000120.vtp");
  EXPECT_EQ(frame_file_name(12345678), "frame_12345678.vtp");
  EXPECT_EQ(walls_path_for("out/frames/frame_000120.vtp"), "out/frames/walls_000120.vtp");
  EXPECT_EQ(walls_path_for("snap.vtp"), "walls_snap.vtp");

  const fs::path p = test_dir() / frame_file_name(7);
  State s = five_balls();
  FrameData fd = s.frame(7, 0.25);
  // Floor z = 0 and ceiling z = 1 of a unit box, counter-clockwise seen from inside.
  fd.walls = {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)},
              {Vec3(0, 0, 1), Vec3(0, 1, 1), Vec3(1, 1, 1), Vec3(1, 0, 1)}};
  write_frame_vtp(p, fd);
  auto pd = vtk_read(walls_path_for(p));
  ASSERT_EQ(pd->GetNumberOfPolys(), 2);
  ASSERT_EQ(pd->GetNumberOfPoints(), 8);
  for (vtkIdType k = 0; k < 2; ++k) {
    vtkIdType n = 0;
    const vtkIdType* ids = nullptr;
    pd->GetPolys()->GetCellAtId(k, n, ids);
    ASSERT_EQ(n, 4);
    Vec3 c[4];
    for (int i = 0; i < 4; ++i) {
      pd->GetPoint(ids[i], c[i].data());
      EXPECT_EQ(c[i], fd.walls[k][i]);
    }
    // The right-hand normal of the quad points into the box (towards its centre).
    EXPECT_GT((c[1] - c[0]).cross(c[2] - c[0]).dot(Vec3(0.5, 0.5, 0.5) - c[0]), 0.0);
    EXPECT_EQ(pd->GetCellData()->GetArray("wall")->GetTuple1(k), k);
  }
  EXPECT_EQ(pd->GetFieldData()->GetArray("TimeValue")->GetTuple1(0), 0.25);
}

// The parsed collection: (time, file) of every DataSet; fails the test if it is not valid XML
// of a VTK Collection.
std::vector<std::pair<double, std::string>> parse_pvd(const fs::path& pvd) {
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(pvd.c_str());
  std::vector<std::pair<double, std::string>> out;
  if (parser->Parse() != 1) {
    ADD_FAILURE() << pvd << " is not well-formed XML";
    return out;
  }
  vtkXMLDataElement* root = parser->GetRootElement();
  EXPECT_STREQ(root->GetName(), "VTKFile");
  EXPECT_STREQ(root->GetAttribute("type"), "Collection");
  vtkXMLDataElement* collection = root->FindNestedElementWithName("Collection");
  if (collection == nullptr) {
    ADD_FAILURE() << pvd << " has no <Collection>";
    return out;
  }
  for (int k = 0; k < collection->GetNumberOfNestedElements(); ++k) {
    vtkXMLDataElement* e = collection->GetNestedElement(k);
    EXPECT_STREQ(e->GetName(), "DataSet");
    out.emplace_back(std::strtod(e->GetAttribute("timestep"), nullptr), e->GetAttribute("file"));
  }
  return out;
}

// Every listed frame exists and opens, times strictly increase.
void expect_complete(const fs::path& pvd, std::size_t at_least) {
  const auto entries = parse_pvd(pvd);
  EXPECT_GE(entries.size(), at_least);
  std::map<std::string, bool> opens;  // file -> it opens with 5 points (each file read once)
  for (std::size_t k = 0; k < entries.size(); ++k) {
    if (k > 0) {
      EXPECT_GT(entries[k].first, entries[k - 1].first);
    }
    const fs::path file = pvd.parent_path() / entries[k].second;
    if (!opens.contains(file))
      opens[file] = fs::is_regular_file(file) && vtk_read(file)->GetNumberOfPoints() == 5;
    EXPECT_TRUE(opens[file]) << file;
  }
}

TEST(Pvd, ListsEveryFrameWithItsExactTimeAfterEachAdd) {
  const fs::path d = test_dir();
  fs::create_directories(d / "frames");
  PvdWriter pvd((d / "frames.pvd").string());
  EXPECT_TRUE(parse_pvd(d / "frames.pvd").empty());
  const State s = five_balls();
  const double times[3] = {0.0, 3e-7, 0.1 + 0.2};  // s; the last two have no short decimal
  for (int k = 0; k < 3; ++k) {
    const std::string rel = "frames/" + frame_file_name(k * 1000);
    write_frame_vtp(d / rel, s.frame(k * 1000, times[k]));
    pvd.add(times[k], rel);
    const auto entries = parse_pvd(d / "frames.pvd");
    ASSERT_EQ(entries.size(), std::size_t(k + 1));
    for (int j = 0; j <= k; ++j) {
      EXPECT_EQ(bits(entries[j].first), bits(times[j]));
      EXPECT_EQ(entries[j].second, "frames/" + frame_file_name(j * 1000));
    }
    expect_complete(d / "frames.pvd", k + 1);
    EXPECT_FALSE(fs::exists(d / "frames.pvd.tmp"));
  }
  // A time that does not increase is refused and the file keeps its three frames.
  expect_error([&] { pvd.add(0.3, "frames/again.vtp"); },
               {"frames.pvd", "greater than the previous"});
  EXPECT_EQ(parse_pvd(d / "frames.pvd").size(), 3u);
  // A stale temporary (a run killed while writing it) neither spoils the file nor the next add;
  // a file name needing XML escapes survives.
  std::ofstream(d / "frames.pvd.tmp") << "<VTKFile type=\"Coll";
  expect_complete(d / "frames.pvd", 3);
  write_frame_vtp(d / "frames" / "a&b.vtp", s.frame(4000, 0.5));
  pvd.add(0.5, "frames/a&b.vtp");
  EXPECT_EQ(parse_pvd(d / "frames.pvd").back().second, "frames/a&b.vtp");
  expect_complete(d / "frames.pvd", 4);
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Appending frame by frame gives the bytes of a writer started with the whole list (what a
// resumed run writes), the collection parses after every add, and the file is replaced (a new
// inode, the whole-file rewrite) only when a line starts a new 4096-byte page: at most once per
// page of file, where rewriting at every add would replace it 600 times.
TEST(Pvd, AppendsInPlaceAndEqualsTheWholeList) {
  const fs::path d = test_dir();
  fs::create_directories(d / "frames");
  write_frame_vtp(d / "frames" / "frame.vtp", five_balls().frame(0, 0.0));
  std::vector<std::pair<double, std::string>> list;
  PvdWriter pvd((d / "frames.pvd").string());
  int replaced = 0;
  struct stat st{};
  ASSERT_EQ(::stat((d / "frames.pvd").c_str(), &st), 0);
  ino_t inode = st.st_ino;
  for (int k = 0; k < 600; ++k) {
    const double t = 1e-3 * (k + 1) / 3.0;  // s; times with long decimals give uneven lines
    list.emplace_back(t, "frames/frame.vtp");
    pvd.add(t, "frames/frame.vtp");
    ASSERT_EQ(::stat((d / "frames.pvd").c_str(), &st), 0);
    if (st.st_ino != inode) ++replaced;
    inode = st.st_ino;
    if (k % 7 == 0 || k == 599) {
      const auto entries = parse_pvd(d / "frames.pvd");
      ASSERT_EQ(entries.size(), std::size_t(k + 1));
      EXPECT_EQ(bits(entries.back().first), bits(t));
    }
  }
  const std::string appended = file_bytes(d / "frames.pvd");
  EXPECT_LE(replaced, int(appended.size() / 4096) + 1);
  EXPECT_GE(replaced, 1);  // 600 lines of ~80 bytes fill many pages: the page roll was exercised
  { PvdWriter whole((d / "whole.pvd").string(), list); }
  EXPECT_EQ(file_bytes(d / "whole.pvd"), appended);
  expect_complete(d / "frames.pvd", 600);
}

// A child process adds frames until it is killed with SIGKILL at an arbitrary point; the .pvd
// it leaves must be complete, however the kill fell. The child only rewrites the collection
// (every entry lists one frame written beforehand), so the kill most likely lands mid-rewrite.
TEST(Pvd, KilledWriterLeavesAValidCollection) {
  const fs::path d = test_dir();
  fs::create_directories(d / "frames");
  write_frame_vtp(d / "frames" / "frame.vtp", five_balls().frame(0, 0.0));
  int pipe_fd[2];
  ASSERT_EQ(pipe(pipe_fd), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(pipe_fd[0]);
    PvdWriter pvd((d / "frames.pvd").string());
    for (int k = 0; k < 20000; ++k) {
      pvd.add(1e-4 * (k + 1), "frames/frame.vtp");
      if (k % 10 == 0 && write(pipe_fd[1], "+", 1) != 1) _exit(1);
    }
    _exit(0);
  }
  close(pipe_fd[1]);
  char c = 0;
  for (int k = 0; k < 100; ++k) ASSERT_EQ(read(pipe_fd[0], &c, 1), 1);  // 1000 frames added
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  close(pipe_fd[0]);
  EXPECT_TRUE(WIFSIGNALED(status)) << "the child finished before the kill: the test proved nothing";
  expect_complete(d / "frames.pvd", 991);
}

// ---- RenderFrame: crumble-render run as a child process (ctest entry render_frame) ----------

// GLX needs an X display: without one the whole RenderFrame run reports "skipped" (77).
void require_display() {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || display[0] == '\0') {
    std::fprintf(stderr, "RenderFrame: DISPLAY is not set; run under `xvfb-run -a`\n");
    std::exit(77);
  }
}

struct Camera {
  Vec3 position, focal, up;
  double view_angle = 0.0;  // deg, vertical
};

struct Render {
  int exit_code = -1;
  Camera camera;
  vtkSmartPointer<vtkImageData> image;  // RGB, row 0 at the bottom (vtkPNGReader)
};

constexpr int kWidth = 400, kHeight = 300;  // pixels

Render run_renderer(const fs::path& frame, const fs::path& png, const std::string& options) {
  const std::string cmd = std::string("\"") + CRUMBLE_RENDER_EXE + "\" \"" + frame.string() +
                          "\" \"" + png.string() + "\" --size " + std::to_string(kWidth) + "x" +
                          std::to_string(kHeight) + " " + options;
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (pipe != nullptr && std::fgets(buf, sizeof buf, pipe) != nullptr) out += buf;
  const int status = pipe != nullptr ? pclose(pipe) : -1;
  Render res;
  res.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (res.exit_code != 0) return res;
  std::istringstream in(out.substr(out.find("camera position") + 15));
  Camera& c = res.camera;
  std::string word;
  in >> c.position[0] >> c.position[1] >> c.position[2] >> word >> c.focal[0] >> c.focal[1] >>
      c.focal[2] >> word >> c.up[0] >> c.up[1] >> c.up[2] >> word >> c.view_angle;
  EXPECT_TRUE(in) << "no camera in the output: " << out;
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(png.c_str());
  reader->Update();
  res.image = reader->GetOutput();
  return res;
}

// Pinhole projection of world point P (m) to a pixel (column, row from the bottom).
std::array<int, 2> project(const Camera& c, const Vec3& P) {
  const Vec3 d = (c.focal - c.position).normalized();
  const Vec3 right = d.cross(c.up).normalized();
  const Vec3 up = right.cross(d);
  const Vec3 rel = P - c.position;
  const double t = std::tan(c.view_angle * std::numbers::pi / 360.0);  // tan(half angle)
  const double xn = rel.dot(right) / (rel.dot(d) * t * kWidth / kHeight);
  const double yn = rel.dot(up) / (rel.dot(d) * t);
  return {int((xn + 1.0) * 0.5 * kWidth), int((yn + 1.0) * 0.5 * kHeight)};
}

std::array<int, 3> pixel(const Render& r, const std::array<int, 2>& at) {
  EXPECT_TRUE(at[0] >= 0 && at[0] < kWidth && at[1] >= 0 && at[1] < kHeight)
      << at[0] << "," << at[1];
  const auto* p = static_cast<const unsigned char*>(r.image->GetScalarPointer(
      std::clamp(at[0], 0, kWidth - 1), std::clamp(at[1], 0, kHeight - 1), 0));
  return {p[0], p[1], p[2]};
}

bool background(const std::array<int, 3>& c) { return c[0] == 255 && c[1] == 255 && c[2] == 255; }
int l1(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
}

// Three 7-ball crosses (a centre ball and 6 touching neighbours), radius 1 mm: A at -x and B at
// +x are the two fragments of agglomerate 0 (their bond broken), C above A is agglomerate 1, whole.
constexpr double kR = 1e-3;  // m
const Vec3 kCentres[3] = {Vec3(-6 * kR, 0, 0), Vec3(6 * kR, 0, 0), Vec3(-6 * kR, 0, 8 * kR)};

State three_clusters() {
  State s;
  for (int c = 0; c < 3; ++c) {
    const Index first = Index(s.x.size());
    s.x.push_back(kCentres[c]);
    for (int a = 0; a < 3; ++a) {
      for (const double sign : {-1.0, 1.0}) {
        s.bi.push_back(first);
        s.bj.push_back(Index(s.x.size()));
        s.x.push_back(kCentres[c] + sign * 2 * kR * Vec3::Unit(a));
      }
    }
    for (int k = 0; k < 7; ++k) {
      s.fragment.push_back(first);
      s.agglomerate.push_back(c == 2 ? 1 : 0);
    }
  }
  s.bi.push_back(2);  // A's +x arm to B's -x arm, broken
  s.bj.push_back(8);
  s.intact.assign(s.bi.size(), 1);
  s.intact.back() = 0;
  s.r.assign(s.x.size(), kR);
  return s;
}

fs::path write_clusters(const fs::path& d) {
  const State s = three_clusters();
  FrameData fd;
  fd.x = &s.x;
  fd.r = &s.r;
  fd.fragment = &s.fragment;
  fd.agglomerate = &s.agglomerate;
  fd.bond_i = &s.bi;
  fd.bond_j = &s.bj;
  fd.bond_intact = &s.intact;
  write_frame_vtp(d / "clusters.vtp", fd);
  return d / "clusters.vtp";
}

TEST(RenderFrame, FragmentsAreDrawnInDistinctColoursWhereTheCameraPutsThem) {
  require_display();
  const fs::path d = test_dir();
  const Render r = run_renderer(write_clusters(d), d / "fragment.png", "");
  ASSERT_EQ(r.exit_code, 0);
  ASSERT_EQ(r.image->GetDimensions()[0], kWidth);
  ASSERT_EQ(r.image->GetDimensions()[1], kHeight);
  ASSERT_EQ(r.image->GetNumberOfScalarComponents(), 3);
  std::array<std::array<int, 3>, 3> at_centre;
  double min_disc = 1e300;  // pixels^2, smallest projected centre-ball disc of the three
  for (int c = 0; c < 3; ++c) {
    at_centre[c] = pixel(r, project(r.camera, kCentres[c]));
    EXPECT_FALSE(background(at_centre[c])) << "cluster " << c;
    // A ball seen from distance L covers a disc of radius >= (R / L) / tan(half angle) * H/2 px
    // (off the axis it is stretched, never shrunk).
    const double L = (kCentres[c] - r.camera.position).norm();
    const double rho =
        kR / L / std::tan(r.camera.view_angle * std::numbers::pi / 360.0) * kHeight / 2;
    // The pixels with centres in a disc of radius rho cover the disc of radius rho - sqrt(2)/2.
    min_disc = std::min(min_disc, std::numbers::pi * sq(rho - 1.0));
  }
  int drawn = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) drawn += !background(pixel(r, {x, y}));
  }
  EXPECT_GT(drawn, 3 * min_disc);  // at least the three (disjoint) centre-ball discs
  EXPECT_TRUE(background(pixel(r, {0, 0})) && background(pixel(r, {kWidth - 1, kHeight - 1})));
  // Different fragment labels, different palette entries (> 120 apart in L1 here; shading at the
  // three centres differs by a few percent only, all face the camera).
  EXPECT_GT(l1(at_centre[0], at_centre[1]), 120);
  EXPECT_GT(l1(at_centre[0], at_centre[2]), 120);
  EXPECT_GT(l1(at_centre[1], at_centre[2]), 120);

  // By agglomerate, A and B share one colour (left only with that off-axis shading difference).
  const Render g = run_renderer(d / "clusters.vtp", d / "agglomerate.png", "--color agglomerate");
  ASSERT_EQ(g.exit_code, 0);
  EXPECT_LT(l1(pixel(g, project(g.camera, kCentres[0])), pixel(g, project(g.camera, kCentres[1]))),
            60);
  EXPECT_GT(l1(pixel(g, project(g.camera, kCentres[0])), pixel(g, project(g.camera, kCentres[2]))),
            120);
}

TEST(RenderFrame, OnlyBrokenAndCutsHideWhatTheyShould) {
  require_display();
  const fs::path d = test_dir();
  const fs::path frame = write_clusters(d);
  const auto shown = [&](const std::string& options) {
    const Render r = run_renderer(frame, d / "out.png", options);
    EXPECT_EQ(r.exit_code, 0) << options;
    std::array<bool, 3> s{};
    for (int c = 0; c < 3 && r.exit_code == 0; ++c)
      s[c] = !background(pixel(r, project(r.camera, kCentres[c])));
    return s;
  };
  EXPECT_EQ(shown("--only-broken"), (std::array<bool, 3>{true, true, false}));  // C is whole
  EXPECT_EQ(shown("--cut x"), (std::array<bool, 3>{true, false, true}));        // B: x > mid 0
  EXPECT_EQ(shown("--cut z"), (std::array<bool, 3>{true, true, false}));        // C: z > mid 4R
  EXPECT_EQ(shown("--color intact --cut y"),
            (std::array<bool, 3>{true, true, true}));  // y centres = mid
}

TEST(RenderFrame, ExitCodesSayWhatWentWrong) {
  require_display();
  const fs::path d = test_dir();
  const fs::path frame = write_clusters(d);
  const std::string exe = std::string("\"") + CRUMBLE_RENDER_EXE + "\" ";
  const auto code = [](const std::string& cmd) {
    const int status = std::system((cmd + " > /dev/null 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(code("env -u DISPLAY " + exe + frame.string() + " " + (d / "a.png").string()), 77);
  EXPECT_EQ(code(exe + (d / "absent.vtp").string() + " " + (d / "a.png").string()), 1);
  EXPECT_EQ(code(exe + frame.string() + " " + (d / "a.png").string() + " --size 12"), 2);
  EXPECT_EQ(code(exe + frame.string() + " " + (d / "a.png").string() + " --cut w"), 2);
}

}  // namespace
}  // namespace crumble
