"""Open a crumble run folder in ParaView: the first look, set up as crumble-render draws it.

    pvpython viz/paraview/open_run.py [RUN] [--only-broken] [--cut x|y|z] [--contacts]
                                      [--screenshot FILE.png [--size WxH]]
    CRUMBLE_RUN=RUN CRUMBLE_RUN_OPTIONS="--cut x" paraview --script=viz/paraview/open_run.py

RUN is the folder `crumble run --out` wrote (default: $CRUMBLE_RUN, else the current directory).
What is shown, at the last frame:
  balls     frames.pvd, Point Gaussian spheres of their true radius, coloured by fragment with
            crumble-render's palette (the same fragment has the same colour in both tools);
  bonds     the intact bonds of frames.pvd as thin lines coloured by sigma_ratio (0 to 1, 1 =
            the bond's normal strength); broken bonds are not drawn;
  walls     walls.pvd as translucent faces (a run without box walls has none);
  contacts  contacts.pvd (written with `[output] frame_contacts = true`) as tubes whose radius
            is proportional to the normal force; loaded hidden, shown with --contacts.
--only-broken keeps the balls whose fragment has fewer balls than their agglomerate, --cut A
removes the balls whose centre lies above the mid plane of the specimen along A; bonds go with
their balls, the contact network is drawn whole. The camera is crumble-render's. The script
saves the ParaView state RUN/crumble.pvsm (File > Load State reopens it); --screenshot renders
the view off-screen to FILE.png.

The `paraview` GUI runs a --script without arguments (sys.argv is ['']) and without __file__,
hence the environment variables, and one self-contained file (no module beside it to import).
Errors name the folder, file or option and exit with status 2 (usage) or 1 (run data); inside
the GUI they are raised as an exception shown in the Output Messages window.
"""
import math
import os
import shlex
import sys
import xml.etree.ElementTree as ET

import paraview
from paraview import simple as pv
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

# Kelly's (1965) 22 colours of maximum contrast without white and black, in crumble-render's
# order (viz/render_frame.cpp): a label's colour must be the same in both tools.
KELLY = ["FFB300", "803E75", "FF6800", "A6BDD7", "C10020", "CEA262", "817066", "007D34",
         "F6768E", "00538A", "FF7A5C", "53377A", "FF8E00", "B32851", "F4C800", "7F180D",
         "93AA00", "593315", "F13A13", "232C16"]
MASK64 = (1 << 64) - 1

# Balls kept by --only-broken / --cut, per frame, as a ProgrammableFilter script (so the state
# file holds it and every time step is filtered alike). A crumble frame lists ball k as point k
# and vertex cell k, then one 2-point line per bond; the output keeps that layout for the kept
# balls and the bonds whose two balls are kept. ONLY_BROKEN and CUT_AXIS (-1: no cut, else 0, 1,
# 2) are prepended by make_selection().
SELECT_BALLS = """
import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray

src = self.GetPolyDataInput()
out = self.GetPolyDataOutput()
n = src.GetNumberOfPoints()
x = vtk_to_numpy(src.GetPoints().GetData())
pd = src.GetPointData()
keep = np.ones(n, dtype=bool)
if ONLY_BROKEN:
    # balls per fragment < balls per agglomerate: the ball belongs to a broken-off piece
    def group_size(name):
        _, inverse, count = np.unique(vtk_to_numpy(pd.GetArray(name)), return_inverse=True,
                                      return_counts=True)
        return count[inverse]
    keep &= group_size("fragment") < group_size("agglomerate")
if CUT_AXIS >= 0 and n > 0:
    r = vtk_to_numpy(pd.GetArray("radius"))
    c = x[:, CUT_AXIS]
    mid = 0.5 * ((c - r).min() + (c + r).max())  # m, mid plane of the balls' bounds
    keep &= c <= mid
new_id = np.cumsum(keep) - 1  # old point id -> new point id (valid where keep)

lines = src.GetLines()
ends = vtk_to_numpy(lines.GetConnectivityArray()).reshape(-1, 2)
bond_kept = keep[ends[:, 0]] & keep[ends[:, 1]] if len(ends) else np.zeros(0, dtype=bool)

points = vtkPoints()
points.SetData(numpy_to_vtk(np.ascontiguousarray(x[keep]), deep=1))
out.SetPoints(points)
for k in range(pd.GetNumberOfArrays()):
    a = pd.GetAbstractArray(k)
    b = numpy_to_vtk(np.ascontiguousarray(vtk_to_numpy(a)[keep]), deep=1)
    b.SetName(a.GetName())
    out.GetPointData().AddArray(b)

def cells(connectivity, size):
    # a vtkCellArray of equal-size cells from their flat point list
    offsets = np.arange(0, len(connectivity) + 1, size, dtype=np.int64)
    ca = vtkCellArray()
    ca.SetData(numpy_to_vtkIdTypeArray(offsets, deep=1),
               numpy_to_vtkIdTypeArray(np.ascontiguousarray(connectivity, dtype=np.int64), deep=1))
    return ca

n_kept = int(keep.sum())
out.SetVerts(cells(np.arange(n_kept, dtype=np.int64), 1))
out.SetLines(cells(new_id[ends[bond_kept]].ravel(), 2))
cell_kept = np.concatenate([keep, bond_kept])  # vertex cells first, then the bond lines
cd = src.GetCellData()
for k in range(cd.GetNumberOfArrays()):
    a = cd.GetAbstractArray(k)
    b = numpy_to_vtk(np.ascontiguousarray(vtk_to_numpy(a)[cell_kept]), deep=1)
    b.SetName(a.GetName())
    out.GetCellData().AddArray(b)
out.GetFieldData().ShallowCopy(src.GetFieldData())
"""


