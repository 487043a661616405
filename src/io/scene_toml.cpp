// scene_toml: the schema of scene files and --set. Each table is read through a
// toml_access::Section that knows the table's full list of keys; [import] loads its CSV files
// through csv_import. Message format: see scene_toml.hpp.
#include "io/scene_toml.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <string_view>
#include <utility>

#include <unistd.h>

#include "core/number_text.hpp"
#include "io/csv_import.hpp"
#include "io/toml_access.hpp"

namespace crumble {
namespace {

using namespace toml_access;

const Keys kTopKeys = {"run",      "material", "bond_material", "ball",   "bond",  "wall",
                       "specimen", "walls",    "stage",         "output", "import"};
// Top-level arrays of tables, whose entries --set addresses by name.
const Keys kNamedArrays = {"material", "bond_material", "ball", "bond", "wall", "stage"};
const Keys kBallKeys = {"material", "position", "radius", "velocity",
                        "angular_velocity", "fixed", "force", "moment"};
const Keys kWallKeys = {"name", "point", "normal", "velocity", "kn", "ks", "young_modulus", "poisson_ratio",
                        "friction", "restitution", "no_tension"};
// Poisson's ratio of an isotropic elastic solid whose bulk modulus stays positive: [0, 0.5).
constexpr Range kPoisson{0, 0.5, false, true};
const Keys kStageKeys = {"name", "kind", "duration", "steps", "confining_stress", "friction",
                         "intra_friction", "stress_tolerance", "unbalanced_ratio", "max_steps",
                         "platen_velocity", "axial_strain", "servo_gain", "servo_max_speed",
                         "unbreakable_bonds", "local_damping"};
const Keys kFreeKeys = {"name", "kind", "duration", "steps", "unbreakable_bonds", "local_damping"};
const Keys kIsotropicKeys = {"name", "kind", "confining_stress", "friction", "intra_friction",
                             "stress_tolerance", "unbalanced_ratio", "max_steps", "servo_gain",
                             "servo_max_speed", "unbreakable_bonds", "local_damping"};
const Keys kTriaxialKeys = {"name", "kind", "confining_stress", "friction", "intra_friction",
                            "platen_velocity", "axial_strain", "servo_gain", "servo_max_speed",
                            "max_steps", "unbreakable_bonds", "local_damping"};

bool is_named_array(std::string_view k) {
  return std::find(kNamedArrays.begin(), kNamedArrays.end(), k) != kNamedArrays.end();
}

class SceneReader {
 public:
  SceneReader(const std::string& file, std::uint64_t memory_limit) : file_(file), memory_limit_(memory_limit) {
    spec_.path = file;
  }

  SceneSpec read(const toml::table& root_table) {
    const Section root(root_table, file_, kTopKeys, "");
    const std::pair<const char*, const char*> sources[] = {
        {"ball", "[[ball]] entries"}, {"bond", "[[bond]] entries"}, {"specimen", "[specimen]"}};
    if (const toml::node* n = root.find("import"))
      for (const auto& [k, what] : sources)
        if (root.find(k))
          root.fail_at(*n, "import", std::string("[import] given together with ") + what,
                       "one source of balls: [import], [[ball]] entries or a [specimen]");
    if (root.find("specimen")) {
      if (const toml::node* n = root.find("ball"))
        root.fail_at(*n, "ball", "[[ball]] and [specimen] are mutually exclusive",
                     "either explicit [[ball]] entries or a generated [specimen], not both");
      if (const toml::node* n = root.find("wall"))
        root.fail_at(*n, "wall", "[[wall]] given together with [specimen], which makes its own six walls",
                     "[walls] (kn, ks, friction of the six box walls) with [specimen]");
    }
    read_run(root.sub_table("run"));
    read_materials(root);
    read_balls(root);
    read_bonds(root);
    read_import(root);
    read_walls(root);
    check_wall_sides(root);
    read_specimen(root);
    read_stages(root);
    read_output(root.sub_table("output"));
    check_hertz_mindlin(root);
    if (spec_.balls.empty() && !spec_.specimen)
      fail(root.at(), "ball", "the scene has no balls", "[[ball]] entries, [import] or a [specimen]");
    return std::move(spec_);
  }

 private:
  void read_run(const toml::table* t) {
    if (!t) return;
    const Section s(*t, file_, {"dt", "dt_safety", "seed", "gravity", "local_damping", "neighbor_skin",
                                "density_scaling"}, "run");
    RunSpec& r = spec_.run;
    r.dt = s.opt_number("dt", kPositive);
    r.dt_safety = s.number("dt_safety", kUpperUnit, r.dt_safety);
    r.seed = static_cast<std::uint64_t>(s.integer("seed", 0, INT64_MAX, static_cast<std::int64_t>(r.seed)));
    r.gravity = s.vec3("gravity", r.gravity);
    r.local_damping = s.number("local_damping", kLowerUnit, r.local_damping);
    r.neighbor_skin = s.number("neighbor_skin", Range{0, 2, true, false}, r.neighbor_skin);
    r.density_scaling = s.number("density_scaling", kAtLeastOne, r.density_scaling);
  }

