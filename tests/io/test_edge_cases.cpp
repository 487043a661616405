// Scene edge cases: the degenerate scenes a user can write, and what a DEM code must
// do with each. Either it is refused with "FILE:LINE: key 'KEY': PROBLEM; allowed: RANGE" (the
// line found in the test's own text) before anything runs or is allocated, or it runs and
// behaves as the physics says: a single free ball falls as the leapfrog's closed-form solution.
//   zero balls            refused: nothing to simulate
//   a single ball         runs: free fall exact, local damping as MODEL (4), dt from its own stiffness
//   coincident centres    refused, naming both balls and lines: the normal d/|d| is undefined
//   a ball outside walls  refused at the ball: the wall would shoot it back with a huge force
//   a wall normal outward refused at the normal: every ball is behind the wall
//   dt > stage duration   refused at build, naming the stage and dt; duration = dt is one step
//   an empty stage list   refused: nothing to run
//   huge counts           refused before allocating, giving the memory needed and what fits
#include <gtest/gtest.h>
#include <malloc.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "engine/scene_build.hpp"
#include "io/scene_toml.hpp"
#include "protocol/stages.hpp"
#include "support/scene_builders.hpp"

namespace crumble {
namespace {

using Lines = std::vector<std::string>;

std::string text_of(const Lines& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// 1-based line number of the `nth` (1-based) line equal to `line`.
int line_of(const Lines& lines, const std::string& line, int nth = 1) {
  for (std::size_t k = 0; k < lines.size(); ++k)
    if (lines[k] == line && --nth == 0) return int(k) + 1;
  throw std::logic_error("test scene has no line " + line);
}

std::string at(int line) { return "t.toml:" + std::to_string(line); }

const Lines kMaterial = {"[[material]]", "name = \"glass\"", "density = 2600.0", "kn = 4.0e6", "ks = 4.0e6",
                         "friction = 0.5"};
const Lines kStage = {"[[stage]]", "name = \"s\"", "kind = \"free\"", "steps = 10"};

Lines ball(const std::string& position, const std::string& radius = "1.0e-3") {
  return {"[[ball]]", "material = \"glass\"", "position = " + position, "radius = " + radius};
}

// A wall of the box [0, 10 mm]^3 (inward normal).
Lines wall(const std::string& name, const std::string& point, const std::string& normal) {
  return {"[[wall]]", "name = \"" + name + "\"", "point = " + point, "normal = " + normal, "kn = 4.0e6",
          "ks = 4.0e6", "friction = 0.0"};
}

Lines join(std::initializer_list<Lines> parts) {
  Lines all;
  for (const Lines& p : parts) all.insert(all.end(), p.begin(), p.end());
  return all;
}

// The six walls of the box [0, 10 mm]^3.
Lines box_walls() {
  return join({wall("x-", "[0.0, 0.0, 0.0]", "[1.0, 0.0, 0.0]"), wall("x+", "[0.01, 0.0, 0.0]", "[-1.0, 0.0, 0.0]"),
               wall("y-", "[0.0, 0.0, 0.0]", "[0.0, 1.0, 0.0]"), wall("y+", "[0.0, 0.01, 0.0]", "[0.0, -1.0, 0.0]"),
               wall("z-", "[0.0, 0.0, 0.0]", "[0.0, 0.0, 1.0]"), wall("z+", "[0.0, 0.0, 0.01]", "[0.0, 0.0, -1.0]")});
}

// The message of the SceneError the scene is refused with, or "accepted".
std::string refusal(const std::string& text, const std::string& path = "t.toml",
                    const std::vector<std::string>& sets = {}, std::uint64_t limit = physical_memory_bytes()) {
  try {
    read_scene_text(text, path, sets, limit);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "accepted";
}

// The message of the SceneError build_simulation refuses the (valid to the reader) scene with.
std::string build_refusal(const Lines& lines) {
  const SceneSpec spec = read_scene_text(text_of(lines), "t.toml");
  try {
    build_simulation(spec);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "accepted";
}

bool starts(const std::string& m, const std::string& prefix) { return m.rfind(prefix, 0) == 0; }
bool has(const std::string& m, const std::string& part) { return m.find(part) != std::string::npos; }

// A folder of this test's CSV files, in the build tree.
std::string scratch(const std::string& name, const std::string& content) {
  const std::filesystem::path dir = std::filesystem::path(CRUMBLE_BINARY_DIR) / "edge_cases";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << content;
  return (dir / "s.toml").string();  // the scene path [import] paths are relative to
}

TEST(EdgeCases, ZeroBallsAreRefused) {
  const Lines none = join({kMaterial, kStage});
  EXPECT_TRUE(starts(refusal(text_of(none)), at(1) + ": key 'ball': the scene has no balls")) << refusal(text_of(none));
  Lines empty = join({{"ball = []"}, kMaterial, kStage});  // an empty array of balls
  EXPECT_TRUE(has(refusal(text_of(empty)), "key 'ball': the scene has no balls")) << refusal(text_of(empty));
  const std::string path = scratch("header_only.csv", "x,y,z,r\n");
  const Lines imported = join({kMaterial, {"[import]", "balls = \"header_only.csv\"", "material = \"glass\""}, kStage});
  const std::string m = refusal(text_of(imported), path);
  EXPECT_TRUE(has(m, "header_only.csv:2: columns 'x', 'y', 'z', 'r': no balls after the header")) << m;
}

// Leapfrog (MODEL (2), (3)): v at half steps, v_{k+1/2} = v_{k-1/2} + a dt, x_{k+1} = x_k + v_{k+1/2} dt,
// the given velocity taken as v_{-1/2}. For a constant acceleration g this is exact:
// x_n = x_0 + v_0 n dt + g dt^2 n (n + 1) / 2 and v = v_0 + n g dt.
TEST(EdgeCases, SingleFreeBallFallsAsTheClosedForm) {
  const Lines l = join({{"[run]", "dt = 1.0e-4", "gravity = [0.0, 0.0, -9.81]", "local_damping = 0.0"}, kMaterial,
                        ball("[0.001, 0.002, 0.5]"), {"velocity = [0.3, 0.0, 1.0]"},
                        {"[[stage]]", "name = \"fall\"", "kind = \"free\"", "steps = 1000"}});
  const SceneSpec spec = read_scene_text(text_of(l), "t.toml");
  Simulation sim = build_simulation(spec);
  const std::vector<StageResult> r = run_stages(sim, spec, RunHooks{});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].steps, 1000);
  const double n = 1000, dt = 1.0e-4, g = -9.81;
  const Vec3 x = sim.scene.x[0], v = sim.scene.v[0];
  // 1000 steps of one rounding each on values of order 1: 1e-12 of the value is ample.
  EXPECT_NEAR(x.x(), 0.001 + 0.3 * n * dt, 1e-12);
  EXPECT_EQ(x.y(), 0.002);  // no force, no velocity: untouched
  EXPECT_NEAR(x.z(), 0.5 + 1.0 * n * dt + g * dt * dt * n * (n + 1) / 2, 1e-12);
  EXPECT_NEAR(v.z(), 1.0 + n * g * dt, 1e-12);
  EXPECT_EQ(v.x(), 0.3);
  EXPECT_EQ(sim.scene.w[0], Vec3::Zero());
}

// Local damping (MODEL (4)) on a ball dropped from rest: the first step starts at v = 0, where
// the damping force is zero (sign 0), so v_1 = g dt; from then on it opposes the fall with
// alpha |m g|, the ball falls at (1 - alpha) g: v_k = g dt (1 + (k - 1)(1 - alpha)).
TEST(EdgeCases, SingleBallUnderLocalDampingFallsAtReducedGravity) {
  const Lines l = join({{"[run]", "dt = 1.0e-4", "gravity = [0.0, 0.0, -9.81]", "local_damping = 0.7"}, kMaterial,
                        ball("[0.0, 0.0, 0.5]"), {"[[stage]]", "name = \"fall\"", "kind = \"free\"", "steps = 500"}});
  const SceneSpec spec = read_scene_text(text_of(l), "t.toml");
  Simulation sim = build_simulation(spec);
  run_stages(sim, spec, RunHooks{});
  const double n = 500, dt = 1.0e-4, g = -9.81, alpha = 0.7;
  // Sum of v_k dt over k = 1..n.
  const double drop = g * dt * dt * (n + (1 - alpha) * n * (n - 1) / 2);
  EXPECT_NEAR(sim.scene.v[0].z(), g * dt * (1 + (n - 1) * (1 - alpha)), 1e-12);  // rounding of 500 steps
  EXPECT_NEAR(sim.scene.x[0].z(), 0.5 + drop, 1e-12);
  EXPECT_EQ(sim.scene.x[0].x(), 0.0);
}

// A stage's local_damping replaces [run]'s for that stage only: three stages of free fall at
// 0.7 ([run]), 0.2 (the stage's own) and 0.7 again (no key) gain 0.3, 0.8 and 0.3 of g dt a step.
TEST(EdgeCases, StageLocalDampingActsForItsStageOnly) {
  const Lines l = join({{"[run]", "dt = 1.0e-4", "gravity = [0.0, 0.0, -9.81]", "local_damping = 0.7"}, kMaterial,
                        ball("[0.0, 0.0, 0.5]"),
                        {"[[stage]]", "name = \"a\"", "kind = \"free\"", "steps = 200",
                         "[[stage]]", "name = \"b\"", "kind = \"free\"", "steps = 300", "local_damping = 0.2",
                         "[[stage]]", "name = \"c\"", "kind = \"free\"", "steps = 100"}});
  const SceneSpec spec = read_scene_text(text_of(l), "t.toml");
  Simulation sim = build_simulation(spec);
  run_stages(sim, spec, RunHooks{});
  const double g_dt = -9.81 * 1.0e-4;
  // The first step starts at rest, where damping has no direction to act against.
  EXPECT_NEAR(sim.scene.v[0].z(), g_dt * (1 + 199 * 0.3 + 300 * 0.8 + 100 * 0.3), 1e-12);  // rounding of 600 steps
  EXPECT_THROW(read_scene_text(text_of(join({{"[run]", "dt = 1.0e-4"}, kMaterial, ball("[0.0, 0.0, 0.5]"),
                                             {"[[stage]]", "name = \"a\"", "kind = \"free\"", "steps = 2",
                                              "local_damping = 1.0"}})), "t.toml"),
               SceneError);
}

// A reported quantity never stops a run: a fine powder (unbonded balls of 20 um radius, below
// Hardin's 74 um) runs, and its B_b and B_r, which do not apply, are NaN (empty fields).
TEST(EdgeCases, BreakageIndicesThatDoNotApplyAreEmptyNotFatal) {
  const Lines powder = {"[[material]]", "name = \"glass\"", "density = 2600.0", "kn = 1.0e3", "ks = 1.0e3",
                        "friction = 0.3"};
  const Lines l = join({{"[run]", "dt = 1.0e-6", "gravity = [0.0, 0.0, -9.81]"}, powder,
                        ball("[0.0, 0.0, 1.0e-4]", "2.0e-5"), ball("[0.0, 0.0, 2.0e-4]", "2.0e-5"),
                        {"[[stage]]", "name = \"settle\"", "kind = \"free\"", "steps = 300",
                         "[output]", "history_every = 100"}});
  const SceneSpec spec = read_scene_text(text_of(l), "powder.toml");
  Simulation sim = build_simulation(spec);
  std::vector<Row> rows;
  RunHooks hooks;
  hooks.row = [&](const Simulation&, const Row& r) { rows.push_back(r); };
  run_stages(sim, spec, hooks);
  ASSERT_EQ(rows.size(), 3u);
  for (const Row& r : rows) {
    EXPECT_TRUE(std::isnan(r.bond_broken_ratio));
    EXPECT_TRUE(std::isnan(r.breakage_index));
    EXPECT_TRUE(std::isnan(r.breakage_index_hardin));
  }
}

// [output] hardin_lower_size is B_r's d_u: a bonded specimen has B_r at the default 74 um and
// none where d_u exceeds every initial fragment (1 m), where B_b, which does not use d_u, stays.
TEST(EdgeCases, HardinLowerSizeIsAScenesKey) {
  auto last_row = [](double du) {
    SceneSpec spec = test::small_specimen_spec(4, 0.03 * std::cbrt(4.0 / 562.0), true);
    StageSpec st;
    st.name = "settle";
    st.steps = 50;
    spec.stages = {st};
    spec.output.history_every = 50;
    spec.output.hardin_lower_size = du;
    Simulation sim = build_simulation(spec);
    Row last;
    RunHooks hooks;
    hooks.row = [&](const Simulation&, const Row& r) { last = r; };
    run_stages(sim, spec, hooks);
    return last;
  };
  const Row at_74um = last_row(74e-6), at_1m = last_row(1.0);
  EXPECT_FALSE(std::isnan(at_74um.breakage_index));
  EXPECT_FALSE(std::isnan(at_74um.breakage_index_hardin));
  EXPECT_TRUE(std::isnan(at_1m.breakage_index));
  EXPECT_TRUE(std::isnan(at_1m.breakage_index_hardin));
  EXPECT_EQ(at_1m.bond_broken_ratio, at_74um.bond_broken_ratio);
  const Lines zero = join({{"[run]", "dt = 1.0e-4"}, kMaterial, ball("[0.0, 0.0, 0.5]"), kStage,
                           {"[output]", "hardin_lower_size = 0.0"}});
  try {
    read_scene_text(text_of(zero), "t.toml");
    ADD_FAILURE() << "hardin_lower_size = 0 accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("hardin_lower_size"), std::string::npos) << e.what();
  }
}

// With no contact, dt_crit is the ball's own (MODEL (6), (7)): min(sqrt(m / kn), sqrt(I / (ks r^2)))
// with I = 2/5 m r^2, and dt = dt_safety dt_crit. Without gravity the ball stays where it is.
TEST(EdgeCases, SingleBallTimeStepFromItsOwnStiffness) {
  const Lines l = join({kMaterial, ball("[0.0, 0.0, 0.0]"), kStage});
  const SceneSpec spec = read_scene_text(text_of(l), "t.toml");
  Simulation sim = build_simulation(spec);
  const double pi = 3.14159265358979323846, r = 1.0e-3;
  const double m = 2600.0 * 4.0 / 3.0 * pi * r * r * r;
  const double dt_crit = std::min(std::sqrt(m / 4.0e6), std::sqrt(0.4 * m * r * r / (4.0e6 * r * r)));
  EXPECT_NEAR(sim.scene.dt, 0.8 * dt_crit, 1e-15 * dt_crit);  // a few roundings apart
  run_stages(sim, spec, RunHooks{});
  EXPECT_EQ(sim.scene.x[0], Vec3::Zero());
  EXPECT_EQ(sim.scene.v[0], Vec3::Zero());
}

TEST(EdgeCases, CoincidentCentresAreRefusedNamingBothBalls) {
  const Lines l = join({kMaterial, ball("[1.0e-3, 2.0e-3, 3.0e-3]"), ball("[0.0, 0.0, 0.0]"),
                        ball("[1.0e-3, 2.0e-3, 3.0e-3]", "5.0e-4"), kStage});
  const std::string m = refusal(text_of(l));
  const int first = line_of(l, "[[ball]]", 1);
  const int pos = line_of(l, "position = [1.0e-3, 2.0e-3, 3.0e-3]", 2);
  EXPECT_TRUE(starts(m, at(pos) + ": key 'ball[2].position': the same centre as ball 0 (line " +
                            std::to_string(first) + ")"))
      << m;
  EXPECT_TRUE(has(m, "d/|d| is undefined")) << m;
  // The same from a CSV file: both records named by line.
  const std::string path = scratch("coincident.csv", "x,y,z,r\n0,0,0,0.001\n0.005,0,0,0.001\n0,0,0,0.001\n");
  const Lines imported = join({kMaterial, {"[import]", "balls = \"coincident.csv\"", "material = \"glass\""}, kStage});
  const std::string c = refusal(text_of(imported), path);
  EXPECT_TRUE(has(c, "coincident.csv:4: columns 'x', 'y', 'z', 'r': ball 2 overlaps ball 0 (line 2)")) << c;
}

TEST(EdgeCases, BallOutsideTheWallsIsRefusedAtTheBall) {
  Lines l = join({kMaterial, ball("[0.005, 0.005, 0.005]"), ball("[0.02, 0.005, 0.005]"), box_walls(), kStage});
  std::string m = refusal(text_of(l));
  const int pos = line_of(l, "position = [0.02, 0.005, 0.005]");
  EXPECT_TRUE(starts(m, at(pos) + ": key 'ball[1].position': the centre is 0.01 m behind wall 'x+' (" +
                            at(line_of(l, "[[wall]]", 2)) + "), outside the space the walls bound"))
      << m;
  EXPECT_TRUE(has(m, "allowed: a centre in front of every wall")) << m;
  // Inside, but overlapping the floor by half its radius.
  l = join({kMaterial, ball("[0.005, 0.005, 0.005]"), ball("[0.005, 0.005, 0.0005]"), box_walls(), kStage});
  m = refusal(text_of(l));
  EXPECT_TRUE(has(m, "key 'ball[1].position': overlaps wall 'z-' (" + at(line_of(l, "[[wall]]", 5)) +
                         ") by 0.0005 m, 50% of the radius"))
      << m;
  // Touching the floor with an overlap of 5% of the radius (the limit is 10%): accepted.
  l = join({kMaterial, ball("[0.005, 0.005, 0.00095]"), box_walls(), kStage});
  EXPECT_EQ(refusal(text_of(l)), "accepted");
  // An imported ball outside: named by its CSV line.
  const std::string path = scratch("outside.csv", "x,y,z,r\n0.005,0.005,0.005,0.001\n0.005,-0.004,0.005,0.001\n");
  l = join({kMaterial, {"[import]", "balls = \"outside.csv\"", "material = \"glass\""}, box_walls(), kStage});
  m = refusal(text_of(l), path);
  EXPECT_TRUE(has(m, "outside.csv:3: columns 'x', 'y', 'z', 'r': ball 1: the centre is 0.004 m behind wall 'y-'")) << m;
}

TEST(EdgeCases, WallNormalPointingOutOfTheSpecimenIsRefused) {
  const Lines l = join({kMaterial, ball("[0.0, 0.002, 0.0]"), ball("[0.005, 0.002, 0.0]"),
                        wall("floor", "[0.0, 0.0, 0.0]", "[0.0, -1.0, 0.0]"), kStage});
  const std::string m = refusal(text_of(l));
  EXPECT_TRUE(starts(m, at(line_of(l, "normal = [0.0, -1.0, 0.0]")) +
                            ": key 'wall.floor.normal': all 2 balls are behind the wall: its normal points out "
                            "of the specimen; allowed: the inward normal, pointing from the wall towards the balls"))
      << m;
  // The same through --set, on a scene whose floor is right: the message names the override.
  Lines good = l;
  good[std::size_t(line_of(l, "normal = [0.0, -1.0, 0.0]") - 1)] = "normal = [0.0, 1.0, 0.0]";
  EXPECT_EQ(refusal(text_of(good)), "accepted");
  const std::string s = refusal(text_of(good), "t.toml", {"wall.floor.normal=[0, -2, 0]"});
  EXPECT_TRUE(starts(s, "--set wall.floor.normal: key 'wall.floor.normal': all 2 balls are behind")) << s;
}

TEST(EdgeCases, StageShorterThanOneTimeStepIsRefused) {
  const Lines run = {"[run]", "dt = 1.0e-6"};
  const Lines stage = {"[[stage]]", "name = \"short\"", "kind = \"free\"", "duration = 5.0e-7"};
  Lines l = join({run, kMaterial, ball("[0.0, 0.0, 0.0]"), stage});
  EXPECT_EQ(refusal(text_of(l)), "accepted");  // the reader cannot know dt in general
  std::string m = build_refusal(l);
  EXPECT_EQ(m, at(line_of(l, "[[stage]]")) +
                   ": key 'stage.short.duration': 5e-07 s is shorter than one time step, dt = 1e-06 s (run.dt); "
                   "allowed: a duration from one time step (1e-06 s) to 9.2e18 steps, or steps = N");
  // A duration of exactly one time step runs one step.
  l.back() = "duration = 1.0e-6";
  const SceneSpec spec = read_scene_text(text_of(l), "t.toml");
  Simulation sim = build_simulation(spec);
  EXPECT_EQ(run_stages(sim, spec, RunHooks{})[0].steps, 1);
  // Without run.dt the step is dt_safety x dt_crit (about 8.3e-7 s here): the message says so.
  l = join({kMaterial, ball("[0.0, 0.0, 0.0]"), stage});
  l.back() = "duration = 1.0e-9";
  m = build_refusal(l);
  EXPECT_TRUE(has(m, "key 'stage.short.duration': 1e-09 s is shorter than one time step")) << m;
  EXPECT_TRUE(has(m, "(dt_safety x the critical time step)")) << m;
  // More steps than an int64 counts.
  l = join({{"[run]", "dt = 1.0e-10"}, kMaterial, ball("[0.0, 0.0, 0.0]"), stage});
  l.back() = "duration = 1.0e10";
  EXPECT_TRUE(has(build_refusal(l), "1e+20 steps of dt = 1e-10 s (run.dt), more than a step count holds"))
      << build_refusal(l);
}

// Every ball fixed and no run.dt: no ball bounds the time step (dt_crit is infinite).
TEST(EdgeCases, AllBallsFixedNeedRunDt) {
  Lines l = join({kMaterial, ball("[0.0, 0.0, 0.0]"), {"fixed = true"}, kStage});
  const std::string m = build_refusal(l);
  EXPECT_TRUE(starts(m, "t.toml: key 'run.dt': required key is missing: every ball is fixed")) << m;
  l.insert(l.begin(), {"[run]", "dt = 1.0e-6"});
  EXPECT_EQ(build_refusal(l), "accepted");
}

TEST(EdgeCases, EmptyStageListIsRefused) {
  const Lines none = join({kMaterial, ball("[0.0, 0.0, 0.0]")});
  EXPECT_TRUE(starts(refusal(text_of(none)),
                     at(1) + ": key 'stage': required key is missing; allowed: at least one [[stage]]"))
      << refusal(text_of(none));
  const Lines empty = join({{"stage = []"}, kMaterial, ball("[0.0, 0.0, 0.0]")});
  EXPECT_TRUE(starts(refusal(text_of(empty)), at(1) + ": key 'stage': an empty array: no stage to run")) << refusal(text_of(empty));
}

Lines specimen(const std::string& agglomerates) {
  return join({kMaterial,
               {"[[bond_material]]", "name = \"pb\"", "kn = 4.0e12", "ks = 4.0e12", "normal_strength = 1.0e8",
                "shear_strength = 1.0e8", "[specimen]", "box = [0.03, 0.03, 0.03]", "agglomerates = " + agglomerates,
                "void_ratio = 0.429", "ball_material = \"glass\"", "bond_material = \"pb\"", "[walls]", "kn = 4.0e6",
                "ks = 4.0e6", "friction = 0.0"},
               kStage});
}

TEST(EdgeCases, HugeCountsAreRefusedBeforeAllocating) {
  // 1e9 is a float in TOML: not a count.
  Lines l = specimen("1e9");
  std::string m = refusal(text_of(l));
  EXPECT_TRUE(starts(m, at(line_of(l, "agglomerates = 1e9")) + ": key 'specimen.agglomerates': expected an integer"))
      << m;
  // 10^9 agglomerates: up to 5.7e10 balls, far beyond any machine's memory.
  l = specimen("1000000000");
  m = refusal(text_of(l));
  const std::uint64_t per = run_memory_bytes(57, 228), limit = physical_memory_bytes();
  EXPECT_TRUE(starts(m, at(line_of(l, "agglomerates = 1000000000")) +
                            ": key 'specimen.agglomerates': 1000000000 agglomerates (up to 57000000000 balls and "
                            "228000000000 bonds) need about "))
      << m;
  EXPECT_TRUE(has(m, " TiB of memory, more than the ")) << m;
  EXPECT_TRUE(has(m, "at most " + std::to_string(limit / per) + " agglomerates here")) << m;
  // The largest count that fits is accepted, one more is not (a limit of exactly 10 agglomerates).
  EXPECT_EQ(refusal(text_of(specimen("10")), "t.toml", {}, 10 * per), "accepted");
  m = refusal(text_of(specimen("11")), "t.toml", {}, 10 * per);
  EXPECT_TRUE(has(m, "at most 10 agglomerates here")) << m;
  // [[ball]] entries: refused at the first entry, before the balls are read.
  l = join({kMaterial, ball("[0.0, 0.0, 0.0]"), ball("[0.01, 0.0, 0.0]"), ball("[0.02, 0.0, 0.0]"), kStage});
  const std::uint64_t three = run_memory_bytes(3, 0);
  EXPECT_EQ(refusal(text_of(l), "t.toml", {}, three), "accepted");
  m = refusal(text_of(l), "t.toml", {}, three - 1);
  EXPECT_TRUE(starts(m, at(line_of(l, "[[ball]]")) + ": key 'ball': 3 [[ball]] entries need about ")) << m;
  // [import]: refused at the [import] table.
  const std::string path = scratch("two.csv", "x,y,z,r\n0,0,0,0.001\n0.005,0,0,0.001\n");
  l = join({kMaterial, {"[import]", "balls = \"two.csv\"", "material = \"glass\""}, kStage});
  m = refusal(text_of(l), path, {}, run_memory_bytes(2, 0) - 1);
  EXPECT_TRUE(has(m, ": key 'import': the imported 2 balls and 0 bonds need about ")) << m;
}

// Bytes the allocator hands out now (glibc: arena blocks in use plus mmapped blocks).
std::int64_t heap_in_use() {
  const struct mallinfo2 mi = mallinfo2();
  return std::int64_t(mi.uordblks + mi.hblkhd);
}

// run_memory_bytes bounds what a run really allocates: the SceneSpec, build_simulation and the
// first steps (pairs and contacts formed), measured with the allocator's own count, for a dense
// gas of balls in a box and for a bonded specimen; and it is not more than 4 times that, so the
// limit refuses no run that would fit in a quarter of the memory.
TEST(EdgeCases, MemoryEstimateBoundsWhatARunAllocates) {
  struct Case {
    const char* name;
    std::int64_t used;
    std::uint64_t balls, bonds;
  };
  std::vector<Case> cases;
  // The heap a scene holds after building it and stepping it 20 times.
  auto measure = [&](const char* name, const SceneSpec& spec) {
    const std::int64_t before = heap_in_use();
    Simulation sim = build_simulation(spec);
    for (int k = 0; k < 20; ++k) {
      update_neighbors(sim);
      compute_forces(sim);
      advance(sim);
    }
    cases.push_back({name, heap_in_use() - before, sim.scene.size(), sim.scene.bonds.size()});
  };
  measure("gas", test::gas_in_box(12, 1.0e-3, 0.5, 0.3, 0.0, 1.0e-6, 20));
  measure("specimen", test::small_specimen_spec(20, 0.03 * std::cbrt(20.0 / 562.0), true));
  for (const Case& c : cases) {
    const double estimate = double(run_memory_bytes(c.balls, c.bonds));
    EXPECT_GE(estimate, double(c.used)) << c.name << ": " << c.balls << " balls, " << c.bonds << " bonds";
    EXPECT_LE(estimate, 4.0 * double(c.used)) << c.name << ": " << c.balls << " balls, " << c.bonds << " bonds";
    std::printf("%s: %llu balls, %llu bonds: %lld B allocated, %.0f B estimated (%.2fx)\n", c.name,
                (unsigned long long)c.balls, (unsigned long long)c.bonds, (long long)c.used, estimate,
                estimate / double(c.used));
  }
}

}  // namespace
}  // namespace crumble