class RunError(Exception):
    """Bad run folder or data: exit status 1."""


class UsageError(Exception):
    """Bad option: exit status 2."""


class HelpRequested(Exception):
    """-h / --help: the usage, exit status 0."""


def label_colour(label):
    """crumble-render's colour of a fragment label: the splitmix64 finaliser of the label (taken
    as unsigned 32-bit, as the C++ casts it) modulo 20 onto Kelly's colours, as RGB in [0, 1]."""
    z = label & 0xFFFFFFFF
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    z ^= z >> 31
    hex_rgb = KELLY[z % len(KELLY)]
    return [int(hex_rgb[i:i + 2], 16) / 255.0 for i in (0, 2, 4)]


def parse_options(args):
    """The options as a dict; raises UsageError naming the bad option."""
    opts = {"run": None, "only_broken": False, "cut": None, "contacts": False,
            "screenshot": None, "size": None}
    it = iter(args)
    for a in it:
        key, eq, value = a.partition("=")
        if key in ("--cut", "--screenshot", "--size") and not eq:
            value = next(it, None)
            if value is None:
                raise UsageError(f"{key} needs a value")
        if a == "--only-broken":
            opts["only_broken"] = True
        elif a == "--contacts":
            opts["contacts"] = True
        elif key == "--cut":
            if value not in ("x", "y", "z"):
                raise UsageError(f"--cut must be x, y or z, got '{value}'")
            opts["cut"] = value
        elif key == "--screenshot":
            if not value.lower().endswith(".png"):
                raise UsageError(f"--screenshot must name a .png file, got '{value}'")
            opts["screenshot"] = value
        elif key == "--size":
            w, _, h = value.partition("x")
            if not (w.isdigit() and h.isdigit() and 16 <= int(w) <= 16384
                    and 16 <= int(h) <= 16384):
                raise UsageError(f"--size must be WxH with 16 <= W, H <= 16384, got '{value}'")
            opts["size"] = (int(w), int(h))
        elif a in ("-h", "--help"):
            raise HelpRequested(__doc__.strip())
        elif a.startswith("-"):
            raise UsageError(f"unknown option '{a}'; allowed: --only-broken, --cut x|y|z, "
                             "--contacts, --screenshot FILE.png, --size WxH")
        elif opts["run"] is None:
            opts["run"] = a
        else:
            raise UsageError(f"a second run folder '{a}': give one folder")
    if opts["size"] is not None and opts["screenshot"] is None:
        raise UsageError("--size sets the size of the --screenshot picture: give --screenshot too")
    opts["size"] = opts["size"] or (800, 600)  # crumble-render's default
    if opts["run"] is None:
        opts["run"] = os.environ.get("CRUMBLE_RUN") or os.getcwd()
    return opts


