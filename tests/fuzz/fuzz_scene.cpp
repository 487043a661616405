// libFuzzer target over the strict scene reader and the --set parser. Every input
// must either be refused with a SceneError or give a SceneSpec that holds what the engine
// trusts it to (scene_spec.hpp); any other exception escaping (libFuzzer reports the
// std::terminate as a deadly signal), a broken invariant (abort), a crash, a hang or a
// sanitizer report is a bug. Input layout: the scene text, then up to kMaxSets --set strings,
// each after a NUL byte (TOML text cannot contain NUL, so the split loses nothing a scene
// could hold).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "io/scene_toml.hpp"

namespace crumble {
namespace {

constexpr std::size_t kMaxSets = 4;  // the CLI takes any number; a few cover their interplay

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_scene: accepted a scene that breaks: %s\n", what);
  std::abort();
}

bool finite(const Array3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
template <class T>
bool index_in(int i, const std::vector<T>& v) { return i >= 0 && std::size_t(i) < v.size(); }

// What build_simulation and run_stages take for granted of a SceneSpec.
void check_accepted(const SceneSpec& s) {
  require(!s.stages.empty(), "at least one stage");
  require(!s.balls.empty() || s.specimen, "balls or a specimen");
  require(s.specimen.has_value() == s.box_walls.has_value(), "[walls] exactly with [specimen]");
  require(!s.run.dt || (std::isfinite(*s.run.dt) && *s.run.dt > 0), "run.dt finite and > 0");
  require(s.run.dt_safety > 0 && s.run.dt_safety <= 1, "dt_safety in (0, 1]");
  require(s.run.local_damping >= 0 && s.run.local_damping < 1, "local_damping in [0, 1)");
  require(finite(s.run.gravity), "finite gravity");
  for (const MaterialSpec& m : s.materials) {
    require(m.density > 0 && m.friction >= 0 && std::isfinite(m.density) && std::isfinite(m.friction),
            "material values finite and in range");
    require(m.contact == s.materials[0].contact, "one contact law per scene");
    if (m.contact == ContactLawSpec::linear)
      require(m.kn > 0 && m.ks > 0 && std::isfinite(m.kn) && std::isfinite(m.ks), "linear stiffnesses finite and > 0");
    else
      require(m.young_modulus > 0 && std::isfinite(m.young_modulus) && m.poisson_ratio >= 0 && m.poisson_ratio < 0.5,
              "Hertz-Mindlin constants finite and in range");
    require(!m.restitution || (*m.restitution > 0 && *m.restitution <= 1), "restitution in (0, 1]");
    require(!m.no_tension || m.restitution, "no_tension only with restitution");
  }
  if (!s.materials.empty() && s.materials[0].contact == ContactLawSpec::hertz_mindlin)
    require(s.run.dt && !s.specimen, "Hertz-Mindlin: run.dt given, no specimen");
  for (const BallSpec& b : s.balls) {
    require(index_in(b.material, s.materials), "ball material index");
    require(std::isfinite(b.radius) && b.radius > 0, "ball radius finite and > 0");
    require(finite(b.position) && finite(b.velocity) && finite(b.angular_velocity) && finite(b.force) &&
                finite(b.moment),
            "ball vectors finite");
  }
  for (std::size_t i = 1; i < s.balls.size() && i < 64; ++i)  // pairs of the first 64 balls
    for (std::size_t j = 0; j < i; ++j) require(s.balls[i].position != s.balls[j].position, "distinct centres");
  for (const BondSpec& b : s.bonds) {
    require(b.i >= 0 && b.i < b.j && std::size_t(b.j) < s.balls.size(), "bond 0 <= i < j < N");
    require(index_in(b.material, s.bond_materials), "bond material index");
  }
  for (const WallSpec& w : s.walls) {
    const double n = std::sqrt(w.normal[0] * w.normal[0] + w.normal[1] * w.normal[1] + w.normal[2] * w.normal[2]);
    require(std::abs(n - 1.0) < 1e-12, "unit wall normal");  // normalised: a few ulps off at most
    require(finite(w.point) && finite(w.velocity), "wall vectors finite");
    require(!w.restitution || (*w.restitution > 0 && *w.restitution <= 1), "wall restitution in (0, 1]");
    if (!s.materials.empty() && s.materials[0].contact == ContactLawSpec::hertz_mindlin)
      require(w.young_modulus > 0 && w.poisson_ratio >= 0 && w.poisson_ratio < 0.5,
              "wall elastic constants in range (E = inf: rigid)");
  }
  if (s.specimen) {
    const SpecimenSpec& sp = *s.specimen;
    require(index_in(sp.ball_material, s.materials) && index_in(sp.bond_material, s.bond_materials),
            "specimen material indices");
    require(sp.agglomerates >= 1 && sp.void_ratio > 0 && finite(sp.box) && sp.box[0] > 0 && sp.box[1] > 0 &&
                sp.box[2] > 0,
            "specimen values in range");
    require(sp.psd.diameter.size() >= 2 && sp.psd.passing.size() == sp.psd.diameter.size(), "psd sizes");
  }
  for (const StageSpec& st : s.stages) {
    if (st.kind == StageKind::free)
      require(st.duration.has_value() != st.steps.has_value(), "a free stage has duration or steps");
    else
      require(s.specimen.has_value(), "servo stages only with a specimen");
  }
  require(s.output.history_every >= 1, "history_every >= 1");
}

}  // namespace
}  // namespace crumble

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts(1);
  for (char c : input) {
    if (c == '\0' && parts.size() <= crumble::kMaxSets)
      parts.emplace_back();
    else
      parts.back().push_back(c);
  }
  const std::vector<std::string> sets(parts.begin() + 1, parts.end());
  // A path in a folder that does not exist: relative [import] paths resolve to missing files,
  // so the run reads no file of the working directory.
  try {
    crumble::check_accepted(crumble::read_scene_text(parts[0], "/nonexistent-fuzz-dir/fuzz.toml", sets));
  } catch (const crumble::SceneError&) {
  }
  return 0;
}
