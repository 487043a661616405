// Tests of [import]: balls.csv and bonds.csv written into a temporary folder load into the
// SceneSpec with the values, materials and agglomerate ids written in them; every class of bad
// CSV input is refused with "CSVFILE:LINE: column ..." (the line and column are those of the
// test's own text); paths are resolved against the scene file's folder; numbers read back bit
// for bit; the overlap check agrees with a brute-force one; files written by the peer codes'
// scene generator (tests/io/data/peer_scene) read as agglomerates of touching bonded balls; and
// a lattice the size of the paper's specimen reads in well under 1 s.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/csv_import.hpp"
#include "io/scene_toml.hpp"

namespace crumble {
namespace {

namespace fs = std::filesystem;

std::string num(double x) {  // shortest text that reads back as the same double
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

// A fresh folder under the test temp dir, removed when the test ends.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::path(::testing::TempDir()) / ("crumble_import_" + name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
};

// Two materials (the import uses the second, so the index is checked), one bond material, a
// wall and a free stage around the given [import] lines.
std::string scene_text(const std::vector<std::string>& import_lines) {
  std::string s =
      "[[material]]\nname = \"glass\"\ndensity = 2600.0\nkn = 4.0e6\nks = 4.0e6\nfriction = 0.5\n"
      "[[material]]\nname = \"sand\"\ndensity = 2650.0\nkn = 1.0e6\nks = 1.0e6\nfriction = 0.3\n"
      "[[bond_material]]\nname = \"pb\"\nkn = 4.0e12\nks = 4.0e12\nnormal_strength = 1.0e8\n"
      "shear_strength = 1.0e8\n[import]\n";
  for (const auto& l : import_lines) s += l + "\n";
  return s +
         "[[wall]]\npoint = [0.0, 0.0, -2.0e-3]\nnormal = [0.0, 0.0, 1.0]\nkn = 4.0e6\nks = 4.0e6\n"
         "friction = 0.0\n[[stage]]\nname = \"s\"\nkind = \"free\"\nsteps = 10\n";
}
const std::vector<std::string> kBonded = {"balls = \"balls.csv\"", "bonds = \"bonds.csv\"",
                                          "material = \"sand\"", "bond_material = \"pb\""};
// 1-based line of [import] in scene_text.
int import_line() {
  const std::string s = scene_text({});
  return 1 + int(std::count(s.begin(), s.begin() + std::ptrdiff_t(s.find("[import]")), '\n'));
}

// Two agglomerates: a chain of three touching balls (id 0) and a touching pair (id 7). The
// bond "2,1" is written reversed: it must be stored as (1, 2).
const std::string kBalls =
    "x,y,z,r,agg\n0.0,0.0,0.0,1.0e-3,0\n2.0e-3,0.0,0.0,1.0e-3,0\n4.0e-3,0.0,0.0,1.0e-3,0\n"
    "0.0,5.0e-3,0.0,1.5e-3,7\n3.0e-3,5.0e-3,0.0,1.5e-3,7\n";
const std::string kBonds = "i,j\n0,1\n2,1\n3,4\n";

// read_scene(scene) must fail with a message starting "PREFIX" and containing each of `also`.
void expect_error(const std::string& scene, const std::string& prefix, const std::vector<std::string>& also) {
  try {
    read_scene(scene);
    ADD_FAILURE() << "accepted; expected an error starting " << prefix;
  } catch (const SceneError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(prefix, 0), 0u) << "expected the prefix '" << prefix << "' in: " << m;
    for (const auto& a : also) EXPECT_NE(m.find(a), std::string::npos) << "missing '" << a << "' in: " << m;
  }
}

void expect_error_direct(const std::string& csv, const std::string& message) {
  try {
    read_balls_csv(csv, 0);
    ADD_FAILURE() << "accepted " << csv;
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(Import, LoadsBallsBondsMaterialsAndAgglomerates) {
  const TempDir d("loads");
  const std::string balls = d.write("balls.csv", kBalls), bonds = d.write("bonds.csv", kBonds);
  const SceneSpec s = read_scene(d.write("scene.toml", scene_text(kBonded)));
  ASSERT_EQ(s.balls.size(), 5u);
  EXPECT_EQ(s.balls[1].position, (Array3{2.0e-3, 0.0, 0.0}));
  EXPECT_EQ(s.balls[4].position, (Array3{3.0e-3, 5.0e-3, 0.0}));
  EXPECT_EQ(s.balls[3].radius, 1.5e-3);
  for (const BallSpec& b : s.balls) EXPECT_EQ(b.material, 1);  // "sand"
  const std::vector<int> agg = {0, 0, 0, 7, 7};
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(s.balls[k].agglomerate, agg[k]);
    EXPECT_EQ(s.balls[k].line, int(k) + 2);  // the header is line 1
    EXPECT_EQ(s.balls[k].velocity, (Array3{}));
    EXPECT_EQ(s.balls[k].fixed, Fixity::none);
  }
  ASSERT_EQ(s.bonds.size(), 3u);
  const std::vector<std::pair<int, int>> pairs = {{0, 1}, {1, 2}, {3, 4}};
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(std::pair(s.bonds[k].i, s.bonds[k].j), pairs[k]);
    EXPECT_EQ(s.bonds[k].material, 0);
    EXPECT_EQ(s.bonds[k].line, int(k) + 2);
  }
  ASSERT_TRUE(s.import.has_value());
  EXPECT_EQ(s.import->balls, balls);
  EXPECT_EQ(s.import->bonds, bonds);
  EXPECT_EQ(s.import->material, 1);
  EXPECT_EQ(s.import->bond_material, 0);
  EXPECT_EQ(s.walls.size(), 1u);
}

TEST(Import, ColumnOrderPaddingLineEndsAndOptionalParts) {
  const TempDir d("format");
  // Columns in another order, no agg, spaces and tabs, CRLF, a byte-order mark, blank lines.
  d.write("balls.csv", "\xEF\xBB\xBFr, z ,y,x\r\n1.0e-3,\t0.5, 0 ,+1.0e-2\r\n\r\n1.0e-3,0.5,0,1.2e-2\r\n\n");
  const SceneSpec s =
      read_scene(d.write("scene.toml", scene_text({"balls = \"balls.csv\"", "material = \"glass\""})));
  ASSERT_EQ(s.balls.size(), 2u);
  EXPECT_EQ(s.balls[0].position, (Array3{1.0e-2, 0.0, 0.5}));
  EXPECT_EQ(s.balls[1].position, (Array3{1.2e-2, 0.0, 0.5}));
  EXPECT_EQ(s.balls[1].line, 4);  // blank lines count
  EXPECT_EQ(s.balls[0].agglomerate, -1);
  EXPECT_EQ(s.balls[0].material, 0);
  EXPECT_TRUE(s.bonds.empty());
  EXPECT_TRUE(s.import->bonds.empty());
  EXPECT_EQ(s.import->bond_material, -1);
  d.write("bonds.csv", "j,i\n");  // header only: no bonds, valid
  const SceneSpec t = read_scene(d.write("scene.toml", scene_text(kBonded)));
  EXPECT_TRUE(t.bonds.empty());
}

// Changes the working directory for one scope.
struct WorkingDir {
  fs::path saved = fs::current_path();
  explicit WorkingDir(const fs::path& p) { fs::current_path(p); }
  ~WorkingDir() { fs::current_path(saved); }
};

TEST(Import, PathsAreRelativeToTheSceneFile) {
  const TempDir d("paths");
  d.write("sub/balls.csv", kBalls);
  d.write("data/bonds.csv", kBonds);
  d.write("balls.csv", "x,y,z,r\n0,0,0,1\n");  // a decoy in the working directory
  d.write("sub/scene.toml", scene_text({"balls = \"balls.csv\"", "bonds = \"../data/bonds.csv\"",
                                        "material = \"sand\"", "bond_material = \"pb\""}));
  {
    const WorkingDir cwd(d.path);
    const SceneSpec s = read_scene("sub/scene.toml");
    EXPECT_EQ(s.balls.size(), 5u);  // the decoy has 1
    EXPECT_EQ(s.bonds.size(), 3u);
    EXPECT_EQ(s.import->balls, "sub/balls.csv");
    EXPECT_EQ(s.import->bonds, "sub/../data/bonds.csv");
  }
  // An absolute path is taken as it is.
  const std::string abs = (d.path / "sub" / "balls.csv").string();
  const SceneSpec a = read_scene(
      d.write("other/scene.toml", scene_text({"balls = \"" + abs + "\"", "material = \"glass\""})));
  EXPECT_EQ(a.balls.size(), 5u);
  EXPECT_EQ(a.import->balls, abs);
}

// Each malformed balls.csv: its text, the expected message prefix after the file name, and
// words the message must contain.
struct Case {
  std::string text, where;
  std::vector<std::string> also;
};

TEST(Import, BadBallFilesNameFileLineAndColumn) {
  const TempDir d("bad_balls");
  const std::string scene =
      d.write("scene.toml", scene_text({"balls = \"balls.csv\"", "material = \"glass\""}));
  const std::string ok = "0.0,0.0,0.0,1.0e-3\n";
  const std::vector<Case> cases = {
      {"", ":1: header", {"the file is empty", "x, y, z, r and optionally agg"}},
      {"x,y,z\n0,0,0\n", ":1: column 'r'", {"required column is missing"}},
      {"x,y,z,r,q\n0,0,0,1,2\n", ":1: column 5 'q'", {"unknown column", "optionally agg"}},
      {"x,y,x,z,r\n", ":1: column 3 'x'", {"duplicate of column 1"}},
      {ok + ok, ":1: column 1 '0.0'", {"is a number: the first line must be a header"}},
      {"x,y,z,r\n", ":2: columns 'x', 'y', 'z', 'r'", {"no balls after the header"}},
      {"x,y,z,r\n" + ok + "4e-3,0,0\n", ":3: column 4 'r'", {"missing: the line has 3 fields, the header 4"}},
      {"x,y,z,r\n4e-3,0,0,1e-3,5\n", ":2: column 5:", {"extra field: the line has 5 fields"}},
      {"x,y,z,r\n" + ok + "\n4e-3,abc,0,1e-3\n",
       ":4: column 2 'y'",
       {"'abc' is not a number", "a finite number"}},
      {"x,y,z,r\n4e-3,0,,1e-3\n", ":2: column 3 'z'", {"empty field"}},
      {"x,y,z,r\n4e-3 0,0,0,1e-3\n", ":2: column 1 'x'", {"'4e-3 0' is not a number"}},
      {"x,y,z,r\ninf,0,0,1e-3\n", ":2: column 1 'x'", {"'inf' is not finite"}},
      {"x,y,z,r\n0,nan,0,1e-3\n", ":2: column 2 'y'", {"'nan' is not finite"}},
      {"x,y,z,r\n0,0,1e999,1e-3\n", ":2: column 3 'z'", {"beyond the range of a double"}},
      {"x,y,z,r\n0,0,0,0\n", ":2: column 4 'r'", {"0 m is not positive", "> 0"}},
      {"x,y,z,r\n" + ok + "4e-3,0,0,-1e-3\n", ":3: column 4 'r'", {"-0.001 m is not positive"}},
      {"agg,x,y,z,r\n1.5,0,0,0,1e-3\n", ":2: column 1 'agg'", {"'1.5' is not an integer", ">= -1"}},
      {"agg,x,y,z,r\n-2,0,0,0,1e-3\n", ":2: column 1 'agg'", {"'-2' is out of range"}},
      // 1.8 mm apart with radii 1 mm: 20% of the radius, the limit is 10%.
      {"x,y,z,r\n" + ok + "5e-3,0,0,1e-3\n1.8e-3,0,0,1e-3\n",
       ":4: columns 'x', 'y', 'z', 'r'",
       {"ball 2 overlaps ball 0 (line 2)", "20% of the smaller radius", "at most 10%"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string path = d.write("balls.csv", c.text);
    expect_error(scene, path + c.where, c.also);
  }
  // Called directly (not through a scene), a folder or a missing file is refused by name.
  expect_error_direct(d.path.string(), d.path.string() + ": not a readable file");
  expect_error_direct((d.path / "none.csv").string(), (d.path / "none.csv").string() + ": not a readable file");
  d.write("balls.csv", "x,y,z,r\n" + ok + "1.95e-3,0,0,1e-3\n");  // an overlap of 5%: allowed
  EXPECT_NO_THROW(read_scene(scene));
}

TEST(Import, BadBondFilesNameFileLineAndColumn) {
  const TempDir d("bad_bonds");
  d.write("balls.csv", kBalls);  // 5 balls
  const std::string scene = d.write("scene.toml", scene_text(kBonded));
  const std::vector<Case> cases = {
      {"i\n0\n", ":1: column 'j'", {"required column is missing", "i, j"}},
      {"i,j,k\n", ":1: column 3 'k'", {"unknown column"}},
      {"i,j\n0,1\n0,5\n", ":3: column 2 'j'", {"'5' is out of range", "<= 4", "5 imported balls"}},
      {"i,j\n-1,1\n", ":2: column 1 'i'", {"'-1' is out of range", ">= 0"}},
      {"i,j\n0,1.0\n", ":2: column 2 'j'", {"'1.0' is not an integer"}},
      {"i,j\n0,x\n", ":2: column 2 'j'", {"'x' is not an integer"}},
      {"i,j\n0,99999999999999999999\n", ":2: column 2 'j'", {"is out of range"}},
      {"i,j\n3,3\n", ":2: column 2 'j'", {"both ends are ball 3"}},
      {"i,j\n0,1\n3,4\n1,0\n3,4\n",
       ":4: columns 'i', 'j'",
       {"balls 0 and 1 are already bonded at line 2", "one bond per pair"}},
      {"i,j\n0,1\n", "", {}},  // valid
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string path = d.write("bonds.csv", c.text);
    if (c.where.empty())
      EXPECT_NO_THROW(read_scene(scene));
    else
      expect_error(scene, path + c.where, c.also);
  }
}

TEST(Import, SceneLevelErrors) {
  const TempDir d("scene_errors");
  d.write("balls.csv", kBalls);
  d.write("bonds.csv", kBonds);
  const std::string at = (d.path / "scene.toml").string() + ":";
  auto check = [&](const std::vector<std::string>& import_lines, const std::string& extra, int line,
                   const std::string& key, const std::vector<std::string>& also) {
    const std::string scene = d.write("scene.toml", scene_text(import_lines) + extra);
    SCOPED_TRACE(key);
    expect_error(scene, at + std::to_string(line) + ": key '" + key + "'", also);
  };
  const int first = import_line() + 1;  // the first [import] key
  check({"balls = \"missing.csv\"", "material = \"glass\""}, "", first, "import.balls",
        {(d.path / "missing.csv").string() + "' does not exist", "relative to the scene file's folder"});
  check({"balls = \".\"", "material = \"glass\""}, "", first, "import.balls", {"is not a file"});
  check({"balls = \"balls.csv\""}, "", import_line(), "import.material", {"required key is missing"});
  check({"balls = \"balls.csv\"", "material = \"steel\""}, "", first + 1, "import.material",
        {"unknown material 'steel'", "'glass', 'sand'"});
  check({"balls = \"balls.csv\"", "bonds = \"bonds.csv\"", "material = \"glass\""}, "", import_line(),
        "import.bond_material", {"required key is missing"});
  check({"balls = \"balls.csv\"", "material = \"glass\"", "bond_material = \"pb\""}, "", first + 2,
        "import.bond_material", {"given without a bonds file"});
  check({"ball = \"balls.csv\"", "material = \"glass\""}, "", first, "import.ball",
        {"unknown key (did you mean 'balls'?)"});
  check(kBonded, "[[ball]]\nmaterial = \"glass\"\nposition = [0.0, 0.0, 0.0]\nradius = 1.0e-3\n",
        import_line(), "import", {"given together with [[ball]] entries"});
  check(kBonded, "[[bond]]\nballs = [0, 1]\nmaterial = \"pb\"\n", import_line(), "import",
        {"given together with [[bond]] entries"});
  check(kBonded, "[specimen]\nbox = [0.01, 0.01, 0.01]\n", import_line(), "import",
        {"given together with [specimen]"});
  // A "file" far larger than any packing (a sparse 5 GiB file, as /proc/kcore would be) is
  // refused before it is read.
  d.write("huge.csv", "");
  std::filesystem::resize_file(d.path / "huge.csv", std::uintmax_t(5) << 30);
  try {
    read_scene(d.write("scene.toml", scene_text({"balls = \"huge.csv\"", "material = \"glass\""})), {});
    ADD_FAILURE() << "a 5 GiB CSV file was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 4 GiB"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("huge.csv"), std::string::npos) << e.what();
  }
  std::filesystem::remove(d.path / "huge.csv");
  // --set reaches [import] like any table; its path is resolved the same way.
  const std::string scene =
      d.write("scene.toml", scene_text({"balls = \"nothere.csv\"", "material = \"glass\""}));
  EXPECT_EQ(read_scene(scene, {"import.balls=\"balls.csv\""}).balls.size(), 5u);
}

// The two agglomerates of kBalls moved by 10 mm along each axis, inside a 20 mm box.
std::string shifted_balls() {
  return "x,y,z,r,agg\n0.01,0.01,0.01,1.0e-3,0\n0.012,0.01,0.01,1.0e-3,0\n0.014,0.01,0.01,1.0e-3,0\n"
         "0.01,0.015,0.01,1.5e-3,7\n0.013,0.015,0.01,1.5e-3,7\n";
}

// An [import] with `import_extra` lines after balls and material, `after` (walls, stages) last.
std::string box_scene(const std::string& import_extra, const std::string& after) {
  return "[[material]]\nname = \"glass\"\ndensity = 2600.0\nkn = 4.0e6\nks = 4.0e6\nfriction = 0.5\n"
         "[import]\nballs = \"balls.csv\"\nmaterial = \"glass\"\n" + import_extra + after;
}
const std::string kBoxWalls = "[walls]\nkn = 4.0e6\nks = 4.0e6\nfriction = 0.0\n";
const std::string kIsotropic =
    "[[stage]]\nname = \"iso\"\nkind = \"isotropic\"\nconfining_stress = 1.0e5\n";

TEST(Import, ABoxGivesSixWallsForServoStages) {
  const TempDir d("box");
  d.write("balls.csv", shifted_balls());
  const std::string at = (d.path / "scene.toml").string() + ":";
  const SceneSpec s = read_scene(d.write("scene.toml", box_scene("box = [0.02, 0.02, 0.02]\n", kBoxWalls + kIsotropic)));
  ASSERT_TRUE(s.import && s.import->box);
  EXPECT_EQ(*s.import->box, (Array3{0.02, 0.02, 0.02}));
  ASSERT_TRUE(s.box_walls.has_value());
  EXPECT_EQ(s.box_walls->kn, 4.0e6);
  EXPECT_TRUE(s.walls.empty());
  ASSERT_EQ(s.stages.size(), 1u);
  EXPECT_EQ(s.stages[0].kind, StageKind::isotropic);

  const int box_line = 10;  // the first line after material = "glass"
  auto check = [&](const std::string& import_extra, const std::string& after, int line, const std::string& key,
                   const std::vector<std::string>& also) {
    SCOPED_TRACE(key + ": " + import_extra + after);
    expect_error(d.write("scene.toml", box_scene(import_extra, after)), at + std::to_string(line) + ": key '" + key + "'",
                 also);
  };
  // Ball 2 (line 4 of balls.csv) has x = 14 mm.
  check("box = [0.0135, 0.02, 0.02]\n", kBoxWalls + kIsotropic, box_line, "import.box",
        {(d.path / "balls.csv").string() + " line 4 has its centre outside the box"});
  check("box = [0.02, 0.0, 0.02]\n", kBoxWalls + kIsotropic, box_line, "import.box", {"> 0"});
  check("box = [0.02, 0.02, 0.02]\n", kIsotropic, 7, "walls", {"an [import] box needs [walls]"});
  check("box = [0.02, 0.02, 0.02]\n",
        kBoxWalls + "[[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nkn = 1.0\nks = 1.0\nfriction = 0.0\n" +
            kIsotropic,
        15, "wall", {"together with an [import] box"});
  check("", kBoxWalls + kIsotropic, 10, "walls", {"only together with [specimen] or [import] box"});
  check("", "[[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nkn = 1.0\nks = 1.0\nfriction = 0.0\n" + kIsotropic,
        18, "stage.iso.kind", {"a servo stage needs the six box walls of a [specimen] or an [import] box"});
}

TEST(Import, ABoxIsRefusedWithHertzMindlin) {
  // The box walls and the servo stages use linear stiffnesses, as for a [specimen].
  const TempDir d("box_hertz");
  d.write("balls.csv", shifted_balls());
  const std::string scene = d.write(
      "scene.toml",
      "[run]\ndt = 1e-7\n[[material]]\nname = \"glass\"\ndensity = 2600.0\ncontact = \"hertz_mindlin\"\n"
      "young_modulus = 7e10\npoisson_ratio = 0.25\nfriction = 0.5\n[import]\nballs = \"balls.csv\"\n"
      "material = \"glass\"\nbox = [0.02, 0.02, 0.02]\n" + kBoxWalls + kIsotropic);
  expect_error(scene, (d.path / "scene.toml").string() + ":1: key 'import.box'",
               {"with contact = 'hertz_mindlin'", "[import] without box"});
}

TEST(Import, MaxOverlapAdmitsOverlappingAgglomerates) {
  const TempDir d("max_overlap");
  // Two balls of 1 mm whose centres are 1.5 mm apart: an overlap of 50% of the radius.
  d.write("balls.csv", "x,y,z,r\n0.0,0.0,0.0,1.0e-3\n1.5e-3,0.0,0.0,1.0e-3\n");
  const std::string after = "[[wall]]\npoint = [0.0, 0.0, -2.0e-3]\nnormal = [0.0, 0.0, 1.0]\nkn = 1.0\nks = 1.0\n"
                            "friction = 0.0\n[[stage]]\nname = \"s\"\nkind = \"free\"\nsteps = 10\n";
  const std::string at = (d.path / "scene.toml").string() + ":";
  expect_error(d.write("scene.toml", box_scene("", after)), (d.path / "balls.csv").string() + ":3:",
               {"by 0.0005 m, 50% of the smaller radius", "at most 10% of the smaller radius ([import] max_overlap)"});
  expect_error(d.write("scene.toml", box_scene("max_overlap = 0.4\n", after)), (d.path / "balls.csv").string() + ":3:",
               {"at most 40% of the smaller radius"});
  EXPECT_EQ(read_scene(d.write("scene.toml", box_scene("max_overlap = 0.5\n", after))).balls.size(), 2u);
  expect_error(d.write("scene.toml", box_scene("max_overlap = 2.0\n", after)), at + "10: key 'import.max_overlap'",
               {"[0, 2)"});
}

// A cubic lattice of k x k x k touching balls per agglomerate, agglomerates `gap` apart on a
// line: bonds between lattice neighbours, 3 k^2 (k - 1) per agglomerate.
void write_lattice(const TempDir& d, int n_agg, int k, double r) {
  std::string balls = "x,y,z,r,agg\n", bonds = "i,j\n";
  for (int a = 0; a < n_agg; ++a) {
    const int base = a * k * k * k;
    for (int p = 0; p < k * k * k; ++p) {
      const int ix = p % k, iy = p / k % k, iz = p / (k * k);
      balls += num((2 * ix + a * (2 * k + 1)) * r) + "," + num(2 * iy * r) + "," + num(2 * iz * r) + "," +
               num(r) + "," + std::to_string(a) + "\n";
      if (ix + 1 < k) bonds += std::to_string(base + p) + "," + std::to_string(base + p + 1) + "\n";
      if (iy + 1 < k) bonds += std::to_string(base + p) + "," + std::to_string(base + p + k) + "\n";
      if (iz + 1 < k) bonds += std::to_string(base + p) + "," + std::to_string(base + p + k * k) + "\n";
    }
  }
  d.write("balls.csv", balls);
  d.write("bonds.csv", bonds);
}

TEST(Import, LatticeCountsAndBondsWithinAgglomerates) {
  const TempDir d("lattice");
  write_lattice(d, 20, 6, 2.5e-4);
  const SceneSpec s = read_scene(d.write("scene.toml", scene_text(kBonded)));
  EXPECT_EQ(s.balls.size(), 20u * 216u);
  EXPECT_EQ(s.bonds.size(), 20u * 3u * 36u * 5u);
  for (const BondSpec& b : s.bonds) {
    ASSERT_LT(b.i, b.j);
    EXPECT_EQ(s.balls[std::size_t(b.i)].agglomerate, s.balls[std::size_t(b.j)].agglomerate);
  }
}

// Files written by the peer codes' scene generator (the benchmark of validation/bench/README.md),
// 4 agglomerates, committed in tests/io/data/peer_scene: 204 balls and 734 bonds (the files'
// rows). Each agglomerate is the 57-ball template with 6 balls removed, and every bond joins two
// touching balls of one agglomerate: what the generator promises, checked on what the reader
// made of its text.
TEST(Import, PeerGeneratorFilesReadAsBondedAgglomerates) {
  const TempDir d("peer");
  const fs::path data = fs::path(CRUMBLE_SOURCE_DIR) / "tests/io/data/peer_scene";
  for (const char* f : {"balls.csv", "bonds.csv"}) fs::copy_file(data / f, d.path / f);
  const SceneSpec s = read_scene(d.write("scene.toml", scene_text(kBonded)));
  ASSERT_EQ(s.balls.size(), 204u);
  EXPECT_EQ(s.bonds.size(), 734u);
  std::vector<int> per_agg(4, 0);
  for (const BallSpec& b : s.balls) {
    ASSERT_GE(b.agglomerate, 0);
    ASSERT_LT(b.agglomerate, 4);
    ++per_agg[std::size_t(b.agglomerate)];
  }
  for (int n : per_agg) EXPECT_EQ(n, 57 - 6);
  for (const BondSpec& b : s.bonds) {
    const BallSpec& p = s.balls[std::size_t(b.i)];
    const BallSpec& q = s.balls[std::size_t(b.j)];
    ASSERT_LT(b.i, b.j);
    ASSERT_EQ(p.agglomerate, q.agglomerate);
    double d2 = 0.0;
    for (int e = 0; e < 3; ++e) d2 += (q.position[e] - p.position[e]) * (q.position[e] - p.position[e]);
    // Touching within 1e-6 of 2 r: the files carry 10 significant digits (rounding ~1e-9 r).
    EXPECT_NEAR(std::sqrt(d2), p.radius + q.radius, 1e-6 * (p.radius + q.radius));
  }
}

// A lattice the size of the paper's specimen: 133 agglomerates of 6^3 balls (28,728 balls,
// 71,820 bonds), each bond within one agglomerate, read whole. The time is printed, not
// asserted (speed belongs to benchmarks): about 0.08 s on a shared core.
TEST(Import, PaperSizedSceneReads) {
  const TempDir d("paper_sized");
  write_lattice(d, 133, 6, 2.5e-4);
  const std::string scene = d.write("scene.toml", scene_text(kBonded));
  const auto t0 = std::chrono::steady_clock::now();
  const SceneSpec s = read_scene(scene);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(s.balls.size(), 133u * 216u);
  EXPECT_EQ(s.bonds.size(), 133u * 540u);
  int max_agg = -1;
  for (const BallSpec& b : s.balls) max_agg = std::max(max_agg, b.agglomerate);
  EXPECT_EQ(max_agg, 132);
  for (const BondSpec& b : s.bonds)
    ASSERT_EQ(s.balls[std::size_t(b.i)].agglomerate, s.balls[std::size_t(b.j)].agglomerate);
  std::printf("read %zu balls, %zu bonds in %.3f s\n", s.balls.size(), s.bonds.size(), seconds);
}

// Every finite double written in shortest form reads back bit for bit (from_chars is correctly
// rounded), whatever its magnitude, subnormals included; agg ids across their whole range.
RC_GTEST_PROP(Import, NumbersReadBackExactly, ()) {
  const TempDir d("roundtrip");
  auto finite = [] {  // any finite double: exponent field below 0x7FF
    const auto bits = *rc::gen::inRange<std::uint64_t>(0, (std::uint64_t{0x7FF} << 52));
    const bool negative = *rc::gen::arbitrary<bool>();
    return std::bit_cast<double>(bits | (negative ? std::uint64_t{1} << 63 : 0));
  };
  const Array3 x{finite(), finite(), finite()};
  const double r = std::abs(finite());
  RC_PRE(r > 0.0);  // only the two zeros of 2^64 patterns are discarded
  const int agg = *rc::gen::inRange(-1, INT_MAX);
  const std::string path =
      d.write("balls.csv", "x,y,z,r,agg\n" + num(x[0]) + "," + num(x[1]) + "," + num(x[2]) + "," + num(r) +
                               "," + std::to_string(agg) + "\n");
  const std::vector<BallSpec> b = read_balls_csv(path, 3);
  RC_ASSERT(b.size() == 1u);
  RC_ASSERT(std::bit_cast<std::uint64_t>(b[0].radius) == std::bit_cast<std::uint64_t>(r));
  for (int e = 0; e < 3; ++e)
    RC_ASSERT(std::bit_cast<std::uint64_t>(b[0].position[e]) == std::bit_cast<std::uint64_t>(x[e]));
  RC_ASSERT(b[0].agglomerate == agg);
  RC_ASSERT(b[0].material == 3);
}

// The CSV overlap check agrees with checking every pair: on random balls (centres on a 0.1 mm
// grid in a 4 mm cube, radii 0.1-0.5 mm) the file is refused exactly when some pair overlaps by
// more than 10% of its smaller radius, and then it names a pair that does.
RC_GTEST_PROP(Import, OverlapCheckMatchesBruteForce, ()) {
  const TempDir d("overlap");
  const int n = *rc::gen::inRange(2, 30);
  const auto cells = *rc::gen::container<std::vector<int>>(4 * n, rc::gen::inRange(0, 41));
  std::string text = "x,y,z,r\n";
  std::vector<Array3> x(n);
  std::vector<double> r(n);
  for (int i = 0; i < n; ++i) {
    x[i] = {cells[4 * i] * 1e-4, cells[4 * i + 1] * 1e-4, cells[4 * i + 2] * 1e-4};
    r[i] = (1 + cells[4 * i + 3] % 5) * 1e-4;
    text += num(x[i][0]) + "," + num(x[i][1]) + "," + num(x[i][2]) + "," + num(r[i]) + "\n";
  }
  auto excess = [&](int i, int j) {
    const double d2 = (x[j][0] - x[i][0]) * (x[j][0] - x[i][0]) + (x[j][1] - x[i][1]) * (x[j][1] - x[i][1]) +
                      (x[j][2] - x[i][2]) * (x[j][2] - x[i][2]);
    return r[i] + r[j] - std::sqrt(d2) > 0.1 * std::min(r[i], r[j]);
  };
  std::optional<std::pair<int, int>> first;  // by (i, j)
  for (int i = 0; i < n && !first; ++i)
    for (int j = i + 1; j < n && !first; ++j)
      if (excess(i, j)) first = std::pair{i, j};
  const std::string path = d.write("balls.csv", text);
  std::string message;
  try {
    read_balls_csv(path, 0);
  } catch (const SceneError& e) {
    message = e.what();
  }
  RC_CLASSIFY(first.has_value());
  RC_ASSERT(message.empty() == !first.has_value());
  if (first)
    RC_ASSERT(message.rfind(path + ":" + std::to_string(first->second + 2) +
                                ": columns 'x', 'y', 'z', 'r': ball " + std::to_string(first->second) +
                                " overlaps ball " + std::to_string(first->first) + " (line " +
                                std::to_string(first->first + 2) + ")",
                            0) == 0u);
}

}  // namespace
}  // namespace crumble