  void read_materials(const Section& root) {
    const auto materials = root.table_array("material");
    for (std::size_t k = 0; k < materials.size(); ++k) {
      const Section s(*materials[k], file_,
                      {"name", "density", "contact", "kn", "ks", "young_modulus", "poisson_ratio", "friction",
                       "restitution", "no_tension"},
                      "material", int(k));
      MaterialSpec m;
      m.name = *s.name(spec_.materials, true);
      m.density = s.number("density", kPositive);
      const std::string law = s.opt_text("contact", {"linear", "hertz_mindlin"}).value_or("linear");
      m.contact = law == "hertz_mindlin" ? ContactLawSpec::hertz_mindlin : ContactLawSpec::linear;
      // Every pair of materials may touch, and a pair takes one law: one law per scene.
      if (k > 0 && m.contact != spec_.materials[0].contact) {
        const toml::node* n = s.find("contact");
        fail(n ? where(*n, file_) : s.at(), s.key("contact"),
             "'" + law + "' while material '" + spec_.materials[0].name + "' uses the other law",
             "the same contact law for every material of the scene");
      }
      // The keys of the other law are refused rather than ignored.
      const Keys hertz_keys = {"young_modulus", "poisson_ratio"}, linear_keys = {"kn", "ks"};
      for (std::string_view other : m.contact == ContactLawSpec::hertz_mindlin ? linear_keys : hertz_keys)
        if (const toml::node* n = s.find(other))
          s.fail_at(*n, other, "given for a material with contact = '" + law + "'",
                    m.contact == ContactLawSpec::hertz_mindlin ? "young_modulus and poisson_ratio (Hertz-Mindlin)"
                                                               : "kn and ks (linear); young_modulus and "
                                                                 "poisson_ratio with contact = 'hertz_mindlin'");
      if (m.contact == ContactLawSpec::linear) {
        m.kn = s.number("kn", kPositive);
        m.ks = s.number("ks", kPositive);
      } else {
        m.young_modulus = s.number("young_modulus", kPositive);
        m.poisson_ratio = s.number("poisson_ratio", kPoisson);
      }
      m.friction = s.number("friction", kNonNegative);
      m.restitution = s.opt_number("restitution", kUpperUnit);
      if (const toml::node* n = s.find("no_tension"); n && !m.restitution)
        s.fail_at(*n, "no_tension", "given without restitution (no dashpot to limit)", "only together with restitution");
      m.no_tension = s.boolean("no_tension", m.no_tension);
      spec_.materials.push_back(m);
    }
    const auto bond_materials = root.table_array("bond_material");
    for (std::size_t k = 0; k < bond_materials.size(); ++k) {
      const Section s(*bond_materials[k], file_,
                      {"name", "kn", "ks", "normal_strength", "shear_strength", "radius_factor", "breakable"},
                      "bond_material", int(k));
      BondMaterialSpec m;
      m.name = *s.name(spec_.bond_materials, true);
      m.kn = s.number("kn", kPositive);
      m.ks = s.number("ks", kPositive);
      m.normal_strength = s.number("normal_strength", kPositive);
      m.shear_strength = s.number("shear_strength", kPositive);
      m.radius_factor = s.number("radius_factor", kUpperUnit, m.radius_factor);
      m.breakable = s.boolean("breakable", m.breakable);
      spec_.bond_materials.push_back(m);
    }
  }

  void read_balls(const Section& root) {
    const auto balls = root.table_array("ball");
    if (!balls.empty())
      check_memory(*root.find("ball"), "ball", balls.size(), root.table_array("bond").size(),
                   std::to_string(balls.size()) + " [[ball]] entries");
    for (std::size_t k = 0; k < balls.size(); ++k) {
      const Section s(*balls[k], file_, kBallKeys, "ball", int(k));
      BallSpec b;
      b.material = s.lookup("material", spec_.materials, "material");
      b.position = s.vec3("position");
      b.radius = s.number("radius", kPositive);
      b.velocity = s.vec3("velocity", Array3{});
      b.angular_velocity = s.vec3("angular_velocity", Array3{});
      b.force = s.vec3("force", Array3{});
      b.moment = s.vec3("moment", Array3{});
      if (const toml::node* n = s.find("fixed"))  // true, false, "translation" or "rotation"
        b.fixed = n->is_boolean() ? (n->as_boolean()->get() ? Fixity::both : Fixity::none)
                  : s.text("fixed", {"translation", "rotation"}) == "translation" ? Fixity::translation
                                                                                  : Fixity::rotation;
      b.line = s.line();
      spec_.balls.push_back(b);
    }
    check_overlaps(balls);
  }

