// SceneSpec: the validated content of a scene file, as plain data.
// The TOML reader (scene_toml) fills it and checks every key, type, range and cross-reference;
// the engine builds its runtime Scene from it and trusts it. Units are SI.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace crumble {

using Array3 = std::array<double, 3>;

struct RunSpec {
  std::optional<double> dt;        // s; when absent dt = dt_safety * dt_crit (MODEL (8))
  double dt_safety = 0.8;          // (0, 1]: fraction of the critical time step
  std::uint64_t seed = 1;          // the one seed of every random choice (MODEL section 4)
  Array3 gravity{0.0, 0.0, 0.0};   // m/s^2
  double local_damping = 0.7;      // [0, 1): Cundall's alpha, PFC's default (MODEL (4))
  double neighbor_skin = 0.2;      // (0, 2]: Verlet skin as a fraction of the mean ball radius
  double density_scaling = 1.0;    // >= 1: inertia multiplier for quasi-static runs (MODEL (1))
};

// The contact law of a material's contacts (MODEL sections 2, 2b): both balls of a pair, or a
// ball and a wall, use their material's law; a scene refuses two materials of different laws.
enum class ContactLawSpec : std::uint8_t { linear, hertz_mindlin };

struct MaterialSpec {
  std::string name;
  double density = 0.0;   // kg/m^3
  double kn = 0.0;        // N/m, ball normal stiffness (contacts put two balls in series); linear
  double ks = 0.0;        // N/m, ball shear stiffness; linear
  double friction = 0.0;  // Coulomb coefficient, contact uses min(mu_i, mu_j)
  ContactLawSpec contact = ContactLawSpec::linear;
  double young_modulus = 0.0;  // Pa, hertz_mindlin
  double poisson_ratio = 0.0;  // [0, 0.5), hertz_mindlin
  // Dashpots (MODEL section 2c): the normal coefficient of restitution in (0, 1], absent: none.
  // A pair uses the smaller of its two bodies' values.
  std::optional<double> restitution;
  bool no_tension = false;  // the dashpot never pulls (total normal force >= 0)
};

struct BondMaterialSpec {
  std::string name;
  double kn = 0.0;               // N/m^3, normal stiffness per unit area
  double ks = 0.0;               // N/m^3, shear stiffness per unit area
  double normal_strength = 0.0;  // Pa, sigma_c
  double shear_strength = 0.0;   // Pa, tau_c
  double radius_factor = 0.5;    // lambda: bond radius / smaller ball radius, (0, 1]
  bool breakable = true;         // false: the uncrushable comparison (paper Fig. 8b)
};

// Which degrees of freedom of a ball are prescribed (velocities held at their given values).
enum class Fixity : std::uint8_t { none = 0, translation = 1, rotation = 2, both = 3 };

struct BallSpec {
  int material = -1;  // index into SceneSpec::materials
  Array3 position{};  // m
  double radius = 0;  // m
  Array3 velocity{};  // m/s
  Array3 angular_velocity{};  // rad/s
  Fixity fixed = Fixity::none;
  Array3 force{};   // N, constant applied force (external work, booked with E_body)
  Array3 moment{};  // N m, constant applied moment
  int agglomerate = -1;  // original agglomerate id ([import] column agg), -1: none
  int line = 0;     // source line (of the CSV file for imported balls), for later messages
};

struct BondSpec {
  int i = 0, j = 0;   // ball indices, stored with i < j
  int material = -1;  // index into SceneSpec::bond_materials
  int line = 0;
};

struct WallSpec {
  std::string name;   // optional, for messages and --set
  Array3 point{};     // m, a point on the plane
  Array3 normal{};    // unit inward normal (normalised by the reader)
  Array3 velocity{};  // m/s, prescribed (free stages); servo stages set their own
  double kn = 0.0;    // N/m, wall stiffness (in series with the ball's); linear balls
  double ks = 0.0;    // N/m
  double friction = 0.0;
  // Against Hertz-Mindlin balls: the wall's elastic constants (young_modulus = inf: rigid).
  double young_modulus = 0.0;  // Pa
  double poisson_ratio = 0.0;
  std::optional<double> restitution;  // (0, 1], the pair takes the smaller with the ball's
  bool no_tension = false;            // its dashpots never pull (either body's flag sets it)
  int line = 0;
};

// Mass- or count-passing table of exo-sphere diameters (MODEL (32), (33)).
struct PsdSpec {
  std::vector<double> diameter;  // m, strictly increasing
  std::vector<double> passing;   // [0, 1], non-decreasing, first 0 and last 1
  enum class By { count, mass } by = By::count;
};

