// Tests of the strict scene reader: the example scenes parse to the values
// written in them, every class of bad input is refused with "FILE:LINE: key 'KEY': ..." (the
// line is found in the test's own text), --set overrides pass the same checks, and the
// cell-grid overlap check agrees with a brute-force one on random packings.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "io/scene_toml.hpp"

namespace crumble {
namespace {

using Lines = std::vector<std::string>;

// Shortest text that reads back as the same double.
std::string num(double x) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

// The example scenes, in the repository's scenes/.
std::string scene_path(const std::string& name) {
  return std::string(CRUMBLE_SOURCE_DIR) + "/scenes/" + name;
}

// A small valid scene with explicit balls, one key per line, so tests can edit single lines.
Lines ball_scene() {
  return {"[run]",
          "dt = 1.0e-8",
          "[[material]]",
          "name = \"glass\"",
          "density = 2600.0",
          "kn = 4.0e6",
          "ks = 4.0e6",
          "friction = 0.5",
          "[[bond_material]]",
          "name = \"pb\"",
          "kn = 4.0e12",
          "ks = 4.0e12",
          "normal_strength = 1.0e8",
          "shear_strength = 1.0e8",
          "[[ball]]",
          "material = \"glass\"",
          "position = [0.0, 0.0, 0.0]",
          "radius = 1.0e-3",
          "[[ball]]",
          "material = \"glass\"",
          "position = [2.0e-3, 0.0, 0.0]",
          "radius = 1.0e-3",
          "velocity = [-0.1, 0.0, 0.0]",
          "[[bond]]",
          "balls = [0, 1]",
          "material = \"pb\"",
          "[[wall]]",
          "name = \"floor\"",
          "point = [0.0, -1.0e-3, 0.0]",
          "normal = [0.0, 2.0, 0.0]",
          "kn = 4.0e6",
          "ks = 4.0e6",
          "friction = 0.0",
          "[[stage]]",
          "name = \"settle\"",
          "kind = \"free\"",
          "steps = 100"};
}

// A small valid generated-specimen scene with two stages.
Lines specimen_scene() {
  return {"[[material]]",
          "name = \"ball\"",
          "density = 2600.0",
          "kn = 4.0e6",
          "ks = 4.0e6",
          "friction = 0.5",
          "[[bond_material]]",
          "name = \"pb\"",
          "kn = 4.0e12",
          "ks = 4.0e12",
          "normal_strength = 1.0e8",
          "shear_strength = 1.0e8",
          "[specimen]",
          "box = [0.03, 0.03, 0.03]",
          "agglomerates = 20",
          "void_ratio = 0.429",
          "psd = { diameter = [2.8e-3, 4.0e-3, 5.0e-3], passing = [0.0, 0.5, 1.0], by = \"mass\" }",
          "ball_material = \"ball\"",
          "bond_material = \"pb\"",
          "[walls]",
          "kn = 4.0e6",
          "ks = 4.0e6",
          "friction = 0.0",
          "[[stage]]",
          "name = \"iso\"",
          "kind = \"isotropic\"",
          "confining_stress = 4.0e5",
          "[[stage]]",
          "name = \"shear\"",
          "kind = \"triaxial\"",
          "confining_stress = 4.0e5",
          "[output]",
          "history_every = 100"};
}

std::string text_of(const Lines& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// 1-based line number of the first line equal to `line` at or after line `from`.
int line_of(const Lines& lines, const std::string& line, int from = 1) {
  const auto it = std::find(lines.begin() + (from - 1), lines.end(), line);
  if (it == lines.end()) throw std::logic_error("test scene has no line " + line);
  return static_cast<int>(it - lines.begin()) + 1;
}

// Replaces the first line equal to `old_line` at or after line `from`; returns its line number.
int replace(Lines& lines, const std::string& old_line, const std::string& new_line, int from = 1) {
  const int n = line_of(lines, old_line, from);
  lines[n - 1] = new_line;
  return n;
}

// Inserts `new_line` right after line `after`; returns the new line's number.
int insert_after(Lines& lines, int after, const std::string& new_line) {
  lines.insert(lines.begin() + after, new_line);
  return after + 1;
}

// The scene must be refused with a message that starts with `where` ("t.toml:LINE" or
// "--set KEY"), names `key`, and contains each of `also`.
void expect_error(const Lines& lines, const std::string& where, const std::string& key,
                  const std::vector<std::string>& also = {}, const std::vector<std::string>& overrides = {}) {
  try {
    read_scene_text(text_of(lines), "t.toml", overrides);
    ADD_FAILURE() << "accepted; expected an error at " << where << " for key " << key;
  } catch (const SceneError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(where + ": ", 0), 0u) << m;
    EXPECT_NE(m.find("key '" + key + "'"), std::string::npos) << m;
    for (const auto& a : also) EXPECT_NE(m.find(a), std::string::npos) << "missing '" << a << "' in: " << m;
  }
}
std::string at(int line) { return "t.toml:" + std::to_string(line); }

TEST(SceneToml, TwoBallImpactParses) {
  const SceneSpec s = read_scene(scene_path("two_ball_impact.toml"));
  ASSERT_TRUE(s.run.dt.has_value());
  EXPECT_EQ(*s.run.dt, 1e-8);
  EXPECT_EQ(s.run.local_damping, 0.0);
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "glass");
  ASSERT_EQ(s.balls.size(), 2u);
  EXPECT_EQ(s.balls[1].velocity, (Array3{-0.1, 0.0, 0.0}));
  EXPECT_EQ(s.balls[1].position[0], 1.0005e-3);
  EXPECT_EQ(s.balls[0].radius, 1e-3);
  EXPECT_EQ(s.balls[0].fixed, Fixity::none);
  EXPECT_TRUE(s.bonds.empty());
  ASSERT_EQ(s.stages.size(), 1u);
  EXPECT_EQ(s.stages[0].kind, StageKind::free);
  EXPECT_EQ(s.stages[0].duration, 1e-4);
  EXPECT_FALSE(s.stages[0].steps.has_value());
  EXPECT_EQ(s.output.history_every, 10);
  EXPECT_FALSE(s.specimen.has_value());
}

TEST(SceneToml, BondedPairTensionParses) {
  const SceneSpec s = read_scene(scene_path("bonded_pair_tension.toml"));
  ASSERT_EQ(s.bonds.size(), 1u);
  EXPECT_EQ(s.bonds[0].i, 0);
  EXPECT_EQ(s.bonds[0].j, 1);
  ASSERT_EQ(s.bond_materials.size(), 1u);
  EXPECT_EQ(s.bond_materials[0].normal_strength, 1e8);
  EXPECT_EQ(s.bond_materials[0].radius_factor, 0.5);
  EXPECT_TRUE(s.bond_materials[0].breakable);
  EXPECT_EQ(s.balls[0].fixed, Fixity::both);
  EXPECT_EQ(s.balls[1].velocity[0], 0.1);
  EXPECT_EQ(s.output.history_every, 1);
}

TEST(SceneToml, PaperTriaxialParses) {
  const SceneSpec s = read_scene(scene_path("paper_triaxial.toml"));
  EXPECT_FALSE(s.run.dt.has_value());
  EXPECT_EQ(s.run.dt_safety, 0.8);
  EXPECT_TRUE(s.balls.empty());
  ASSERT_TRUE(s.specimen.has_value());
  EXPECT_EQ(s.specimen->agglomerates, 562);
  EXPECT_EQ(s.specimen->box, (Array3{0.03, 0.03, 0.03}));
  EXPECT_EQ(s.specimen->void_ratio, 0.429);
  EXPECT_EQ(s.specimen->psd.by, PsdSpec::By::count);
  EXPECT_EQ(s.specimen->psd.diameter, (std::vector<double>{2.8e-3, 5.0e-3}));
  EXPECT_EQ(s.specimen->removed_fraction, 0.10);
  ASSERT_TRUE(s.box_walls.has_value());
  EXPECT_EQ(s.box_walls->kn, 4e6);
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(s.stages[0].kind, StageKind::isotropic);
  EXPECT_EQ(s.stages[0].friction, 0.01);
  EXPECT_EQ(s.stages[0].max_steps, 3000000);
  EXPECT_EQ(s.stages[1].name, "shear");
  EXPECT_EQ(s.stages[1].kind, StageKind::triaxial);
  EXPECT_EQ(s.stages[1].confining_stress, 400e3);
  EXPECT_EQ(s.stages[1].friction, 0.4);
  EXPECT_FALSE(s.stages[1].intra_friction.has_value());
  EXPECT_EQ(s.output.psd_at_strain, (std::vector<double>{0.0, 0.05, 0.10, 0.15, 0.20}));
}

TEST(SceneToml, DefaultsIntegersAndNormalisation) {
  Lines l = ball_scene();
  replace(l, "density = 2600.0", "density = 2600");  // an integer is a valid float
  const SceneSpec s = read_scene_text(text_of(l), "t.toml");
  EXPECT_EQ(s.materials[0].density, 2600.0);
  EXPECT_EQ(s.run.dt_safety, 0.8);
  EXPECT_EQ(s.run.local_damping, 0.7);
  EXPECT_EQ(s.bond_materials[0].radius_factor, 0.5);
  EXPECT_EQ(s.walls[0].normal, (Array3{0.0, 1.0, 0.0}));  // [0, 2, 0] scaled by 1/2 is exact
  EXPECT_EQ(s.stages[0].steps, 100);
  EXPECT_EQ(s.balls[1].line, line_of(l, "[[ball]]", 16));
  const SceneSpec p = read_scene_text(text_of(specimen_scene()), "p.toml");
  EXPECT_EQ(p.specimen->psd.by, PsdSpec::By::mass);
  EXPECT_EQ(p.stages[1].axial_strain, 0.20);
  EXPECT_EQ(p.stages[1].platen_velocity, 0.05);
}

TEST(SceneToml, UnknownKeys) {
  Lines l = ball_scene();
  const int n = insert_after(l, 1, "dt_safty = 0.5");
  expect_error(l, at(n), "run.dt_safty", {"unknown key", "did you mean 'dt_safety'", "dt_safety"});
  l = ball_scene();
  const int m = replace(l, "steps = 100", "stepz = 100");
  expect_error(l, at(m), "stage.settle.stepz", {"did you mean 'steps'"});
  l = ball_scene();
  l.push_back("[outptu]");
  expect_error(l, at(int(l.size())), "outptu", {"did you mean 'output'"});
}

TEST(SceneToml, WrongTypes) {
  Lines l = ball_scene();
  int n = replace(l, "radius = 1.0e-3", "radius = \"big\"");
  expect_error(l, at(n), "ball[0].radius", {"expected a number, got a string", "> 0"});
  l = ball_scene();
  n = replace(l, "steps = 100", "steps = 100.0");  // a float is not an integer
  expect_error(l, at(n), "stage.settle.steps", {"expected an integer"});
  l = ball_scene();
  n = replace(l, "position = [0.0, 0.0, 0.0]", "position = [0.0, 0.0]");
  expect_error(l, at(n), "ball[0].position", {"has 2 elements", "3 numbers"});
  l = ball_scene();
  n = insert_after(l, line_of(l, "radius = 1.0e-3"), "fixed = \"both\"");
  expect_error(l, at(n), "ball[0].fixed", {"\"translation\" or \"rotation\""});
  l = ball_scene();
  n = insert_after(l, line_of(l, "shear_strength = 1.0e8"), "breakable = 1");
  expect_error(l, at(n), "bond_material.pb.breakable", {"expected a boolean"});
}

TEST(SceneToml, MissingRequiredKeys) {
  Lines l = ball_scene();
  const int ball1 = line_of(l, "[[ball]]", 16);
  l.erase(l.begin() + line_of(l, "radius = 1.0e-3", ball1) - 1);
  expect_error(l, at(ball1), "ball[1].radius", {"required key is missing"});
  l = ball_scene();
  l.erase(l.begin() + line_of(l, "steps = 100") - 1);
  expect_error(l, at(line_of(l, "[[stage]]")), "stage.settle.duration", {"exactly one of duration"});
  Lines p = specimen_scene();
  p.erase(p.begin() + line_of(p, "confining_stress = 4.0e5") - 1);
  expect_error(p, at(line_of(p, "[[stage]]")), "stage.iso.confining_stress", {"required key is missing"});
  l = ball_scene();
  l.resize(line_of(l, "[[stage]]") - 1);
  expect_error(l, at(1), "stage", {"at least one [[stage]]"});
  expect_error({"[[stage]]", "name = \"s\"", "kind = \"free\"", "steps = 1"}, at(1), "ball",
               {"the scene has no balls"});
}

TEST(SceneToml, RangesAndNonFinite) {
  Lines l = ball_scene();
  int n = insert_after(l, 1, "dt_safety = 1.5");
  expect_error(l, at(n), "run.dt_safety", {"1.5 is out of range", "(0, 1]"});
  l = ball_scene();
  n = insert_after(l, 1, "local_damping = 1.0");
  expect_error(l, at(n), "run.local_damping", {"[0, 1)"});
  l = ball_scene();
  n = replace(l, "kn = 4.0e6", "kn = inf");
  expect_error(l, at(n), "material.glass.kn", {"not finite"});
  l = ball_scene();
  n = replace(l, "velocity = [-0.1, 0.0, 0.0]", "velocity = [-0.1, nan, 0.0]");
  expect_error(l, at(n), "ball[1].velocity", {"element 1", "not finite"});
  l = ball_scene();
  n = replace(l, "friction = 0.0", "friction = -0.1", line_of(l, "[[wall]]"));
  expect_error(l, at(n), "wall.floor.friction", {">= 0"});
  l = ball_scene();
  n = insert_after(l, 1, "seed = -3");
  expect_error(l, at(n), "run.seed", {"integer >= 0"});
}

TEST(SceneToml, ReferencesAndGeometry) {
  Lines l = ball_scene();
  int n = replace(l, "material = \"glass\"", "material = \"steel\"");
  expect_error(l, at(n), "ball[0].material", {"unknown material 'steel'", "'glass'"});
  l = ball_scene();
  n = replace(l, "normal = [0.0, 2.0, 0.0]", "normal = [0.0, 0.0, 0.0]");
  expect_error(l, at(n), "wall.floor.normal", {"zero-length"});
  l = ball_scene();  // 1.8 mm apart with radii 1 mm: an overlap of 20% of the radius
  n = replace(l, "position = [2.0e-3, 0.0, 0.0]", "position = [1.8e-3, 0.0, 0.0]");
  expect_error(l, at(n), "ball[1].position", {"overlaps ball 0", "10% of the smaller radius"});
  l = ball_scene();  // 1.95 mm apart: 5%, allowed
  replace(l, "position = [2.0e-3, 0.0, 0.0]", "position = [1.95e-3, 0.0, 0.0]");
  EXPECT_NO_THROW(read_scene_text(text_of(l), "t.toml"));
  l = ball_scene();  // materials and bond materials have separate names
  replace(l, "name = \"pb\"", "name = \"glass\"");
  replace(l, "material = \"pb\"", "material = \"glass\"");
  EXPECT_NO_THROW(read_scene_text(text_of(l), "t.toml"));
  l = ball_scene();
  n = insert_after(l, line_of(l, "friction = 0.5"), "[[material]]");
  n = insert_after(l, n, "name = \"glass\"");
  expect_error(l, at(n), "material[1].name", {"duplicate name 'glass'"});
}

// Regression: a normal whose squared length overflows (1e200) was normalised to
// [0, 0, 0], and one whose squared length underflows (1e-200) was refused as zero-length.
// Each is scaled to a unit vector along its direction.
TEST(SceneToml, WallNormalsOfExtremeMagnitude) {
  for (const std::string big : {"1.0e200", "1.0e-200", "5e-324", "1.7976931348623157e308"}) {
    Lines l = ball_scene();
    replace(l, "normal = [0.0, 2.0, 0.0]", "normal = [0.0, " + big + ", 0.0]");
    EXPECT_EQ(read_scene_text(text_of(l), "t.toml").walls[0].normal, (Array3{0.0, 1.0, 0.0})) << big;
    replace(l, "normal = [0.0, " + big + ", 0.0]", "normal = [" + big + ", " + big + ", 0.0]");
    replace(l, "point = [0.0, -1.0e-3, 0.0]", "point = [0.0, -1.0, 0.0]");  // clear of the tilted plane
    const Array3 n = read_scene_text(text_of(l), "t.toml").walls[0].normal;
    EXPECT_EQ(n[0], n[1]) << big;
    EXPECT_NEAR(n[0], std::sqrt(0.5), 2e-16) << big;  // 1/sqrt(2) to one ulp (1.1e-16)
  }
}

TEST(SceneToml, Bonds) {
  Lines l = ball_scene();
  int n = replace(l, "balls = [0, 1]", "balls = [1, 1]");
  expect_error(l, at(n), "bond[0].balls", {"both ends are ball 1"});
  l = ball_scene();
  n = replace(l, "balls = [0, 1]", "balls = [0, 2]");
  expect_error(l, at(n), "bond[0].balls", {"element 1", "<= 1"});
  l = ball_scene();
  l.insert(l.end(), {"[[bond]]", "balls = [1, 0]", "material = \"pb\""});  // same pair, reversed
  expect_error(l, at(int(l.size()) - 1), "bond[1].balls",
               {"duplicate of the bond at line " + std::to_string(line_of(l, "[[bond]]"))});
  l = ball_scene();
  n = replace(l, "material = \"pb\"", "material = \"glass\"");
  expect_error(l, at(n), "bond[0].material", {"unknown bond_material 'glass'"});
}

TEST(SceneToml, StagesAndSpecimen) {
  Lines p = specimen_scene();
  int n = insert_after(p, line_of(p, "confining_stress = 4.0e5"), "platen_velocity = 0.1");
  expect_error(p, at(n), "stage.iso.platen_velocity", {"not valid for kind 'isotropic'", "stress_tolerance"});
  p = specimen_scene();
  n = replace(p, "name = \"shear\"", "name = \"iso\"");
  expect_error(p, at(n), "stage[1].name", {"duplicate name 'iso'"});
  p = specimen_scene();
  n = replace(p, "kind = \"triaxial\"", "kind = \"shear\"");
  expect_error(p, at(n), "stage.shear.kind", {"\"free\" or \"isotropic\" or \"triaxial\""});
  Lines l = ball_scene();
  n = insert_after(l, int(l.size()), "duration = 1.0e-3");
  expect_error(l, at(n - 1), "stage.settle.steps", {"given together with duration"});
  l = ball_scene();
  n = replace(l, "kind = \"free\"", "kind = \"isotropic\"");
  replace(l, "steps = 100", "confining_stress = 1.0e5");
  expect_error(l, at(n), "stage.settle.kind", {"[specimen]"});
  l = ball_scene();
  n = replace(l, "kind = \"free\"", "kind = \"isotropic\"");
  expect_error(l, at(n + 1), "stage.settle.steps", {"not valid for kind 'isotropic'"});
  p = specimen_scene();
  p.insert(p.end(), {"[[ball]]", "material = \"ball\"", "position = [0.0, 0.0, 0.0]", "radius = 1.0e-3"});
  expect_error(p, at(line_of(p, "[[ball]]")), "ball", {"mutually exclusive"});
  p = specimen_scene();
  p.erase(p.begin() + line_of(p, "[walls]") - 1, p.begin() + line_of(p, "[walls]") + 3);
  expect_error(p, at(line_of(p, "[specimen]")), "walls", {"[specimen] needs [walls]"});
  p = specimen_scene();
  p.insert(p.end(), {"[[wall]]", "point = [0.0, 0.0, 0.0]", "normal = [0.0, 0.0, 1.0]"});
  expect_error(p, at(line_of(p, "[[wall]]")), "wall", {"makes its own six walls"});
  l = ball_scene();
  l.insert(l.end(), {"[walls]", "kn = 1.0"});
  expect_error(l, at(line_of(l, "[walls]")), "walls", {"only together with [specimen]"});
  p = specimen_scene();
  n = replace(p, "agglomerates = 20", "agglomerates = 0");
  expect_error(p, at(n), "specimen.agglomerates", {"integer >= 1"});
}

TEST(SceneToml, Psd) {
  const std::string psd =
      "psd = { diameter = [2.8e-3, 4.0e-3, 5.0e-3], passing = [0.0, 0.5, 1.0], by = \"mass\" }";
  Lines p = specimen_scene();
  int n = replace(p, psd,
                  "psd = { diameter = [2.8e-3, 2.8e-3, 5.0e-3], passing = [0.0, 0.5, 1.0], by = \"mass\" }");
  expect_error(p, at(n), "specimen.psd.diameter", {"element 1", "strictly increasing"});
  p = specimen_scene();
  n = replace(p, psd,
              "psd = { diameter = [2.8e-3, 4.0e-3, 5.0e-3], passing = [0.0, 0.5, 0.9], by = \"mass\" }");
  expect_error(p, at(n), "specimen.psd.passing", {"first 0 and last 1"});
  p = specimen_scene();
  n = replace(p, psd, "psd = { diameter = [2.8e-3, 4.0e-3, 5.0e-3], passing = [0.0, 1.0], by = \"mass\" }");
  expect_error(p, at(n), "specimen.psd.passing", {"2 entries for 3 diameters"});
  p = specimen_scene();
  n = replace(p, psd,
              "psd = { diameter = [2.8e-3, 4.0e-3, 5.0e-3], passing = [0.0, 0.5, 1.0], by = \"volume\" }");
  expect_error(p, at(n), "specimen.psd.by", {"\"count\" or \"mass\""});
}

TEST(SceneToml, NotYetSupportedAndOutput) {
  Lines l = ball_scene();
  l.insert(l.end(), {"[import]", "balls = \"balls.csv\""});  // [import] replaces [[ball]]
  expect_error(l, at(int(l.size()) - 1), "import", {"given together with [[ball]] entries"});
  l = ball_scene();
  l.insert(l.end(), {"[output]", "checkpoint_minutes = -1.0"});
  expect_error(l, at(int(l.size())), "output.checkpoint_minutes", {">= 0"});
  l = ball_scene();
  l.insert(l.end(), {"[output]", "psd_at_strain = [0.0, 0.1, 0.1]"});
  expect_error(l, at(int(l.size())), "output.psd_at_strain", {"element 2", "strictly increasing"});
}

TEST(SceneToml, SyntaxErrorAndFiles) {
  Lines l = ball_scene();
  const int n = replace(l, "ks = 4.0e6", "ks = = 4.0e6");
  try {
    read_scene_text(text_of(l), "t.toml");
    ADD_FAILURE() << "accepted a TOML syntax error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(at(n) + ":6: TOML syntax error", 0), 0u)
        << e.what();  // column 6: the second '='
  }
  const std::string missing = "/nonexistent/dir/scene.toml";
  try {
    read_scene(missing);
    ADD_FAILURE() << "read a missing file";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(missing + ": cannot read the scene file: no such file", 0), 0u)
        << e.what();
  }
  EXPECT_THROW(read_scene(CRUMBLE_SOURCE_DIR "/tests/io"), SceneError);  // a directory
  const std::string fixture = CRUMBLE_SOURCE_DIR "/tests/io/scenes/typo_key.toml";
  try {
    read_scene(fixture);
    ADD_FAILURE() << "accepted " << fixture;
  } catch (const SceneError& e) {  // the fixture's line 9 says radus = 1.0e-3
    EXPECT_EQ(std::string(e.what()).rfind(
                  fixture + ":9: key 'ball[0].radus': unknown key (did you mean 'radius'?)", 0),
              0u)
        << e.what();
  }
}