def collection_files(pvd):
    """The data files a .pvd collection lists, in order, as absolute paths."""
    try:
        root = ET.parse(pvd).getroot()
    except (OSError, ET.ParseError) as e:
        raise RunError(f"{pvd}: not a readable .pvd collection ({e})") from e
    folder = os.path.dirname(pvd)
    return [os.path.join(folder, d.get("file")) for d in root.iter("DataSet")]


def read_polydata(path):
    reader = vtkXMLPolyDataReader()
    failed = []
    reader.AddObserver("ErrorEvent", lambda *_: failed.append(True))
    reader.SetFileName(path)
    reader.Update()
    if failed:
        # Measured on Debian 12: ParaView 5.11 with libexpat1 2.5.0-1+deb12u5 fails on VTK XML
        # files with appended raw data beyond a few kB (with deb12u1 it reads them). crumble
        # writes its data inline, which reads with both; frames from another writer may not.
        raise RunError(f"{path}: ParaView cannot read this VTK PolyData file; if the file is "
                       "complete and has <AppendedData>, that is the cause: ParaView 5.11 with "
                       "Debian 12's libexpat1 2.5.0-1+deb12u5 fails on appended raw data (crumble "
                       "writes its frames inline; rewrite the file with inline binary data)")
    return reader.GetOutput()


def run_files(opts):
    """Checks the run folder; returns the .pvd collections to load and the last frame's file."""
    run = os.path.abspath(opts["run"])
    if not os.path.isdir(run):
        raise RunError(f"{run}: no such folder (give the folder that `crumble run --out` wrote)")
    frames = os.path.join(run, "frames.pvd")
    if not os.path.isfile(frames):
        raise RunError(f"{run}: no frames.pvd here; is it a crumble run folder with frames on "
                       "([output] frames_every or frames_every_strain)?")
    listed = collection_files(frames)
    if not listed:
        raise RunError(f"{frames} lists no frame yet")
    if not os.path.isfile(listed[-1]):
        raise RunError(f"{listed[-1]}: missing, but listed in {frames}")
    walls = os.path.join(run, "walls.pvd")
    contacts = os.path.join(run, "contacts.pvd")
    if opts["contacts"] and not os.path.isfile(contacts):
        raise RunError(f"--contacts: {contacts} does not exist; run crumble with "
                       "`[output] frame_contacts = true` to write the contact network")
    return {
        "run": run,
        "frames": frames,
        "last_frame": listed[-1],
        # an empty collection (no box walls, no contacts) would only make the reader complain
        "walls": walls if os.path.isfile(walls) and collection_files(walls) else None,
        "contacts": contacts if os.path.isfile(contacts) and collection_files(contacts) else None,
    }


def specimen(last_frame):
    """Bounds of the balls as spheres (m, xmin, xmax, ymin, ...), the mean radius (m) and the
    sorted fragment labels of the last frame."""
    data = read_polydata(last_frame)
    pd = data.GetPointData()
    if data.GetNumberOfPoints() == 0 or pd.GetArray("radius") is None:
        raise RunError(f"{last_frame}: no balls (points with a \"radius\" array)")
    if pd.GetArray("fragment") is None:
        raise RunError(f"{last_frame}: no \"fragment\" array, so no fragment colours")
    x = vtk_to_numpy(data.GetPoints().GetData())
    r = vtk_to_numpy(pd.GetArray("radius"))
    bounds = []
    for a in range(3):
        bounds += [float((x[:, a] - r).min()), float((x[:, a] + r).max())]
    labels = sorted({int(v) for v in vtk_to_numpy(pd.GetArray("fragment"))})
    return bounds, float(r.mean()), labels


def make_selection(reader, opts):
    """The balls to draw: the frames themselves, or the ProgrammableFilter of SELECT_BALLS."""
    if not opts["only_broken"] and opts["cut"] is None:
        return reader
    cut_axis = "xyz".index(opts["cut"]) if opts["cut"] else -1
    sel = pv.ProgrammableFilter(registrationName="selected balls", Input=reader)
    sel.OutputDataSetType = "vtkPolyData"
    sel.Script = (f"ONLY_BROKEN = {opts['only_broken']}\nCUT_AXIS = {cut_axis}\n"
                  + SELECT_BALLS)
    return sel