  // Balls may overlap by at most 10% of the smaller radius: more is almost surely a typo in a
  // position, and would start the run with a large stored energy. Reported: the first pair by (i, j).
  void check_overlaps(const std::vector<const toml::table*>& tables) const {
    const std::optional<BallOverlap> o = first_excess_overlap(spec_.balls, 0.1);
    if (!o) return;
    const double r_min = std::min(spec_.balls[o->i].radius, spec_.balls[o->j].radius);
    const Section s(*tables[o->j], file_, kBallKeys, "ball", int(o->j));
    if (spec_.balls[o->i].position == spec_.balls[o->j].position)
      s.fail_at(*s.find("position"), "position",
                "the same centre as ball " + std::to_string(o->i) + " (line " +
                    std::to_string(spec_.balls[o->i].line) +
                    "): their contact normal d/|d| is undefined",
                "distinct centres, two balls overlapping by at most 10% of the smaller radius");
    s.fail_at(*s.find("position"), "position",
              "overlaps ball " + std::to_string(o->i) + " by " + short_text(o->overlap) + " m, " +
                  short_text(100 * o->overlap / r_min) + "% of the smaller radius",
              "an overlap of at most 10% of the smaller radius");
  }

  // [import]: balls and bonds from CSV files, paths relative to the scene file's folder.
  void read_import(const Section& root) {
    const toml::table* t = root.sub_table("import");
    if (!t) return;
    const Section s(*t, file_, {"balls", "bonds", "material", "bond_material", "box", "max_overlap"}, "import");
    ImportSpec im;
    im.material = s.lookup("material", spec_.materials, "material");
    im.balls = s.file_path("balls");
    // A fraction of the smaller radius: 10% by default; a packing of overlapping agglomerates,
    // as [specimen] generates (up to 1.9 r in the oracle's triaxial specimens), needs more; below 2, so no two balls
    // share a centre.
    constexpr Range kOverlap{0, 2, false, true};
    spec_.balls = read_balls_csv(im.balls, im.material, s.number("max_overlap", kOverlap, 0.1));
    if (s.find("box")) {
      im.box = s.vec3("box", std::nullopt, kPositive);
      if (const toml::node* n = root.find("wall"))
        root.fail_at(*n, "wall", "[[wall]] given together with an [import] box, which makes its own six walls",
                     "[walls] (kn, ks, friction of the six box walls) with the box");
      for (const BallSpec& b : spec_.balls)
        for (int a = 0; a < 3; ++a)
          if (!(b.position[a] > 0.0 && b.position[a] < (*im.box)[a]))
            s.fail_at(*s.find("box"), "box",
                      "the ball of " + im.balls + " line " + std::to_string(b.line) + " has its centre outside the box",
                      "edge lengths (m) of a box from the origin holding every ball's centre");
    }
    if (const toml::node* n = s.find("bond_material"); n && !s.find("bonds"))
      s.fail_at(*n, "bond_material", "given without a bonds file", "only together with bonds");
    if (s.find("bonds")) {
      im.bonds = s.file_path("bonds");
      im.bond_material = s.lookup("bond_material", spec_.bond_materials, "bond_material");
      spec_.bonds = read_bonds_csv(im.bonds, spec_.balls.size(), im.bond_material);
    }
    check_memory(*root.find("import"), "import", spec_.balls.size(), spec_.bonds.size(),
                 "the imported " + std::to_string(spec_.balls.size()) + " balls and " +
                     std::to_string(spec_.bonds.size()) + " bonds");
    spec_.import = im;
  }

  void read_bonds(const Section& root) {
    const auto bonds = root.table_array("bond");
    std::map<std::pair<int, int>, int> seen;  // ball pair -> line of its bond
    const std::int64_t n_balls = static_cast<std::int64_t>(spec_.balls.size());
    for (std::size_t k = 0; k < bonds.size(); ++k) {
      const Section s(*bonds[k], file_, {"balls", "material"}, "bond", int(k));
      const std::string allowed =
          "[i, j], two different 0-based ball indices below " + std::to_string(n_balls);
      const toml::node* n = s.find("balls");
      if (!n) s.fail_missing("balls", allowed);
      if (n_balls < 2)
        s.fail_at(*n, "balls", "fewer than 2 [[ball]] entries to bond",
                  "[[bond]] between explicit [[ball]] entries");
      const toml::array* a = n->as_array();
      if (!a || a->size() != 2) s.fail_at(*n, "balls", "expected an array of 2 integers", allowed);
      const auto i = s.to_integer(*a->get(0), "balls", 0, n_balls - 1, "element 0: ");
      const auto j = s.to_integer(*a->get(1), "balls", 0, n_balls - 1, "element 1: ");
      if (i == j) s.fail_at(*n, "balls", "both ends are ball " + std::to_string(i), allowed);
      BondSpec bond{int(std::min(i, j)), int(std::max(i, j)), -1, s.line()};
      const auto [it, fresh] = seen.emplace(std::pair{bond.i, bond.j}, bond.line);
      if (!fresh)
        s.fail_at(*n, "balls", "duplicate of the bond at line " + std::to_string(it->second),
                  "one bond per pair of balls");
      bond.material = s.lookup("material", spec_.bond_materials, "bond_material");
      spec_.bonds.push_back(bond);
    }
  }