TEST(SceneToml, SetOverridesApply) {
  const SceneSpec s =
      read_scene(scene_path("paper_triaxial.toml"),
                 {"stage.shear.friction=0.6", "material.ball.kn=8e6", "specimen.agglomerates=40",
                  "run.dt_safety=0.5", "output.history_every=10", "stage.shear.intra_friction=0.3",
                  "specimen.psd.by=\"mass\"", "run.dt = 2e-8"});
  EXPECT_EQ(s.stages[1].friction, 0.6);
  EXPECT_EQ(s.stages[0].friction, 0.01);  // the other stage is untouched
  EXPECT_EQ(s.materials[0].kn, 8e6);
  EXPECT_EQ(s.specimen->agglomerates, 40);
  EXPECT_EQ(s.run.dt_safety, 0.5);
  EXPECT_EQ(s.output.history_every, 10);
  EXPECT_EQ(s.stages[1].intra_friction, 0.3);  // absent in the file: inserted
  EXPECT_EQ(s.specimen->psd.by, PsdSpec::By::mass);
  EXPECT_EQ(s.run.dt, 2e-8);  // absent in the file: inserted
  // A whole absent table is created; the last of two --set of one key wins.
  const SceneSpec b =
      read_scene_text(text_of(ball_scene()), "t.toml",
                      {"output.frames_every=5", "output.frames_every=7", "wall.floor.velocity=[0, 1, 0]"});
  EXPECT_EQ(b.output.frames_every, 7);
  EXPECT_EQ(b.walls[0].velocity, (Array3{0.0, 1.0, 0.0}));
}