struct SpecimenSpec {
  Array3 box{};                 // m, box edge lengths, box from the origin
  int agglomerates = 0;         // number of exo-spheres / agglomerates
  double void_ratio = 0.0;      // e0 = V_void / V_solid of the exo-spheres
  PsdSpec psd;
  int ball_material = -1;       // index into materials
  int bond_material = -1;       // index into bond_materials
  double removed_fraction = 0.10;  // of the 57 template balls, removed at random
};

struct BoxWallsSpec {  // the six walls of [walls], used with [specimen]
  double kn = 0.0, ks = 0.0, friction = 0.0;
};

// [import]: packings from other codes. The reader loads the files into
// SceneSpec::balls and SceneSpec::bonds (csv_import.hpp), so nothing downstream differs.
struct ImportSpec {
  std::string balls;  // path of balls.csv, resolved against the scene file's folder
  std::string bonds;  // path of bonds.csv, resolved the same way; empty: no bonds
  int material = -1;       // index into materials, of every imported ball
  int bond_material = -1;  // index into bond_materials, of every imported bond; -1 without bonds
  // m, edge lengths of six box walls from the origin (as a [specimen]'s, with [walls]), which
  // servo stages need; none: the scene's [[wall]] entries
  std::optional<Array3> box;
};

enum class StageKind { free, isotropic, triaxial };

struct StageSpec {
  std::string name;
  StageKind kind = StageKind::free;
  // free: integrate for a duration or a number of steps (one of the two).
  std::optional<double> duration;        // s
  std::optional<std::int64_t> steps;
  // isotropic and triaxial (MODEL section 5).
  double confining_stress = 0.0;         // Pa
  std::optional<double> friction;        // contact friction during the stage (all contacts)
  std::optional<double> intra_friction;  // contacts within one original agglomerate
  double stress_tolerance = 0.005;       // relative, every wall within it of the target
  double unbalanced_ratio = 1.0e-3;      // mean unbalanced force / mean contact force
  std::int64_t max_steps = 3000000;      // fail loudly beyond
  double platen_velocity = 0.05;         // m/s, each platen (triaxial)
  double axial_strain = 0.20;            // target (triaxial)
  double servo_gain = 0.5;               // alpha of G = alpha A / (Kn Nc dt) (MODEL (38))
  double servo_max_speed = 0.1;          // m/s, cap of a servo-wall speed (triaxial: 10 x platen_velocity unless given)
  // Bonds cannot break during the stage: in a preparation stage the remedy for the overlaps
  // left by replacing exo-spheres with agglomerates; in a triaxial stage the uncrushable
  // comparison specimen sheared from the same prepared state as the crushable one.
  bool unbreakable_bonds = false;
  std::optional<double> local_damping;  // [0, 1): the stage's damping alpha; absent: [run]'s
  int line = 0;
};

struct OutputSpec {
  std::int64_t history_every = 1000;     // steps between history rows (>= 1)
  std::int64_t frames_every = 0;         // steps between VTK frames, 0: none
  double frames_every_strain = 0.0;      // axial strain between frames (triaxial), 0: none
  // Each frame also writes the ball-ball contact network (frames/contacts_*.vtp, contacts.pvd).
  bool frame_contacts = false;
  std::vector<double> psd_at_strain;     // axial strains of psd.csv snapshots
  // Checkpoints (DIR/checkpoint.bin, src/io/checkpoint.hpp): every so many steps and/or every so
  // many minutes of wall time, whichever comes first; 0: never (a stop signal still writes one).
  std::int64_t checkpoint_every = 0;     // steps
  double checkpoint_minutes = 0.0;       // minutes of wall time
  bool energy = true;                    // book the energy ledger (MODEL section 7); false: columns empty
  // m, d_u of the relative breakage index B_r: the finest size that counts (Hardin's 74 um).
  // B_r is reported only where it is defined: bonds to break and an initial PSD coarser than d_u.
  double hardin_lower_size = 74e-6;
};

struct SceneSpec {
  std::string path;  // the scene file, as given
  RunSpec run;
  std::vector<MaterialSpec> materials;
  std::vector<BondMaterialSpec> bond_materials;
  std::vector<BallSpec> balls;
  std::vector<BondSpec> bonds;
  std::vector<WallSpec> walls;
  std::optional<SpecimenSpec> specimen;
  std::optional<BoxWallsSpec> box_walls;
  std::optional<ImportSpec> import;
  std::vector<StageSpec> stages;
  OutputSpec output;
};

}  // namespace crumble