  // What a Hertz-Mindlin scene cannot have: its stiffness depends on the overlap, so no critical
  // time step follows from the scene (run.dt is required), and the generated specimen's box
  // walls and the servo stages that need them set their stiffnesses and gains from linear
  // stiffnesses (a servo stage needs the specimen's walls, so refusing the specimen is enough).
  void check_hertz_mindlin(const Section& root) const {
    if (spec_.materials.empty() || spec_.materials[0].contact != ContactLawSpec::hertz_mindlin) return;
    if (!spec_.run.dt)
      fail(root.at(), "run.dt",
           "required with contact = 'hertz_mindlin': the contact stiffness grows with the overlap, so no "
           "critical time step follows from the scene",
           "a time step in s (> 0), a small fraction of the contact duration (for example 1/100 of it)");
    if (spec_.specimen)
      fail(root.at(), "specimen",
           "a generated [specimen] with contact = 'hertz_mindlin' (its box walls and servo stages use linear stiffnesses)",
           "[[ball]] entries or [import] with Hertz-Mindlin materials");
    if (spec_.import && spec_.import->box)
      fail(root.at(), "import.box",
           "an [import] box with contact = 'hertz_mindlin' (its box walls and servo stages use linear stiffnesses)",
           "[import] without box, with [[wall]] entries");
  }

  void read_walls(const Section& root) {
    const auto walls = root.table_array("wall");
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const Section s(*walls[k], file_, kWallKeys, "wall", int(k));
      WallSpec w;
      w.name = s.name(spec_.walls, false).value_or("");
      w.point = s.vec3("point");
      w.normal = s.vec3("normal");
      // Scaled by its largest component first, so that neither squaring 1e200 overflows nor
      // squaring 1e-200 underflows: the length of the scaled vector is in [1, sqrt(3)].
      const double big = std::max({std::abs(w.normal[0]), std::abs(w.normal[1]), std::abs(w.normal[2])});
      if (!(big > 0))
        s.fail_at(*s.find("normal"), "normal", "zero-length normal", "a nonzero vector (it is normalised)");
      for (double& c : w.normal) c /= big;
      const double length =
          std::sqrt(w.normal[0] * w.normal[0] + w.normal[1] * w.normal[1] + w.normal[2] * w.normal[2]);
      for (double& c : w.normal) c /= length;
      w.velocity = s.vec3("velocity", Array3{});
      // A wall meets the scene's one contact law (read_materials): its stiffnesses, or its
      // elastic constants ("rigid": E = inf), and the keys of the other law are refused.
      const bool hertz = !spec_.materials.empty() && spec_.materials[0].contact == ContactLawSpec::hertz_mindlin;
      const Keys refused = hertz ? Keys{"kn", "ks"} : Keys{"young_modulus", "poisson_ratio"};
      for (std::string_view other : refused)
        if (const toml::node* n = s.find(other))
          s.fail_at(*n, other, "given while the materials use contact = '" +
                                   std::string(hertz ? "hertz_mindlin" : "linear") + "'",
                    hertz ? "young_modulus (Pa, or \"rigid\") and poisson_ratio" : "kn and ks");
      if (hertz) {
        const toml::node* E = s.find("young_modulus");
        if (E && E->is_string()) {
          if (E->as_string()->get() != "rigid")
            s.fail_at(*E, "young_modulus", "'" + E->as_string()->get() + "'", "a Young's modulus in Pa (> 0) or \"rigid\"");
          w.young_modulus = std::numeric_limits<double>::infinity();
        } else {
          w.young_modulus = s.number("young_modulus", kPositive);
        }
        w.poisson_ratio = s.number("poisson_ratio", kPoisson);
      } else {
        w.kn = s.number("kn", kPositive);
        w.ks = s.number("ks", kPositive);
      }
      w.friction = s.number("friction", kNonNegative);
      w.restitution = s.opt_number("restitution", kUpperUnit);
      if (const toml::node* n = s.find("no_tension"); n && !w.restitution)
        s.fail_at(*n, "no_tension", "given without restitution (no dashpot to limit)", "only together with restitution");
      w.no_tension = s.boolean("no_tension", w.no_tension);
      w.line = s.line();
      spec_.walls.push_back(w);
    }
  }

