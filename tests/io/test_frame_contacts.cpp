// The contact network of a frame (`[output] frame_contacts`): the file lists exactly the
// touching ball-ball pairs, at the frame's ball centres, with the normal force of the linear law
// (MODEL section 2: Fn = Kn (r_i + r_j - |x_j - x_i|), Kn the two balls' stiffnesses in series,
// at the centres of the last force evaluation: a frame is written after the step, whose leapfrog
// moved the centres on by v dt, MODEL section 1)
// and shear forces within the Coulomb limit; contacts.pvd lists every frame's file, also after a
// resume.
#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <fstream>
#include <set>
#include <utility>

#include "engine/scene_build.hpp"
#include "io/scene_frames.hpp"
#include "protocol/measure.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;

namespace {

vtkSmartPointer<vtkPolyData> read(const std::string& path) {
  vtkNew<vtkXMLPolyDataReader> r;
  r->SetFileName(path.c_str());
  r->Update();
  return r->GetOutput();
}

// A specimen pressed together: the agglomerates pushed towards the centre so they touch.
Simulation pressed_specimen(std::optional<double> restitution = std::nullopt) {
  SceneSpec spec = test::small_specimen_spec(12, 8.33e-3, true);
  spec.materials[0].restitution = restitution;
  Simulation sim = build_simulation(spec);
  const Vec3 centre = Vec3::Constant(0.5 * 8.33e-3);
  for (std::size_t a = 0; a < sim.scene.size(); ++a) sim.scene.v[a] = 2.0 * (centre - sim.scene.x[a]);
  for (int n = 0; n < 400; ++n) step(sim);
  return sim;
}

}  // namespace

TEST(FrameContacts, ListTheTouchingPairsWithTheLinearLawsForces) {
  Simulation sim = pressed_specimen();
  const Scene& s = sim.scene;
  std::set<std::pair<Index, Index>> touching;
  for (const Pair& p : s.pairs)
    if (p.state.active) touching.emplace(p.i, p.j);
  ASSERT_GT(touching.size(), 50u);  // enough contacts for the checks to mean something

  const std::string dir = CRUMBLE_BINARY_DIR "/test_frame_contacts_out";
  std::filesystem::remove_all(dir);
  FrameSeries frames(dir, true);
  frames.write(s, scene_fragments(s));
  const auto pd = read(dir + "/frames/contacts_" + std::string(frame_file_name(s.step)).substr(6));
  const vtkIdType n = pd->GetNumberOfCells();
  ASSERT_EQ(std::size_t(n), touching.size());
  vtkDataArray* bi = pd->GetCellData()->GetArray("ball_i");
  vtkDataArray* bj = pd->GetCellData()->GetArray("ball_j");
  vtkDataArray* Fn = pd->GetCellData()->GetArray("normal_force");
  vtkDataArray* Fs = pd->GetCellData()->GetArray("shear_force");
  vtkDataArray* sliding = pd->GetCellData()->GetArray("sliding");
  vtkDataArray* same = pd->GetCellData()->GetArray("same_agglomerate");
  vtkDataArray* point_Fn = pd->GetPointData()->GetArray("normal_force");
  ASSERT_TRUE(bi && bj && Fn && Fs && sliding && same && point_Fn);
  int sliding_count = 0, across = 0;
  for (vtkIdType k = 0; k < n; ++k) {
    const Index i = Index(bi->GetTuple1(k)), j = Index(bj->GetTuple1(k));
    EXPECT_TRUE(touching.contains({i, j})) << i << " " << j;
    double xi[3], xj[3];
    pd->GetPoint(2 * k, xi);
    pd->GetPoint(2 * k + 1, xj);
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(xi[a], s.x[std::size_t(i)][a]);  // centres stored as doubles: exact
      EXPECT_EQ(xj[a], s.x[std::size_t(j)][a]);
    }
    const double kn_i = s.kn[std::size_t(i)], kn_j = s.kn[std::size_t(j)];
    const double Kn = kn_i * kn_j / (kn_i + kn_j);  // N/m, in series
    const Vec3 at_force_i = s.x[std::size_t(i)] - s.v[std::size_t(i)] * s.dt;  // m
    const Vec3 at_force_j = s.x[std::size_t(j)] - s.v[std::size_t(j)] * s.dt;
    const double gap = (at_force_j - at_force_i).norm();
    const double overlap = s.r[std::size_t(i)] + s.r[std::size_t(j)] - gap;  // m
    // 1e-9: the overlap is a difference of lengths ~1e3 times larger, so rounding of the
    // centre distance (and of undoing x += v dt) reaches ~1e-12 of it; the force of another
    // step or pair is off by 1e-3 or more here (the balls move fast).
    EXPECT_NEAR(Fn->GetTuple1(k), Kn * overlap, 1e-9 * Kn * overlap) << "contact " << k;
    EXPECT_EQ(point_Fn->GetTuple1(2 * k), Fn->GetTuple1(k));
    EXPECT_EQ(point_Fn->GetTuple1(2 * k + 1), Fn->GetTuple1(k));
    const double mu = s.stage_friction >= 0.0 ? s.stage_friction
                                              : std::min(s.mu[std::size_t(i)], s.mu[std::size_t(j)]);
    // 1e-9: the slip rescaling leaves |Fs| within a few ulp of mu Fn.
    EXPECT_LE(Fs->GetTuple1(k), mu * Fn->GetTuple1(k) * (1.0 + 1e-9));
    if (sliding->GetTuple1(k) == 1.0) {
      ++sliding_count;
      EXPECT_GE(Fs->GetTuple1(k), mu * Fn->GetTuple1(k) * (1.0 - 1e-9));
    }
    const bool same_agglomerate = s.agglomerate[std::size_t(i)] == s.agglomerate[std::size_t(j)];
    EXPECT_EQ(same->GetTuple1(k), same_agglomerate ? 1.0 : 0.0);
    across += !same_agglomerate;
  }
  EXPECT_GT(across, 0);  // the pressed agglomerates touch each other, not only themselves
  std::printf("%lld contacts, %d across agglomerates, %d sliding\n", (long long)n, across,
              sliding_count);
}