TEST(SceneToml, SetOverrideErrors) {
  const Lines p = specimen_scene();
  expect_error(p, "--set stage.shear.frction", "stage.shear.frction",
               {"unknown key", "did you mean 'friction'"}, {"stage.shear.frction=0.6"});
  expect_error(p, "--set nosuch.key", "nosuch", {"unknown key"}, {"nosuch.key=1"});
  expect_error(p, "--set stage.shear.friction", "stage.shear.friction", {"-1 is out of range", ">= 0"},
               {"stage.shear.friction=-1"});
  expect_error(p, "--set specimen.agglomerates", "specimen.agglomerates", {"expected an integer"},
               {"specimen.agglomerates=4.5"});
  expect_error(p, "--set stage.iso.platen_velocity", "stage.iso.platen_velocity",
               {"not valid for kind 'isotropic'"}, {"stage.iso.platen_velocity=0.1"});
  auto message = [&](const std::string& o) {
    try {
      read_scene_text(text_of(p), "t.toml", {o});
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("stage.nosuch.friction=0.6"),
            "--set stage.nosuch.friction: no [[stage]] entry is named 'nosuch'; names: 'iso', 'shear'");
  EXPECT_NE(message("specimen.psd.by=mass").find("--set specimen.psd.by: value 'mass' is not a TOML value"),
            std::string::npos);
  EXPECT_EQ(message("run.dt_safety").rfind("--set run.dt_safety: expected KEY=VALUE", 0), 0u);
  EXPECT_EQ(message("specimen.box.x=1"), "--set specimen.box.x: 'specimen.box' is an array, not a table");
  EXPECT_EQ(
      message("stage.iso=1").rfind("--set stage.iso: [[stage]] entries are addressed as stage.NAME.KEY", 0),
      0u);
  EXPECT_EQ(message("run..dt=1").rfind("--set run..dt: KEY must be a dotted path", 0), 0u);
}

// The cell-grid overlap check agrees with checking every pair: on random balls (centres on
// a 0.1 mm grid in a 4 mm cube, radii 0.1-0.5 mm), the scene is refused exactly when some pair
// overlaps by more than 10% of its smaller radius.
RC_GTEST_PROP(SceneToml, OverlapCheckMatchesBruteForce, ()) {
  const int n = *rc::gen::inRange(2, 20);
  const auto cells = *rc::gen::container<std::vector<int>>(4 * n, rc::gen::inRange(0, 41));
  std::string text = "[[material]]\nname = \"m\"\ndensity = 1.0\nkn = 1.0\nks = 1.0\nfriction = 0.0\n";
  std::vector<Array3> x(n);
  std::vector<double> r(n);
  for (int i = 0; i < n; ++i) {
    x[i] = {cells[4 * i] * 1e-4, cells[4 * i + 1] * 1e-4, cells[4 * i + 2] * 1e-4};
    r[i] = (1 + cells[4 * i + 3] % 5) * 1e-4;
    text += "[[ball]]\nmaterial = \"m\"\nposition = [" + num(x[i][0]) + ", " + num(x[i][1]) + ", " +
            num(x[i][2]) + "]\nradius = " + num(r[i]) + "\n";
  }
  text += "[[stage]]\nname = \"s\"\nkind = \"free\"\nsteps = 1\n";
  bool overlapping = false;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double d = std::sqrt(std::pow(x[j][0] - x[i][0], 2) + std::pow(x[j][1] - x[i][1], 2) +
                                 std::pow(x[j][2] - x[i][2], 2));
      overlapping = overlapping || r[i] + r[j] - d > 0.1 * std::min(r[i], r[j]);
    }
  bool refused = false;
  try {
    read_scene_text(text, "p.toml");
  } catch (const SceneError& e) {
    const std::string m = e.what();  // coincident centres have their own message
    refused = m.find("overlaps ball") != std::string::npos || m.find("the same centre as ball") != std::string::npos;
  }
  RC_CLASSIFY(overlapping);
  RC_ASSERT(refused == overlapping);
}

}  // namespace
}  // namespace crumble