def show_balls(source, view, labels):
    """Point Gaussian spheres: the Sphere preset draws each point as a shaded sphere impostor
    whose radius is GaussianRadius x the "radius" array when no scale transfer function is
    used, so GaussianRadius = 1 draws the true radius."""
    d = pv.Show(source, view)
    d.SetRepresentationType("Point Gaussian")
    d.ShaderPreset = "Sphere"
    d.ScaleByArray = 1
    d.SetScaleArray = ["POINTS", "radius"]
    d.UseScaleFunction = 0
    d.GaussianRadius = 1.0
    pv.ColorBy(d, ("POINTS", "fragment"))
    # Categorical: one annotation per fragment label of the last frame. Bonds only break, so a
    # fragment of an earlier frame is a union of last-frame fragments and carries the smallest
    # of their labels: these annotations cover every frame.
    lut = pv.GetColorTransferFunction("fragment")
    lut.InterpretValuesAsCategories = 1
    lut.Annotations = [str(v) for label in labels for v in (label, label)]
    lut.IndexedColors = [c for label in labels for c in label_colour(label)]
    d.SetScalarBarVisibility(view, False)  # one entry per fragment: too many to read
    return d


def show_bonds(source, view):
    """Intact bonds only: bond_intact is 1 on intact bonds, 0 on broken ones and 255 on the
    ball (vertex) cells, so keeping exactly 1 hides broken bonds and balls."""
    intact = pv.Threshold(registrationName="intact bonds", Input=source)
    intact.Scalars = ["CELLS", "bond_intact"]
    intact.LowerThreshold = 1
    intact.UpperThreshold = 1
    intact.ThresholdMethod = "Between"
    d = pv.Show(intact, view)
    d.SetRepresentationType("Surface")
    d.LineWidth = 2.0
    pv.ColorBy(d, ("CELLS", "sigma_ratio"))
    lut = pv.GetColorTransferFunction("sigma_ratio")
    lut.ApplyPreset("Inferno (matplotlib)", True)
    # A fixed 0..1 range: 1 is the bond's strength, so colours compare across frames and runs.
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RescaleTransferFunction(0.0, 1.0)
    d.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "bond sigma / sigma_c"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]  # on the white background
    bar.RangeLabelFormat = "%.1f"
    # at the right edge, beside the specimen (the camera fits its bounding sphere to the height)
    bar.WindowLocation = "Any Location"
    bar.Position = [0.86, 0.05]
    bar.ScalarBarLength = 0.3
    return d


def show_walls(pvd, view):
    walls = pv.PVDReader(registrationName="walls.pvd", FileName=pvd)
    d = pv.Show(walls, view)
    d.SetRepresentationType("Surface")
    d.ColorArrayName = ["POINTS", ""]  # one solid colour, not the "wall" index
    d.AmbientColor = d.DiffuseColor = [0.75, 0.75, 0.8]
    d.Opacity = 0.1  # the balls stay visible through the front walls
    return d


def show_contacts(pvd, view, mean_radius, visible):
    """Tubes of radius k x normal_force, k fixed by the strongest contact of the last frame
    (its tube is 0.3 mean ball radii thick), so a radius means the same force in every frame.
    The Tube filter's "By Absolute Scalar" takes the scalar as the radius itself (m), hence the
    tube_radius array. Colour: sliding contacts (shear force at the Coulomb limit) green, the
    others grey."""
    contacts = pv.PVDReader(registrationName="contacts.pvd", FileName=pvd)
    files = collection_files(pvd)
    last = read_polydata(files[-1]).GetPointData().GetArray("normal_force")
    f_max = float(vtk_to_numpy(last).max()) if last is not None and last.GetNumberOfTuples() else 0.0
    k = 0.3 * mean_radius / (f_max if f_max > 0.0 else 1.0)  # m/N
    radius = pv.Calculator(registrationName="tube radius", Input=contacts)
    radius.AttributeType = "Point Data"
    radius.ResultArrayName = "tube_radius"
    radius.Function = f"{k!r} * normal_force"
    tubes = pv.Tube(registrationName="contact tubes", Input=radius)
    tubes.Scalars = ["POINTS", "tube_radius"]
    tubes.VaryRadius = "By Absolute Scalar"
    tubes.NumberofSides = 8
    d = pv.Show(tubes, view)
    pv.ColorBy(d, ("CELLS", "sliding"))
    lut = pv.GetColorTransferFunction("sliding")
    lut.InterpretValuesAsCategories = 1
    lut.Annotations = ["0", "sticking", "1", "sliding"]
    lut.IndexedColors = [0.45, 0.45, 0.45, 0.1, 0.8, 0.1]
    d.SetScalarBarVisibility(view, False)
    if not visible:
        pv.Hide(tubes, view)
    return d