// A resumed series lists the contacts files of the frames written before it; frames written
// without contacts are not listed.
TEST(FrameContacts, CollectionListsEveryFrameAlsoAfterAResume) {
  Simulation sim = pressed_specimen();
  const std::string dir = CRUMBLE_BINARY_DIR "/test_frame_contacts_resume";
  std::filesystem::remove_all(dir);
  std::vector<std::pair<double, std::string>> listed, walls;
  {
    FrameSeries plain(dir, false);
    plain.write(sim.scene, scene_fragments(sim.scene));
    step(sim);
    listed = plain.frames();
  }
  {
    FrameSeries with(dir, true, listed);
    with.write(sim.scene, scene_fragments(sim.scene));
    step(sim);
    listed = with.frames();
  }
  FrameSeries resumed(dir, true, listed);
  resumed.write(sim.scene, scene_fragments(sim.scene));
  std::ifstream in(dir + "/contacts.pvd");
  const std::string pvd((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto first = frame_file_name(sim.scene.step - 2).substr(6);
  const auto second = frame_file_name(sim.scene.step - 1).substr(6);
  const auto third = frame_file_name(sim.scene.step).substr(6);
  EXPECT_EQ(pvd.find("contacts_" + first), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("contacts_" + second), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("contacts_" + third), std::string::npos) << pvd;
}

// Inconsistent input is refused, naming what is wrong, and writes no file.
TEST(FrameContacts, BadInputIsNamed) {
  const std::vector<Vec3> x = {Vec3::Zero(), Vec3(1e-3, 0.0, 0.0)};
  ContactFrameData c;
  c.x = &x;
  c.i = {0};
  c.j = {1};
  c.normal_force = {1.0};
  c.shear_force = {0.0};
  c.sliding = {0};
  const std::string path = CRUMBLE_BINARY_DIR "/test_frame_contacts_bad.vtp";
  std::filesystem::remove(path);
  auto message = [&] {
    try {
      write_contacts_vtp(path, c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message().find("same_agglomerate has 0 entries"), std::string::npos) << message();
  c.same_agglomerate = {0};
  c.j = {2};
  EXPECT_NE(message().find("contact 0 joins balls 0 and 2 of 2"), std::string::npos) << message();
  EXPECT_FALSE(std::filesystem::exists(path));
  c.j = {1};
  EXPECT_EQ(message(), "(no error)");
  EXPECT_TRUE(std::filesystem::exists(path));
}

// With dashpots the network carries the forces the balls feel, spring plus dashpot (MODEL (63)),
// and the whole tangential force stays within the Coulomb limit of that normal force.
TEST(FrameContacts, WithDashpotsTheForcesIncludeThem) {
  Simulation sim = pressed_specimen(0.3);
  const Scene& s = sim.scene;
  ASSERT_FALSE(s.pair_extra.empty());
  const std::string dir = CRUMBLE_BINARY_DIR "/test_frame_contacts_dashpots";
  std::filesystem::remove_all(dir);
  FrameSeries frames(dir, true);
  frames.write(s, scene_fragments(s));
  const auto pd = read(dir + "/frames/contacts_" + std::string(frame_file_name(s.step)).substr(6));
  vtkDataArray* bi = pd->GetCellData()->GetArray("ball_i");
  vtkDataArray* bj = pd->GetCellData()->GetArray("ball_j");
  vtkDataArray* Fn = pd->GetCellData()->GetArray("normal_force");
  vtkDataArray* Fs = pd->GetCellData()->GetArray("shear_force");
  ASSERT_TRUE(bi && bj && Fn && Fs);
  int damped = 0;
  for (vtkIdType k = 0; k < pd->GetNumberOfCells(); ++k) {
    const Index i = Index(bi->GetTuple1(k)), j = Index(bj->GetTuple1(k));
    std::size_t q = 0;
    while (s.pairs[q].i != i || s.pairs[q].j != j) ++q;
    const ContactExtra& x = s.pair_extra[q];
    EXPECT_EQ(Fn->GetTuple1(k), s.pairs[q].state.Fn + x.Fdn);
    EXPECT_EQ(Fs->GetTuple1(k), (s.pairs[q].state.Fs + x.Fds).norm());
    // 1e-9: the cut of the shear dashpot leaves the sum within rounding of the limit.
    EXPECT_LE(Fs->GetTuple1(k), s.pairs[q].law.mu * std::max(0.0, Fn->GetTuple1(k)) * (1.0 + 1e-9) + 1e-300);
    damped += x.Fdn != 0.0;
  }
  EXPECT_GT(damped, 0);  // the dashpots act on these fast contacts
}
