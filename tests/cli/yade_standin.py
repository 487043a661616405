"""A stand-in for the part of YADE's Python interface that an exported case.py uses, so that
ctest can run the script without YADE: usage `python3 yade_standin.py case.py` in the case folder.

It moves nothing: the ball keeps its velocity, the force on it is (-1, -2, 3) N and its spin
(7, 11, 13) rad/s, so that trace.csv's columns show where they came from. It records the
scene and gives the ball-plane contact the coefficients YADE 2023.02a computes for a box and a
sphere: the box takes the sphere's radius (R* = R/2, Ig2_Box_Sphere_ScGeom), E* and G* are the
two materials' in series, kno = 4/3 E* sqrt(R*), kso = 8 G* sqrt(R*) (Ip2_FrictMat_FrictMat_
MindlinPhys's documentation; YADE's values measured equal to 1e-16, docs/ORACLE.md), betan and
betas as given. It reports the contact as real for the first half of the run and calls the
PyRunner every step, so case.py's own checks and its trace.csv writer run. Then it checks the
scene against crumble's contact (docs/MODEL.md (58), (61), (62)) computed here from the
script's E, NU, R and RESTITUTION: exit 1 naming what differs, 0 when all agree.
"""
import math
import sys


class Vector3(tuple):
    def __new__(cls, *xyz):
        return super().__new__(cls, (float(x) for x in xyz))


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
    def __init__(self):
        self.vel, self.angVel = Vector3(0, 0, 0), Vector3(7, 11, 13)


class Body:
    def __init__(self, shape, material, radius=None, fixed=False):
        self.shape, self.material, self.radius, self.fixed, self.state = shape, material, radius, fixed, State()


class Omega:
    def __init__(self):
        self.materials, self.bodies, self.engines = Appender(), Appender(), []
        self.dt, self.time, self.iter, self.steps_run = 0.0, 0.0, 0, 0
        self.forces = type("Forces", (), {"f": lambda _self, body: Vector3(-1, -2, 3)})()
        self.interactions = Interactions(self)

    def run(self, steps, wait):
        runner = self.engines[-1]
        loop = self.engines[2]
        for n in range(steps):
            self.iter, self.time = n, n * self.dt
            self.interactions.real = n < steps // 2
            if self.interactions.real and self.interactions.phys is None:
                self.interactions.phys = mindlin_phys(self, loop.args[1][0])
            exec(runner.command, g)
        self.steps_run += steps
        self.interactions.real = False


class Appender(list):
    def append(self, item):
        super().append(item)
        return len(self) - 1


class Interactions:
    def __init__(self, omega):
        self.omega, self.real, self.phys = omega, False, None

    def has(self, a, b):
        return self.real

    def __getitem__(self, ids):
        return type("Interaction", (), {"isReal": self.real, "phys": self.phys})()


def in_series(a, b):
    return 1.0 / (1.0 / a + 1.0 / b)


def mindlin_phys(omega, ip2):
    """YADE 2023.02a's coefficients of a box-sphere contact (its Ip2 documentation)."""
    box_body = next(b for b in omega.bodies if b.shape == "box")
    ball_body = next(b for b in omega.bodies if b.shape == "sphere")
    m1, m2 = omega.materials[box_body.material], omega.materials[ball_body.material]
    E_star = in_series(m1.young / (1 - m1.poisson ** 2), m2.young / (1 - m2.poisson ** 2))
    G1, G2 = (m.young / (2 * (1 + m.poisson)) for m in (m1, m2))
    G_star = in_series(G1 / (2 - m1.poisson), G2 / (2 - m2.poisson))
    R_star = ball_body.radius / 2  # Ig2_Box_Sphere_ScGeom gives both bodies the sphere's radius
    phys = type("MindlinPhys", (), {})()
    phys.kno, phys.kso = 4 / 3 * E_star * math.sqrt(R_star), 8 * G_star * math.sqrt(R_star)
    phys.betan, phys.betas = ip2.betan, ip2.betas
    return phys


O = Omega()
g = {  # the script's namespace, as YADE's: its classes and functions, O
    "__name__": "__main__",
    "O": O, "Vector3": Vector3, "FrictMat": kind("FrictMat"),
    "box": lambda center, extents, fixed, material: Body("box", material, fixed=fixed),
    "sphere": lambda center, radius, material: Body("sphere", material, radius=radius),
}
for name in ("ForceResetter", "InsertionSortCollider", "Bo1_Sphere_Aabb", "Bo1_Box_Aabb", "InteractionLoop",
             "Ig2_Box_Sphere_ScGeom", "Ip2_FrictMat_FrictMat_MindlinPhys", "Law2_ScGeom_MindlinPhys_Mindlin",
             "NewtonIntegrator", "PyRunner"):
    g[name] = kind(name)
with open(sys.argv[1]) as source:
    exec(compile(source.read(), sys.argv[1], "exec"), g)  # case.py's sys.exit ends this too
problems = []


def expect(what, got, want, rel=1e-12):  # the script's arithmetic and this one's differ by rounding only
    if not abs(got - want) <= rel * abs(want):
        problems.append("%s is %.17g, crumble's contact has %.17g" % (what, got, want))


order = [type(e).__name__ for e in O.engines]
if order != ["ForceResetter", "InsertionSortCollider", "InteractionLoop", "NewtonIntegrator", "PyRunner"]:
    problems.append("engines %s" % order)
newton, runner = O.engines[3], O.engines[4]
if tuple(newton.gravity) != (0, 0, 0) or newton.damping != 0:
    problems.append("gravity %s, local damping %s (both must be 0)" % (newton.gravity, newton.damping))
if runner.iterPeriod != 1 or not runner.initRun:
    problems.append("the trace is not recorded every step")
if O.dt != g["DT"] or O.steps_run != g["STEPS"]:
    problems.append("ran %d steps of %g s, the case has %d of %g s" % (O.steps_run, O.dt, g["STEPS"], g["DT"]))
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
with open("trace.csv") as trace:
    last = [float(x) for x in trace.read().split()[-1].split(",")]
want = [(g["STEPS"] - 1) * g["DT"], 3, g["VELOCITY"][2], g["VELOCITY"][0], 11]
if last != want:
    problems.append("trace.csv's last row is %s, not time, force_z, vel_z, vel_x, angVel_y = %s" % (last, want))
for p in problems:
    print("yade_standin: " + sys.argv[1] + ": " + p)
sys.exit(1 if problems else 0)