def set_camera(view, bounds):
    """crumble-render's camera: from -y, turned 30 deg about z towards +x (VTK Azimuth) and 20
    deg above the x-y plane (Elevation), z up, then reset to the balls' bounds with the default
    30 deg view angle (the bounding sphere fills the view height)."""
    az, el = math.radians(30.0), math.radians(20.0)
    direction = [math.cos(el) * math.sin(az), -math.cos(el) * math.cos(az), math.sin(el)]
    up = [-math.sin(el) * math.sin(az), math.sin(el) * math.cos(az), math.cos(el)]
    view.CameraParallelProjection = 0
    view.CameraViewAngle = 30.0
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraPosition = direction
    view.CameraViewUp = up
    view.ResetCamera(*bounds)


def last_time(reader):
    times = reader.TimestepValues
    return float(times[-1]) if hasattr(times, "__len__") and len(times) else float(times or 0.0)


def open_run(opts):
    files = run_files(opts)
    bounds, mean_radius, labels = specimen(files["last_frame"])
    view = pv.GetActiveViewOrCreate("RenderView")
    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 1

    reader = pv.PVDReader(registrationName="frames.pvd", FileName=files["frames"])
    balls = make_selection(reader, opts)
    show_balls(balls, view, labels)
    show_bonds(balls, view)
    if files["walls"]:
        show_walls(files["walls"], view)
    if files["contacts"]:
        show_contacts(files["contacts"], view, mean_radius, opts["contacts"])
    pv.SetActiveSource(balls)

    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = last_time(reader)
    pv.Render(view)  # paraview.simple resets the camera to all visible data at a first render
    set_camera(view, bounds)
    pv.Render(view)

    state = os.path.join(files["run"], "crumble.pvsm")
    try:
        # removed first, so that a file found afterwards is this state, not an older one
        if os.path.exists(state):
            os.remove(state)
        pv.SaveState(state)
    except OSError as e:
        raise RunError(f"{state}: cannot write the state file ({e.strerror})") from e
    if not os.path.isfile(state):
        raise RunError(f"{state}: the state file was not written (is the folder writable?)")
    print(f"open_run: {files['run']}: time {scene.AnimationTime:.6g} s, "
          f"{len(labels)} fragments; state {state}")

    if opts["screenshot"]:
        # A batch picture like crumble-render's: the orientation axes are a widget of the
        # interactive view and stay out of it (the saved state keeps them).
        view.OrientationAxesVisibility = 0
        pv.SaveScreenshot(opts["screenshot"], view, ImageResolution=list(opts["size"]),
                          TransparentBackground=0)
        view.OrientationAxesVisibility = 1
        if not os.path.isfile(opts["screenshot"]):
            raise RunError(f"{opts['screenshot']}: the screenshot was not written")
        print(f"open_run: wrote {opts['screenshot']} ({opts['size'][0]}x{opts['size'][1]})")
    cam = view.GetActiveCamera()
    print("camera position %.17g %.17g %.17g focal %.17g %.17g %.17g view_up %.17g %.17g %.17g "
          "view_angle %.17g" % (*cam.GetPosition(), *cam.GetFocalPoint(), *cam.GetViewUp(),
                                cam.GetViewAngle()))


def main():
    in_gui = paraview.fromGUI or not sys.argv or sys.argv[0] == ""
    args = shlex.split(os.environ.get("CRUMBLE_RUN_OPTIONS", "")) if in_gui else sys.argv[1:]
    try:
        open_run(parse_options(args))
    except HelpRequested as e:
        print(e)
    except (UsageError, RunError) as e:
        if in_gui:
            raise RuntimeError(f"open_run: {e}") from None
        print(f"open_run: {e}", file=sys.stderr)
        sys.exit(2 if isinstance(e, UsageError) else 1)


main()
