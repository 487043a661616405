"""A stand-in for the part of YADE's Python interface that an exported case.py uses, so that
ctest can run the script without YADE: usage `python3 yade_standin.py case.py` in the case folder.

It moves nothing: every body keeps its position and velocity, the force on a body is
(-1, -2, 3) N, the torque (5, -6, 7) N m, the spin (7, 11, 13) rad/s and the rotation
(0.1, 0.2, 0.3) rad, so that trace.csv's columns show where they came from. The one interaction
of the scene is real for the first half of the case's STEPS and gone after; the PyRunner is
called every step, so case.py's own checks and its trace.csv writer run. Its coefficients are
those YADE 2023.02a computes from the materials (its Ip2 functors' documentation; YADE's values
measured equal to 1e-16 or 4e-16, docs/ORACLE.md):
- an impact case (a box and a sphere, Ip2_FrictMat_FrictMat_MindlinPhys): the box takes the
  sphere's radius (R* = R/2, Ig2_Box_Sphere_ScGeom), E* and G* are the two materials' in series,
  kno = 4/3 E* sqrt(R*), kso = 8 G* sqrt(R*), betan and betas as given;
- a bond case (two spheres, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys): kn = 2 E1 R1 E2 R2 /
  (E1 R1 + E2 R2), ks = poisson kn, kr = alphaKr ks R1 R2, ktw = alphaKtw ks R1 R2, adhesions
  cohesion min(R1, R2)^2.
Then it checks the scene against crumble's contact (docs/MODEL.md (58), (61), (62)) or bond
((22), (25), (27)) computed here from the script's constants: exit 1 naming what differs, 0
when all agree.
"""
import math
import sys


class Vector3(tuple):
    def __new__(cls, *xyz):
        return super().__new__(cls, (float(x) for x in xyz))

    def squaredNorm(self):
        return sum(x * x for x in self)


class Thing:
    """Any engine, functor or material: keeps its arguments."""

    def __init__(self, *args, **kwargs):
        self.args, self.__dict__["kw"] = args, kwargs

    def __getattr__(self, name):
        try:
            return self.__dict__["kw"][name]
        except KeyError:
            raise AttributeError(name)


def kind(name):
    return type(name, (Thing,), {})


class State:
    def __init__(self, center):
        self.pos, self.vel, self.angVel = Vector3(*center), Vector3(0, 0, 0), Vector3(7, 11, 13)

    def rot(self):
        return Vector3(0.1, 0.2, 0.3)


class Body:
    def __init__(self, shape, material, center, radius=None, fixed=False):
        self.shape, self.material, self.radius, self.fixed = shape, material, radius, fixed
        self.state = State(center)


class Omega:
    def __init__(self):
        self.materials, self.bodies, self.engines = Appender(), Appender(), []
        self.dt, self.time, self.iter = 0.0, 0.0, 0
        self.forces = type("Forces", (), {"f": lambda _self, body: Vector3(-1, -2, 3),
                                          "t": lambda _self, body: Vector3(5, -6, 7)})()
        self.interactions = Interactions()

    def run(self, steps, wait):
        runner, loop = self.engines[-1], self.engines[2]
        for _ in range(steps):
            self.interactions.real = self.iter < g["STEPS"] // 2
            if self.interactions.real and self.interactions.phys is None:
                self.interactions.phys = physics(self, loop.args[1][0])
            self.time = self.iter * self.dt  # YADE's time at the step's end is that of its start
            exec(runner.command, g)
            self.iter += 1
        self.interactions.real = self.iter < g["STEPS"] // 2


class Appender(list):
    def append(self, item):
        super().append(item)
        return len(self) - 1


class Interactions:
    def __init__(self):
        self.real, self.phys = False, None

    def has(self, a, b):
        return self.real

    def __getitem__(self, ids):
        return type("Interaction", (), {"isReal": self.real, "phys": self.phys})()


def in_series(a, b):
    return 1.0 / (1.0 / a + 1.0 / b)