TEST(SceneToml, ShearingServoCapFollowsThePlatens) {
  // The lateral walls' cap defaults to 10 x the platen speed in a triaxial stage (they must keep
  // up with the dilating specimen), the isotropic stage keeps 0.1 m/s; a given value wins.
  const std::string scene = std::string(CRUMBLE_SOURCE_DIR) + "/scenes/small_triaxial.toml";
  crumble::SceneSpec s = crumble::read_scene(scene, {});
  EXPECT_EQ(s.stages[0].servo_max_speed, 0.1);
  EXPECT_EQ(s.stages[1].servo_max_speed, 10.0 * 0.05);
  s = crumble::read_scene(scene, {"stage.shear.platen_velocity=0.02"});
  EXPECT_EQ(s.stages[1].servo_max_speed, 10.0 * 0.02);
  s = crumble::read_scene(scene, {"stage.shear.servo_max_speed=0.3"});
  EXPECT_EQ(s.stages[1].servo_max_speed, 0.3);
}

namespace crumble {
namespace {

// The Hertz-Mindlin scene of the examples parses: the law, the elastic constants, the rigid
// plane (E = inf).
TEST(SceneToml, HertzWallImpactParses) {
  const SceneSpec s = read_scene(CRUMBLE_SOURCE_DIR "/scenes/hertz_wall_impact.toml");
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].contact, ContactLawSpec::hertz_mindlin);
  EXPECT_EQ(s.materials[0].young_modulus, 7.0e10);
  EXPECT_EQ(s.materials[0].poisson_ratio, 0.30);
  EXPECT_FALSE(s.materials[0].restitution);
  ASSERT_EQ(s.walls.size(), 1u);
  EXPECT_TRUE(std::isinf(s.walls[0].young_modulus));
  EXPECT_EQ(*s.run.dt, 3.658e-7);
}