  void read_specimen(const Section& root) {
    const toml::table* t = root.sub_table("specimen");
    const toml::table* tw = root.sub_table("walls");
    if (!t) {
      if (spec_.import && spec_.import->box) {
        if (!tw)
          fail(where(*root.find("import"), file_), "walls", "required key is missing: an [import] box needs [walls]",
               "a [walls] table with kn, ks, friction");
        read_box_walls(*tw);
      } else if (tw) {
        root.fail_at(*root.find("walls"), "walls",
                     "[walls] sets the six box walls of a [specimen] or an [import] box, and there is none",
                     "[walls] only together with [specimen] or [import] box");
      }
      return;
    }
    const Section s(*t, file_, {"box", "agglomerates", "void_ratio", "psd", "ball_material", "bond_material",
                                "removed_fraction"}, "specimen");
    SpecimenSpec sp;
    sp.box = s.vec3("box", std::nullopt, kPositive);
    sp.agglomerates = int(s.integer("agglomerates", 1, INT_MAX));
    sp.void_ratio = s.number("void_ratio", kPositive);
    sp.psd = {{2.8e-3, 5.0e-3}, {0.0, 1.0}, PsdSpec::By::count};  // default: uniform by count (MODEL section 9)
    if (const toml::table* p = s.sub_table("psd")) sp.psd = read_psd(*p);
    sp.ball_material = s.lookup("ball_material", spec_.materials, "material");
    sp.bond_material = s.lookup("bond_material", spec_.bond_materials, "bond_material");
    sp.removed_fraction = s.number("removed_fraction", kLowerUnit, sp.removed_fraction);
    // Each agglomerate is at most the template's 57 balls and 228 bonds.
    const std::uint64_t n = std::uint64_t(sp.agglomerates), per = run_memory_bytes(57, 228);
    check_memory(*s.find("agglomerates"), "specimen.agglomerates", 57 * n, 228 * n,
                 std::to_string(n) + " agglomerates (up to " + std::to_string(57 * n) + " balls and " +
                     std::to_string(228 * n) + " bonds)",
                 ": at most " + std::to_string(memory_limit_ / per) + " agglomerates here");
    spec_.specimen = sp;
    if (!tw)
      fail(s.at(), "walls", "required key is missing: [specimen] needs [walls]",
           "a [walls] table with kn, ks, friction");
    read_box_walls(*tw);
  }

  void read_box_walls(const toml::table& tw) {
    const Section w(tw, file_, {"kn", "ks", "friction"}, "walls");
    spec_.box_walls = BoxWallsSpec{w.number("kn", kPositive), w.number("ks", kPositive),
                                   w.number("friction", kNonNegative)};
  }

  PsdSpec read_psd(const toml::table& t) const {
    const Section s(t, file_, {"diameter", "passing", "by"}, "specimen.psd");
    PsdSpec psd;
    psd.diameter = s.numbers("diameter", kPositive);
    const std::string d_rule = "at least 2 diameters (m, > 0), strictly increasing";
    if (psd.diameter.size() < 2)
      s.fail_at(*s.find("diameter"), "diameter", "has fewer than 2 entries", d_rule);
    for (std::size_t e = 1; e < psd.diameter.size(); ++e)
      if (!(psd.diameter[e] > psd.diameter[e - 1]))
        s.fail_at(*s.find("diameter"), "diameter",
                  "element " + std::to_string(e) + " is not above the one before", d_rule);
    psd.passing = s.numbers("passing", kClosedUnit);
    const std::string p_rule = "one fraction per diameter in [0, 1], non-decreasing, first 0 and last 1";
    const toml::node& pn = *s.find("passing");
    if (psd.passing.size() != psd.diameter.size())
      s.fail_at(pn, "passing", std::to_string(psd.passing.size()) + " entries for " +
                std::to_string(psd.diameter.size()) + " diameters", p_rule);
    for (std::size_t e = 1; e < psd.passing.size(); ++e)
      if (psd.passing[e] < psd.passing[e - 1])
        s.fail_at(pn, "passing", "element " + std::to_string(e) + " is below the one before", p_rule);
    if (psd.passing.front() != 0.0 || psd.passing.back() != 1.0)
      s.fail_at(pn, "passing", "does not run from 0 to 1", p_rule);
    psd.by = s.text("by", {"count", "mass"}) == "mass" ? PsdSpec::By::mass : PsdSpec::By::count;
    return psd;
  }