def physics(omega, ip2):
    """YADE 2023.02a's coefficients of the scene's one contact."""
    spheres = [b for b in omega.bodies if b.shape == "sphere"]
    if type(ip2).__name__ == "Ip2_FrictMat_FrictMat_MindlinPhys":
        box_body = next(b for b in omega.bodies if b.shape == "box")
        m1, m2 = omega.materials[box_body.material], omega.materials[spheres[0].material]
        E_star = in_series(m1.young / (1 - m1.poisson ** 2), m2.young / (1 - m2.poisson ** 2))
        G1, G2 = (m.young / (2 * (1 + m.poisson)) for m in (m1, m2))
        G_star = in_series(G1 / (2 - m1.poisson), G2 / (2 - m2.poisson))
        R_star = spheres[0].radius / 2  # Ig2_Box_Sphere_ScGeom gives both bodies the sphere's radius
        phys = type("MindlinPhys", (), {})()
        phys.kno, phys.kso = 4 / 3 * E_star * math.sqrt(R_star), 8 * G_star * math.sqrt(R_star)
        phys.betan, phys.betas = ip2.betan, ip2.betas
        return phys
    (b1, b2) = spheres
    m1, m2 = omega.materials[b1.material], omega.materials[b2.material]
    R1, R2 = b1.radius, b2.radius
    phys = type("CohFrictPhys", (), {})()
    phys.kn = 2 * m1.young * R1 * m2.young * R2 / (m1.young * R1 + m2.young * R2)
    phys.ks = m1.poisson * phys.kn
    phys.kr, phys.ktw = m1.alphaKr * phys.ks * R1 * R2, m1.alphaKtw * phys.ks * R1 * R2
    phys.normalAdhesion, phys.shearAdhesion = (c * min(R1, R2) ** 2 for c in (m1.normalCohesion, m1.shearCohesion))
    phys.cohesionBroken = False
    phys.normalForce, phys.shearForce = Vector3(1, 0, 0), Vector3(0, 2, 0)
    phys.moment_bending, phys.moment_twist = Vector3(0, 0, 3), Vector3(4, 0, 0)
    return phys


O = Omega()
g = {  # the script's namespace, as YADE's: its classes and functions, O
    "__name__": "__main__",
    "O": O, "Vector3": Vector3, "FrictMat": kind("FrictMat"), "CohFrictMat": kind("CohFrictMat"),
    "box": lambda center, extents, fixed, material: Body("box", material, center, fixed=fixed),
    "sphere": lambda center, radius, material, fixed=False: Body("sphere", material, center, radius, fixed),
}
for name in ("ForceResetter", "InsertionSortCollider", "Bo1_Sphere_Aabb", "Bo1_Box_Aabb", "InteractionLoop",
             "Ig2_Box_Sphere_ScGeom", "Ip2_FrictMat_FrictMat_MindlinPhys", "Law2_ScGeom_MindlinPhys_Mindlin",
             "Ig2_Sphere_Sphere_ScGeom6D", "Ip2_CohFrictMat_CohFrictMat_CohFrictPhys",
             "Law2_ScGeom6D_CohFrictPhys_CohesionMoment", "NewtonIntegrator", "PyRunner"):
    g[name] = kind(name)
with open(sys.argv[1]) as source:
    exec(compile(source.read(), sys.argv[1], "exec"), g)  # case.py's sys.exit ends this too
problems = []


def expect(what, got, want, rel=1e-12):  # the script's arithmetic and this one's differ by rounding only
    if not abs(got - want) <= rel * abs(want):
        problems.append("%s is %.17g, crumble's has %.17g" % (what, got, want))


def trace_last_row():
    with open("trace.csv") as trace:
        return [float(x) for x in trace.read().split()[-1].split(",")]


