#include "oracle/impact_yade.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/number_text.hpp"
#include "physics/dashpot.hpp"

namespace crumble::oracle {

const char* const kYadeDashpotNeverPulls =
    "YADE's Law2_ScGeom_MindlinPhys_Mindlin never lets the dashpot pull (it keeps the total normal force >= 0) "
    "and has no option to, while this case's Tsuji dashpot may pull, as the relation between e and the damping "
    "assumes (MODEL (63) without no_tension); cut, the rebound rises to 0.55, outside e +- 0.03";

namespace {

// The script's explanation of the mapping, the same for every case.
const char* kMapping = R"py(#
# The contact is that of docs/MODEL.md sections 2b and 2c, in YADE's Hertz-Mindlin law
# (Ip2_FrictMat_FrictMat_MindlinPhys, Law2_ScGeom_MindlinPhys_Mindlin); the rigid plane z = 0
# is the top face of a fixed box. YADE takes a box for a body of the ball's own radius
# (R* = R/2) and as deformable as its material says, so ball and box both get the Young's
# modulus 2 sqrt(2) E and Poisson's ratio nu, which gives crumble's ball on a rigid plane exactly:
#   kno = 4/3 E* sqrt(R*) = 4/3 E/(1 - nu^2) sqrt(R)      Fn  = kno Un^(3/2)   (MODEL (58))
#   kso = 8 G* sqrt(R*)   = 8 G/(2 - nu) sqrt(R)           k_t = kso Un^(1/2)
# with G = E/(2 (1 + nu)). The dashpots (e < 1) are given as damping ratios, which YADE applies
# to its tangent stiffnesses, k_n = 2 E* a and k_t = 8 G* a:
#   betan = betas = sqrt(5/6) zeta,   c = 2 beta sqrt(m k)                      (MODEL (61), (62))
# YADE keeps the total normal force >= 0 (crumble's no_tension) and its shear dashpot acts only
# while the contact sticks, as crumble's. No gravity, no local damping.
# After the run the script compares YADE's kno, kso, betan and betas with these values and
# stops with an error, writing no trace.csv, if they differ.
)py";

}  // namespace

std::string impact_yade_script(const Case& c) {
  if (!c.yade_cannot.empty()) throw std::invalid_argument(c.name + ": YADE cannot run it: " + c.yade_cannot);
  if (!c.impact) throw std::invalid_argument(c.name + ": YADE scripts are written for the impact cases only");
  const Impact& p = *c.impact;
  const double G = p.E / (2.0 * (1.0 + p.nu));
  const double kno = 4.0 / 3.0 * p.E / (1.0 - p.nu * p.nu) * std::sqrt(p.R);
  const double kso = 8.0 * G / (2.0 - p.nu) * std::sqrt(p.R);
  const double beta = p.e < 1.0 ? std::sqrt(5.0 / 6.0) * damping_ratio(p.e) : 0.0;  // ratio of c to 2 sqrt(m k)
  std::ostringstream s;
  s << deck_comment(c.name, c.summary, "yade", "yade -n -x case.py") << kMapping
    << "import math\nimport sys\n\n"
    << "E = " << exact_text(p.E) << "  # Pa, the ball's Young's modulus (the plane is rigid)\n"
    << "NU = " << exact_text(p.nu) << "  # the ball's Poisson's ratio\n"
    << "DENSITY = " << exact_text(p.rho) << "  # kg/m^3\n"
    << "R = " << exact_text(p.R) << "  # m, the ball's radius\n"
    << "VELOCITY = (" << exact_text(p.vt) << ", 0.0, " << exact_text(-p.vn) << ")  # m/s, incident\n"
    << "FRICTION = " << exact_text(p.mu) << "  # Coulomb's coefficient of ball and plane\n"
    << "RESTITUTION = " << exact_text(p.e) << "  # e (1: no dashpots)\n"
    << "BETA = " << exact_text(beta) << "  # sqrt(5/6) zeta(e), both dashpots\n"
    << "DT = " << exact_text(p.dt) << "  # s\n"
    << "STEPS = " << p.steps << "\n"
    << "KNO = " << exact_text(kno) << "  # N/m^(3/2), 4/3 E/(1 - nu^2) sqrt(R)\n"
    << "KSO = " << exact_text(kso) << "  # N/m^(3/2), 8 G/(2 - nu) sqrt(R)\n\n"
    << R"py(material = O.materials.append(FrictMat(young=2.0 * math.sqrt(2.0) * E, poisson=NU, density=DENSITY,
                                          frictionAngle=math.atan(FRICTION)))
plane = O.bodies.append(box(center=(0, 0, -R), extents=(20 * R, 20 * R, R), fixed=True, material=material))
ball = O.bodies.append(sphere((0, 0, R), R, material=material))
O.bodies[ball].state.vel = Vector3(*VELOCITY)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Box_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_MindlinPhys(betan=BETA, betas=BETA)],
                    [Law2_ScGeom_MindlinPhys_Mindlin()]),
    NewtonIntegrator(gravity=(0, 0, 0), damping=0.0),
    PyRunner(iterPeriod=1, initRun=True, command="record()"),
]
O.dt = DT

rows = []  # time, force, vn, vt, spin: one per step, after the step's velocity update
seen = []  # YADE's kno, kso, betan, betas, from the first step in contact


def touching():
    return O.interactions.has(plane, ball) and O.interactions[plane, ball].isReal


def record():
    if not seen and touching():
        p = O.interactions[plane, ball].phys
        seen.append((p.kno, p.kso, p.betan, p.betas))
    s = O.bodies[ball].state
    rows.append((O.time, O.forces.f(ball)[2], s.vel[2], s.vel[0], s.angVel[1]))


def stop(message):
    sys.exit("error: case.py: " + message)


O.run(STEPS, True)
if not seen:
    stop("the ball never touched the plane in %d steps" % STEPS)
for name, got, want in zip(("kno", "kso", "betan", "betas"), seen[0], (KNO, KSO, BETA, BETA)):
    # YADE's arithmetic reaches the same values up to rounding (2e-16 measured).
    if abs(got - want) > 1e-12 * abs(want):
        stop("YADE's %s is %.17g where crumble's contact has %.17g: this YADE computes the Hertz-Mindlin "
             "contact otherwise than 2023.02a (docs/ORACLE.md, YADE)" % (name, got, want))
if touching():
    stop("the ball still touches the plane after %d steps" % STEPS)
)py" << yade_trace_writer("time,force,vn,vt,spin");
  return s.str();
}

}  // namespace crumble::oracle