  void read_stages(const Section& root) {
    const auto stages = root.table_array("stage");
    const std::string one_stage = "at least one [[stage]] with name and kind";
    if (const toml::node* n = root.find("stage"); n && stages.empty())
      root.fail_at(*n, "stage", "an empty array: no stage to run", one_stage);
    if (stages.empty()) root.fail_missing("stage", one_stage);
    for (std::size_t k = 0; k < stages.size(); ++k) {
      // The keys of the stage's kind; with an invalid kind, all stage keys (the kind is refused below).
      const auto* kind_node = stages[k]->get_as<std::string>("kind");
      const std::string kind_name = kind_node ? kind_node->get() : "";
      const Keys& keys = kind_name == "free"        ? kFreeKeys
                         : kind_name == "isotropic" ? kIsotropicKeys
                         : kind_name == "triaxial"  ? kTriaxialKeys
                                                    : kStageKeys;
      const Section s(*stages[k], file_, keys, "stage", int(k), kStageKeys,
                      "not valid for kind '" + kind_name + "'");
      StageSpec st;
      st.name = *s.name(spec_.stages, true);
      st.line = s.line();
      const std::string kind = s.text("kind", {"free", "isotropic", "triaxial"});
      if (kind == "free") {
        st.kind = StageKind::free;
        st.duration = s.opt_number("duration", kPositive);
        st.steps = s.opt_integer("steps", 1);
        const std::string one = "exactly one of duration (s, > 0) and steps (an integer > 0)";
        if (st.duration && st.steps)
          s.fail_at(*s.find("steps"), "steps", "given together with duration", one);
        if (!st.duration && !st.steps) s.fail_missing("duration", one);
        st.unbreakable_bonds = s.boolean("unbreakable_bonds", false);
        st.local_damping = s.opt_number("local_damping", kLowerUnit);
        spec_.stages.push_back(st);
        continue;
      }
      st.kind = kind == "isotropic" ? StageKind::isotropic : StageKind::triaxial;
      if (!spec_.box_walls)
        s.fail_at(*s.find("kind"), "kind", "a servo stage needs the six box walls of a [specimen] or an [import] box",
                  "\"free\" for scenes with [[ball]] entries or [import] without box");
      st.confining_stress = s.number("confining_stress", kPositive);
      st.friction = s.opt_number("friction", kNonNegative);
      st.intra_friction = s.opt_number("intra_friction", kNonNegative);
      st.stress_tolerance = s.number("stress_tolerance", kOpenUnit, st.stress_tolerance);
      st.unbalanced_ratio = s.number("unbalanced_ratio", kOpenUnit, st.unbalanced_ratio);
      st.max_steps = s.integer("max_steps", 1, INT64_MAX, st.max_steps);
      st.platen_velocity = s.number("platen_velocity", kPositive, st.platen_velocity);
      st.axial_strain = s.number("axial_strain", kOpenUnit, st.axial_strain);
      st.servo_gain = s.number("servo_gain", kUpperUnit, st.servo_gain);
      // Shearing: the lateral walls must keep up with the dilating specimen, whose sides move at
      // up to about the platens' speed (measured on the default scene: 0.095 m/s at 0.05 m/s
      // platens); capped at 0.1 m/s they fell behind and sigma_3 strayed 4.7% from its target,
      // at 10x the platen speed it stays within 0.34% (README, "Speed and limits").
      const double cap = st.kind == StageKind::triaxial ? 10.0 * st.platen_velocity : st.servo_max_speed;
      st.servo_max_speed = s.number("servo_max_speed", kPositive, cap);
      st.unbreakable_bonds = s.boolean("unbreakable_bonds", false);
      st.local_damping = s.opt_number("local_damping", kLowerUnit);
      spec_.stages.push_back(st);
    }
  }

  // Refuses a scene whose run needs more than memory_limit_ bytes (run_memory_bytes for
  // `balls` and `bonds`), before any storage of that size exists. `what` names the counts,
  // `allowed` adds what would fit.
  void check_memory(const toml::node& n, const std::string& key, std::uint64_t balls, std::uint64_t bonds,
                    const std::string& what, const std::string& allowed = "") const {
    const std::uint64_t need = run_memory_bytes(balls, bonds);
    if (need <= memory_limit_) return;
    fail(where(n, file_), key,
         what + " need about " + bytes_text(need) + " of memory, more than the " + bytes_text(memory_limit_) +
             " available",
         "a run within the " + bytes_text(memory_limit_) + " of memory" + allowed);
  }

  // "12.3 GiB"
  static std::string bytes_text(std::uint64_t b) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double x = double(b);
    int u = 0;
    while (x >= 1024 && u < 6) x /= 1024, ++u;
    return short_text(x) + " " + units[u];
  }