def check_impact():
    ball = next(b for b in O.bodies if b.shape == "sphere")
    plane = next(b for b in O.bodies if b.shape == "box")
    if not plane.fixed or ball.radius != g["R"] or tuple(ball.state.vel) != tuple(g["VELOCITY"]):
        problems.append("the plane is not fixed, or the ball's radius or velocity is not the case's")
    E, nu, R, e = g["E"], g["NU"], g["R"], g["RESTITUTION"]
    phys = O.interactions.phys
    expect("kno (N/m^1.5)", phys.kno, 4 / 3 * E / (1 - nu * nu) * math.sqrt(R))
    expect("kso (N/m^1.5)", phys.kso, 8 * E / (2 * (1 + nu)) / (2 - nu) * math.sqrt(R))
    zeta = -math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2)
    expect("betan", phys.betan, math.sqrt(5 / 6) * zeta)
    expect("betas", phys.betas, math.sqrt(5 / 6) * zeta)
    material = O.materials[ball.material]
    expect("density (kg/m^3)", material.density, g["DENSITY"])
    expect("friction", math.tan(material.frictionAngle), g["FRICTION"])
    want = [(g["STEPS"] - 1) * g["DT"], 3, g["VELOCITY"][2], g["VELOCITY"][0], 11]
    if trace_last_row() != want:
        problems.append("trace.csv's last row is %s, not time, force_z, vel_z, vel_x, angVel_y = %s"
                        % (trace_last_row(), want))


def check_bond():
    b0, b1 = O.bodies
    R = g["R"]
    if not (b0.fixed and b1.fixed) or (b0.radius, b1.radius) != (R, R):
        problems.append("the balls are not both held, or their radii are not R")
    if tuple(b0.state.pos) != (0, 0, 0) or tuple(b1.state.pos) != (2 * R, 0, 0):
        problems.append("the balls are not at the origin and (2 R, 0, 0)")
    for what, got, want in (("ball 0's velocity", b0.state.vel, (0, 0, 0)), ("ball 0's spin", b0.state.angVel, g["W0"]),
                            ("ball 1's velocity", b1.state.vel, g["V1"]), ("ball 1's spin", b1.state.angVel, g["W1"])):
        if tuple(got) != tuple(want):
            problems.append("%s is %s, the case's %s" % (what, tuple(got), tuple(want)))
    Rb = g["LAMBDA"] * R
    A, I = math.pi * Rb ** 2, math.pi * Rb ** 4 / 4
    phys = O.interactions.phys
    expect("kn (N/m)", phys.kn, g["KN_BAR"] * A)
    expect("ks (N/m)", phys.ks, g["KS_BAR"] * A)
    expect("kr (N m/rad)", phys.kr, g["KN_BAR"] * I)
    expect("ktw (N m/rad)", phys.ktw, g["KS_BAR"] * 2 * I)
    expect("normal adhesion (N)", phys.normalAdhesion, g["SIGMA_C"] * A)
    expect("shear adhesion (N)", phys.shearAdhesion, g["TAU_C"] * A)
    material = O.materials[b1.material]
    expect("density (kg/m^3)", material.density, g["DENSITY"])
    if material.frictionAngle != 0:
        problems.append("friction angle %s: the shear strength must be the adhesion alone" % material.frictionAngle)
    last = trace_last_row()
    if last[0] != (g["STEPS"] - 1) * g["DT"] or last[3:] != [0, 1]:
        problems.append("trace.csv's last row is %s, not time %.17g, ..., energy 0, broken 1" % (last, (g["STEPS"] - 1) * g["DT"]))


order = [type(e).__name__ for e in O.engines]
if order != ["ForceResetter", "InsertionSortCollider", "InteractionLoop", "NewtonIntegrator", "PyRunner"]:
    problems.append("engines %s" % order)
newton, runner = O.engines[3], O.engines[4]
if tuple(newton.gravity) != (0, 0, 0) or newton.damping != 0:
    problems.append("gravity %s, local damping %s (both must be 0)" % (newton.gravity, newton.damping))
if runner.iterPeriod != 1 or not runner.initRun:
    problems.append("the trace is not recorded every step")
if O.dt != g["DT"] or O.iter != g["STEPS"]:
    problems.append("ran %d steps of %g s, the case has %d of %g s" % (O.iter, O.dt, g["STEPS"], g["DT"]))
if O.interactions.phys is None:
    problems.append("no contact was made")
elif any(b.shape == "box" for b in O.bodies):
    check_impact()
else:
    check_bond()
with open("trace.csv") as trace:
    rows = trace.read().split("\n")[1:-1]
if len(rows) != g["STEPS"]:
    problems.append("trace.csv has %d rows for %d steps" % (len(rows), g["STEPS"]))
for p in problems:
    print("yade_standin: " + sys.argv[1] + ": " + p)
sys.exit(1 if problems else 0)
