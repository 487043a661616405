#include "oracle/bond_yade.hpp"

#include <sstream>

#include "core/number_text.hpp"
#include "oracle/oracle.hpp"
#include "oracle/paper_materials.hpp"

namespace crumble::oracle {

const char* const kNoYadeMomentStrength =
    "YADE 2023.02a's cohesive contact (CohFrictPhys) breaks on its normal and shear forces only: its moments have "
    "stiffnesses and plastic limits (rolling friction) but no strength, so a bond failing by a moment is not "
    "expressed";

namespace {

// The script's explanation of the mapping, the same for every bond case.
const char* kMapping = R"py(#
# The parallel bond of docs/MODEL.md section 3 as YADE's cohesive contact (CohFrictMat,
# Ip2_CohFrictMat_CohFrictMat_CohFrictPhys, Law2_ScGeom6D_CohFrictPhys_CohesionMoment).
# YADE gives two equal balls of radius R and material young E, poisson p, alphaKr, alphaKtw,
# normalCohesion and shearCohesion the contact
#   kn = E R,  ks = p kn,  kr = alphaKr ks R^2,  ktw = alphaKtw ks R^2,
#   normal adhesion = normalCohesion R^2,  shear adhesion = shearCohesion R^2,
# so with Rb = LAMBDA R, A = pi Rb^2, I = pi Rb^4 / 4, J = 2 I the choices below give the bond's
#   kn = kn_bar A, ks = ks_bar A, kr = kn_bar I, ktw = ks_bar J          (MODEL (22), (25))
#   a tensile strength sigma_c A and a shear strength tau_c A           (MODEL (27), (28))
# which is the parallel bond wherever no moment loads its rim: the pull, the slide, and the
# own-centre spin, whose bending stress stays at sigma_c / 2. The friction angle is 0, so the
# shear strength is the adhesion alone (YADE adds Fn tan(phi), which pulls lower it). Both balls
# are held (blocked), moving at their prescribed velocities; no gravity, no damping.
# After the first step the script compares YADE's kn, ks, kr, ktw and adhesions with these
# values and stops with an error, writing no trace.csv, if they differ.
)py";

}  // namespace

std::string bond_yade_script(const std::string& comment, const PairDrive& d, const std::string& drive,
                             const std::string& load, std::int64_t steps) {
  const PaperMaterials& m = kPaper;
  std::ostringstream s;
  s << comment << kMapping << "import math\nimport sys\n\n"
    << "R = " << exact_text(kPairRadius) << "  # m, each ball's radius; ball 1 at (2 R, 0, 0)\n"
    << "DENSITY = " << exact_text(m.density) << "  # kg/m^3\n"
    << "LAMBDA = " << exact_text(m.lambda) << "  # bond radius / ball radius\n"
    << "KN_BAR = " << exact_text(m.kn_bar) << "  # N/m^3, the bond's normal stiffness per area\n"
    << "KS_BAR = " << exact_text(m.ks_bar) << "  # N/m^3, shear\n"
    << "SIGMA_C = " << exact_text(m.sigma_c) << "  # Pa, tensile strength\n"
    << "TAU_C = " << exact_text(m.tau_c) << "  # Pa, shear strength\n"
    << "V1 = " << exact_vector_text(d.v1[0], d.v1[1], d.v1[2]) << "  # m/s, ball 1's velocity (ball 0 does not translate)\n"
    << "W0 = " << exact_vector_text(d.w0[0], d.w0[1], d.w0[2]) << "  # rad/s, ball 0's spin\n"
    << "W1 = " << exact_vector_text(d.w1[0], d.w1[1], d.w1[2]) << "  # rad/s, ball 1's spin\n"
    << "DT = " << exact_text(kPairDt) << "  # s\n"
    << "STEPS = " << steps << "\n\n"
    << R"py(RB = LAMBDA * R
A, I = math.pi * RB ** 2, math.pi * RB ** 4 / 4
J = 2 * I
material = O.materials.append(CohFrictMat(
    young=KN_BAR * math.pi * LAMBDA ** 2 * R, poisson=KS_BAR / KN_BAR, density=DENSITY, frictionAngle=0.0,
    isCohesive=True, momentRotationLaw=True, alphaKr=LAMBDA ** 2 / 4 * KN_BAR / KS_BAR, alphaKtw=LAMBDA ** 2 / 2,
    etaRoll=-1.0, etaTwist=-1.0, normalCohesion=SIGMA_C * math.pi * LAMBDA ** 2,
    shearCohesion=TAU_C * math.pi * LAMBDA ** 2))
ball0 = O.bodies.append(sphere((0, 0, 0), R, material=material, fixed=True))
ball1 = O.bodies.append(sphere((2 * R, 0, 0), R, material=material, fixed=True))
for body, v, w in ((ball0, (0, 0, 0), W0), (ball1, V1, W1)):
    O.bodies[body].state.vel = Vector3(*v)
    O.bodies[body].state.angVel = Vector3(*w)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D()], [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True)],
                    [Law2_ScGeom6D_CohFrictPhys_CohesionMoment()]),
    NewtonIntegrator(gravity=(0, 0, 0), damping=0.0),
    PyRunner(iterPeriod=1, initRun=True, command="record()"),
]
O.dt = DT

rows = []  # time, drive, load, energy, broken: one per step, after the step's positions


def bond():
    """The cohesive contact's physics while it holds, else None."""
    if not O.interactions.has(ball0, ball1):
        return None
    i = O.interactions[ball0, ball1]
    return i.phys if i.isReal and not i.phys.cohesionBroken else None


def record():
    s1, f, t = O.bodies[ball1].state, O.forces.f(ball1), O.forces.t(ball1)
    p = bond()
    energy = 0.0 if p is None else (p.normalForce.squaredNorm() / p.kn + p.shearForce.squaredNorm() / p.ks +
                                    p.moment_bending.squaredNorm() / p.kr + p.moment_twist.squaredNorm() / p.ktw) / 2
)py"
    << "    rows.append((O.time, " << drive << ", " << load << ", energy, 0 if p else 1))\n\n\n"
    << R"py(def stop(message):
    sys.exit("error: case.py: " + message)


O.run(1, True)
p = bond()
if p is None:
    stop("YADE made no cohesive contact between the two balls in the first step")
for name, got, want in (("kn", p.kn, KN_BAR * A), ("ks", p.ks, KS_BAR * A), ("kr", p.kr, KN_BAR * I),
                        ("ktw", p.ktw, KS_BAR * J), ("normalAdhesion", p.normalAdhesion, SIGMA_C * A),
                        ("shearAdhesion", p.shearAdhesion, TAU_C * A)):
    # YADE's arithmetic reaches the same values up to rounding (4e-16 measured).
    if abs(got - want) > 1e-12 * abs(want):
        stop("YADE's %s is %.17g where crumble's bond has %.17g: this YADE computes the cohesive contact "
             "otherwise than 2023.02a (docs/ORACLE.md, YADE)" % (name, got, want))
O.run(STEPS - 1, True)
if bond() is not None:
    stop("the bond still holds after %d steps" % STEPS)
)py" << yade_trace_writer("time,drive,load,energy,broken");
  return s.str();
}

}  // namespace crumble::oracle