// The contact-law keys and their refusals, each naming the file, line, key and what is allowed.
TEST(SceneToml, ContactLawKeys) {
  // A Hertz-Mindlin version of the ball scene: the material's and the wall's keys swapped.
  auto hertz = [] {
    Lines l = ball_scene();
    replace(l, "kn = 4.0e6", "contact = \"hertz_mindlin\"");
    replace(l, "ks = 4.0e6", "young_modulus = 7.0e10");
    insert_after(l, line_of(l, "young_modulus = 7.0e10"), "poisson_ratio = 0.3");
    const int w = line_of(l, "[[wall]]");
    replace(l, "kn = 4.0e6", "young_modulus = \"rigid\"", w);
    replace(l, "ks = 4.0e6", "poisson_ratio = 0.0", w);
    return l;
  };
  EXPECT_NO_THROW(read_scene_text(text_of(hertz()), "t.toml"));
  Lines l = hertz();
  int n = insert_after(l, line_of(l, "poisson_ratio = 0.3"), "kn = 4.0e6");
  expect_error(l, at(n), "material.glass.kn", {"given for a material with contact = 'hertz_mindlin'", "young_modulus"});
  l = hertz();
  n = replace(l, "poisson_ratio = 0.3", "poisson_ratio = 0.5");
  expect_error(l, at(n), "material.glass.poisson_ratio", {"[0, 0.5)"});
  l = hertz();
  n = replace(l, "young_modulus = \"rigid\"", "young_modulus = \"stiff\"");
  expect_error(l, at(n), "wall.floor.young_modulus", {"'stiff'", "\"rigid\""});
  l = hertz();
  n = insert_after(l, line_of(l, "poisson_ratio = 0.0"), "kn = 4.0e6");
  expect_error(l, at(n), "wall.floor.kn", {"while the materials use contact = 'hertz_mindlin'"});
  l = hertz();
  n = insert_after(l, line_of(l, "friction = 0.5"), "no_tension = true");
  expect_error(l, at(n), "material.glass.no_tension", {"without restitution"});
  l = hertz();
  n = insert_after(l, line_of(l, "friction = 0.5"), "restitution = 0.0");
  expect_error(l, at(n), "material.glass.restitution", {"(0, 1]"});
  l = hertz();
  replace(l, "dt = 1.0e-8", "dt_safety = 0.5");
  expect_error(l, at(1), "run.dt", {"required with contact = 'hertz_mindlin'"});
  // A generated specimen cannot be Hertz-Mindlin (its box walls and servo stages are linear).
  Lines sp = specimen_scene();
  replace(sp, "kn = 4.0e6", "contact = \"hertz_mindlin\"");
  replace(sp, "ks = 4.0e6", "young_modulus = 7.0e10");
  insert_after(sp, line_of(sp, "young_modulus = 7.0e10"), "poisson_ratio = 0.3");
  sp.insert(sp.begin(), {"[run]", "dt = 1.0e-8"});
  expect_error(sp, at(1), "specimen", {"generated [specimen] with contact = 'hertz_mindlin'"});
  // Two materials of different laws.
  l = hertz();
  n = line_of(l, "[[bond_material]]");
  for (const char* line : {"[[material]]", "name = \"steel\"", "density = 7800.0", "kn = 1.0e7", "ks = 1.0e7",
                           "friction = 0.3"})
    insert_after(l, n - 1, line), ++n;
  expect_error(l, at(line_of(l, "name = \"steel\"") - 1), "material.steel.contact", {"while material 'glass' uses the other law"});
  l = hertz();
  n = insert_after(l, line_of(l, "poisson_ratio = 0.0"), "no_tension = true");
  expect_error(l, at(n), "wall.floor.no_tension", {"without restitution"});
  l = hertz();
  n = insert_after(l, line_of(l, "poisson_ratio = 0.0"), "restitution = 0.5");
  insert_after(l, n, "no_tension = true");
  const SceneSpec walled = read_scene_text(text_of(l), "t.toml");
  EXPECT_EQ(*walled.walls[0].restitution, 0.5);
  EXPECT_TRUE(walled.walls[0].no_tension);
  // A linear material with a restitution is a linear law with dashpots: accepted.
  l = ball_scene();
  insert_after(l, line_of(l, "friction = 0.5"), "restitution = 0.5");
  const SceneSpec s = read_scene_text(text_of(l), "t.toml");
  EXPECT_EQ(*s.materials[0].restitution, 0.5);
}

}  // namespace
}  // namespace crumble