  // Walls are rigid planes with an inward unit normal (MODEL section 0): a ball behind a
  // wall, or overlapping it by more than 10% of its radius (the limit between balls), would be
  // shot back by a huge contact force at the first step. A wall with every ball behind it has
  // its normal the wrong way round and is reported at its normal; otherwise the first ball (by
  // index) too deep is reported at its position ([[ball]]) or CSV line ([import]).
  void check_wall_sides(const Section& root) const {
    const auto ball_tables = root.table_array("ball");
    const auto wall_tables = root.table_array("wall");
    for (std::size_t k = 0; k < spec_.walls.size(); ++k) {
      const WallSpec& w = spec_.walls[k];
      const Section ws(*wall_tables[k], file_, kWallKeys, "wall", int(k));
      std::size_t behind = 0;
      std::optional<std::size_t> deep;  // the first ball too deep
      double deep_d = 0;                // m, its centre's signed distance from the plane
      for (std::size_t i = 0; i < spec_.balls.size(); ++i) {
        const BallSpec& b = spec_.balls[i];
        double d = 0;  // m, positive in front of the wall
        for (int e = 0; e < 3; ++e) d += (b.position[e] - w.point[e]) * w.normal[e];
        if (d < 0) ++behind;
        if (!deep && d - b.radius < -0.1 * b.radius) deep = i, deep_d = d;
      }
      if (!deep) continue;
      if (behind == spec_.balls.size())
        ws.fail_at(*ws.find("normal"), "normal",
                   "all " + std::to_string(behind) + " balls are behind the wall: its normal points out of the specimen",
                   "the inward normal, pointing from the wall towards the balls");
      const BallSpec& b = spec_.balls[*deep];
      const std::string wall = "wall " + (w.name.empty() ? std::to_string(k) : "'" + w.name + "'") + " (" +
                               where(*wall_tables[k], file_) + ")";
      const std::string problem =
          deep_d < 0 ? "the centre is " + short_text(-deep_d) + " m behind " + wall + ", outside the space the walls bound"
                     : "overlaps " + wall + " by " + short_text(b.radius - deep_d) + " m, " +
                           short_text(100 * (b.radius - deep_d) / b.radius) + "% of the radius";
      const std::string allowed = "a centre in front of every wall, overlapping it by at most 10% of the radius";
      if (spec_.import)
        throw SceneError(spec_.import->balls + ":" + std::to_string(b.line) + ": columns 'x', 'y', 'z', 'r': ball " +
                         std::to_string(*deep) + ": " + problem + "; allowed: " + allowed);
      const Section bs(*ball_tables[*deep], file_, kBallKeys, "ball", int(*deep));
      bs.fail_at(*bs.find("position"), "position", problem, allowed);
    }
  }

  void read_output(const toml::table* t) {
    if (!t) return;
    const Section s(*t, file_, {"history_every", "frames_every", "frames_every_strain", "frame_contacts",
                                "psd_at_strain", "checkpoint_every", "checkpoint_minutes", "energy",
                                "hardin_lower_size"}, "output");
    OutputSpec& o = spec_.output;
    o.history_every = s.integer("history_every", 1, INT64_MAX, o.history_every);
    o.frames_every = s.integer("frames_every", 0, INT64_MAX, o.frames_every);
    o.frames_every_strain = s.number("frames_every_strain", kNonNegative, o.frames_every_strain);
    o.frame_contacts = s.boolean("frame_contacts", o.frame_contacts);
    if (s.find("psd_at_strain")) o.psd_at_strain = s.numbers("psd_at_strain", kClosedUnit);
    for (std::size_t e = 1; e < o.psd_at_strain.size(); ++e)
      if (!(o.psd_at_strain[e] > o.psd_at_strain[e - 1]))
        s.fail_at(*s.find("psd_at_strain"), "psd_at_strain", "element " + std::to_string(e) +
                  " is not above the one before", "axial strains in [0, 1], strictly increasing");
    o.checkpoint_every = s.integer("checkpoint_every", 0, INT64_MAX, o.checkpoint_every);
    o.checkpoint_minutes = s.number("checkpoint_minutes", kNonNegative, o.checkpoint_minutes);
    o.energy = s.boolean("energy", o.energy);
    o.hardin_lower_size = s.number("hardin_lower_size", kPositive, o.hardin_lower_size);
  }

  const std::string& file_;
  std::uint64_t memory_limit_;  // bytes
  SceneSpec spec_;
};

// Applies one "--set KEY=VALUE" to the parsed document. The value is parsed with the
// source path "--set KEY", so every message about it names the override, not a file line.
void apply_override(toml::table& root, const std::string& arg) {
  const std::size_t eq = arg.find('=');
  std::string key = arg.substr(0, std::min(eq, arg.size()));
  while (!key.empty() && key.back() == ' ') key.pop_back();  // "KEY = VALUE" as one shell word
  const std::string at = "--set " + key;
  const std::string example = "e.g. --set stage.shear.friction=0.6";
  if (eq == std::string::npos) throw SceneError(at + ": expected KEY=VALUE, " + example);
  std::vector<std::string> path(1);
  for (char c : key) {
    if (c == '.')
      path.emplace_back();
    else
      path.back().push_back(c);
  }
  for (const auto& p : path)
    if (p.empty()) throw SceneError(at + ": KEY must be a dotted path of non-empty names, " + example);
  toml::table doc;
  const std::string value = arg.substr(eq + 1);
  try {
    doc = toml::parse(std::string_view("v = " + value), std::string_view(at));
  } catch (const toml::parse_error& e) {
    throw SceneError(at + ": value '" + value + "' is not a TOML value (" + std::string(e.description()) +
                     "); strings need quotes, e.g. by='\"mass\"'");
  }
  if (doc.size() != 1) throw SceneError(at + ": value '" + value + "' is more than one TOML value");

  toml::table* t = &root;
  std::string walked;  // the part of KEY resolved so far, for messages
  for (std::size_t s = 0; s + 1 < path.size(); ++s) {
    walked += (walked.empty() ? "" : ".") + path[s];
    toml::node* n = t->get(path[s]);
    if (t == &root && is_named_array(path[s])) {
      if (s + 2 >= path.size())
        throw SceneError(at + ": [[" + path[s] + "]] entries are addressed as " + path[s] + ".NAME.KEY");
      const std::string& name = path[++s];
      std::vector<std::string> names;
      toml::table* entry = nullptr;
      if (toml::array* a = n ? n->as_array() : nullptr)
        for (toml::node& e : *a)
          if (const auto entry_name = e.is_table() ? e.as_table()->get_as<std::string>("name") : nullptr) {
            if (entry_name->get() == name && !entry) entry = e.as_table();
            names.push_back("'" + entry_name->get() + "'");
          }
      if (!entry)
        throw SceneError(at + ": no [[" + path[s - 1] + "]] entry is named '" + name +
                         "'; names: " + join(names));
      walked += "." + name;
      t = entry;
    } else if (!n) {  // an absent optional table: insert it, with this override as its source
      toml::table made = toml::parse("t = {}", std::string_view(at));
      t = t->insert_or_assign(path[s], std::move(*made.get_as<toml::table>("t"))).first->second.as_table();
    } else if (n->is_table()) {
      t = n->as_table();
    } else {
      throw SceneError(at + ": '" + walked + "' is " + type_name(*n) + ", not a table");
    }
  }
  if (t == &root && is_named_array(path.back()))
    throw SceneError(at + ": [[" + path.back() + "]] entries are addressed as " + path.back() + ".NAME.KEY");
  doc.get("v")->visit([&](auto&& v) { t->insert_or_assign(path.back(), std::move(v)); });
}

}  // namespace

std::uint64_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) : UINT64_MAX;
}

std::uint64_t run_memory_bytes(std::uint64_t balls, std::uint64_t bonds) {
  // Per ball: the Scene's arrays (~300 B), its candidate pairs and wall pairs within the
  // Verlet skin (~100 B each), the neighbour grid and the SceneSpec's copy; per bond: Bond and
  // its state. test_edge_cases measures ~830 B per ball in a dense gas and ~200 B per bond in
  // a specimen; these round up to about twice that, so the estimate stays an upper bound.
  constexpr std::uint64_t kPerBall = 2048, kPerBond = 256;  // bytes
  const std::uint64_t cap = UINT64_MAX / 2;  // saturate instead of wrapping
  const std::uint64_t a = balls > cap / kPerBall ? cap : balls * kPerBall;
  const std::uint64_t b = bonds > cap / kPerBond ? cap : bonds * kPerBond;
  return a + b;
}

SceneSpec read_scene_text(const std::string& text, const std::string& path,
                          const std::vector<std::string>& overrides, std::uint64_t memory_limit) {
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(path));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw SceneError(path + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                     ": TOML syntax error: " + std::string(e.description()));
  }
  for (const std::string& o : overrides) apply_override(root, o);
  return SceneReader(path, memory_limit).read(root);
}

SceneSpec read_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw SceneError(path + ": cannot read the scene file: no such file");
  if (std::filesystem::is_directory(path, ec))
    throw SceneError(path + ": cannot read the scene file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot read the scene file: it cannot be opened");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw SceneError(path + ": cannot read the scene file: read error");
  return read_scene_text(text, path, overrides);
}

}  // namespace crumble
