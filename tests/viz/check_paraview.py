"""The picture and state checks of tests/viz/test_paraview.sh (run with pvpython under xvfb-run).

    pvpython tests/viz/check_paraview.py WORK

WORK holds what test_paraview.sh made: run/ (crumble's run of tests/viz/data/fragments_scene.toml),
run_contacts/ (a copy with a synthetic contacts.pvd), the PNGs and the logs of open_run.py
(NAME.log beside NAME.png) and crumble-render (render.log). Prints one line per check and exits
1 at the first failure, naming the check.
"""
import colorsys
import math
import os
import re
import shutil
import sys

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

WORK = sys.argv[1]
RUN = os.path.join(WORK, "run")
LAST_FRAME = os.path.join(RUN, "frames", "frame_000300.vtp")

# The scene's fragments at the last frame (label = smallest ball index) and their colours under
# crumble-render's rule: splitmix64(0), (1), (7) modulo 20 are 0, 9 and 4, Kelly's amber, strong
# blue and vivid red (the list in viz/render_frame.cpp). Worked out from the rule, not read
# from either tool.
EXPECTED_COLOUR = {0: (0xFF, 0xB3, 0x00), 1: (0x00, 0x53, 0x8A), 7: (0xC1, 0x00, 0x20)}

# A pixel "shows" a colour when its hue is within HUE_TOL of the colour's hue: the sphere shading
# scales RGB (hue unchanged) and the 10%-opaque walls and the highlight mix in grey/white (hue
# nearly unchanged); 8 bits per channel move the hue of dark pixels, hence also MIN_VALUE.
HUE_TOL = 12.0  # degrees; the three expected hues are >= 150 degrees apart
MIN_SATURATION = 0.35  # below: grey walls, white background, black bond lines
MIN_VALUE = 0.2  # below: the dark rim of the shaded spheres, where the hue is unreliable
# (b) The coloured share of a fragment's expected disc area lies in [DISC_MIN, DISC_MAX]: the
# sphere shading darkens the rim below MIN_VALUE (on about 30% of the disc for the dark blue
# #00538A) and the bond lines cover a little; antialiasing adds at most a one-pixel ring. A
# Points rendering (a few pixels per ball) gives about 0.05 and balls drawn at twice their
# radius about 2 (4 times the area, less where the larger discs overlap), so both fail.
DISC_MIN, DISC_MAX = 0.5, 1.15
ABSENT_MAX = 0.01  # (c) share of a removed fragment's disc area still in its colour


def fail(check, message):
    print(f"check_paraview: FAIL {check}: {message}")
    sys.exit(1)


def ok(check, message):
    print(f"check_paraview: ok   {check}: {message}")


def read_frame(path):
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    data = reader.GetOutput()
    pd, cd = data.GetPointData(), data.GetCellData()
    n = data.GetNumberOfPoints()
    return {
        "x": vtk_to_numpy(data.GetPoints().GetData()),
        "r": vtk_to_numpy(pd.GetArray("radius")),
        "fragment": vtk_to_numpy(pd.GetArray("fragment")),
        "agglomerate": vtk_to_numpy(pd.GetArray("agglomerate")),
        "bonds": vtk_to_numpy(data.GetLines().GetConnectivityArray()).reshape(-1, 2),
        "intact": vtk_to_numpy(cd.GetArray("bond_intact"))[n:],
    }


def read_camera(log):
    """The camera line that open_run.py and crumble-render print."""
    with open(log) as f:
        m = re.search(r"camera position (\S+) (\S+) (\S+) focal (\S+) (\S+) (\S+) "
                      r"view_up (\S+) (\S+) (\S+) view_angle (\S+)", f.read())
    if not m:
        fail("camera", f"{log} has no camera line")
    v = [float(g) for g in m.groups()]
    return {"position": np.array(v[0:3]), "focal": np.array(v[3:6]), "up": np.array(v[6:9]),
            "angle": v[9]}


def read_png(path):
    """RGB as float in [0, 1], shape (height, width, 3), row 0 at the bottom (VTK's order)."""
    if not os.path.isfile(path):
        fail("screenshot", f"{path} was not written")
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    img = reader.GetOutput()
    w, h, _ = img.GetDimensions()
    a = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)
    return a[:, :, :3].astype(float) / 255.0


def hsv(img):
    """Hue in degrees, saturation and value of every pixel (vectorised colorsys)."""
    mx, mn = img.max(axis=2), img.min(axis=2)
    d = np.where(mx > mn, mx - mn, 1.0)
    r, g, b = img[:, :, 0], img[:, :, 1], img[:, :, 2]
    hue = np.where(mx == r, (g - b) / d % 6.0, np.where(mx == g, (b - r) / d + 2.0,
                                                         (r - g) / d + 4.0)) * 60.0
    sat = np.where(mx > 0, (mx - mn) / np.where(mx > 0, mx, 1.0), 0.0)
    return hue, sat, mx


def shows(img, rgb):
    """Mask of the pixels showing colour rgb (0-255 ints)."""
    hue, sat, val = hsv(img)
    target = colorsys.rgb_to_hsv(*[c / 255.0 for c in rgb])[0] * 360.0
    dh = np.abs((hue - target + 180.0) % 360.0 - 180.0)
    return (dh <= HUE_TOL) & (sat >= MIN_SATURATION) & (val >= MIN_VALUE)


def project(cam, shape):
    """World point (m) -> (column, row from the bottom, pixels per m at its depth): VTK's
    perspective camera, the view angle spanning the image height."""
    h, w = shape[:2]
    ahead = cam["focal"] - cam["position"]
    ahead /= np.linalg.norm(ahead)
    up = cam["up"] - ahead * np.dot(cam["up"], ahead)
    up /= np.linalg.norm(up)
    right = np.cross(ahead, up)
    f = 0.5 * h / math.tan(math.radians(cam["angle"]) / 2.0)  # pixels at unit depth

    def to_pixel(p):
        rel = np.asarray(p) - cam["position"]
        z = float(np.dot(rel, ahead))
        return 0.5 * w + f * np.dot(rel, right) / z, 0.5 * h + f * np.dot(rel, up) / z, f / z
    return to_pixel


def disc_masks(frame, cam, shape):
    """Per fragment label, the union of its balls' discs in the picture (pixel centres within
    the projected radius of a centre): a ball drawn at its true radius covers exactly this."""
    to_pixel = project(cam, shape)
    rows, cols = np.mgrid[0:shape[0], 0:shape[1]] + 0.5
    masks = {}
    for i in range(len(frame["r"])):
        u, v, scale = to_pixel(frame["x"][i])
        disc = (cols - u) ** 2 + (rows - v) ** 2 <= (scale * frame["r"][i]) ** 2
        label = int(frame["fragment"][i])
        masks[label] = masks.get(label, False) | disc
    return masks


def check_camera(frame):
    ours, theirs = read_camera(os.path.join(WORK, "all.log")), read_camera(
        os.path.join(WORK, "render.log"))
    size = float(np.ptp(frame["x"], axis=0).max())  # m, sets the scale of "equal"
    # Both compute the camera with VTK's own double arithmetic (two VTK builds), so they agree
    # to rounding; 1e-9 of the specimen is far below a pixel.
    for key in ("position", "focal", "up"):
        scale = 1.0 if key == "up" else size
        if np.abs(ours[key] - theirs[key]).max() > 1e-9 * scale:
            fail("camera", f"{key} {ours[key]} differs from crumble-render's {theirs[key]}")
    if ours["angle"] != theirs["angle"]:
        fail("camera", f"view angle {ours['angle']} differs from crumble-render's")
    ok("camera", "open_run.py's camera equals crumble-render's")
    return ours


def check_colours_and_discs(img, masks, name):
    for label, rgb in EXPECTED_COLOUR.items():
        if label not in masks:
            fail("(a) colours", f"the scene has no fragment {label} at the last frame")
        area = int(masks[label].sum())
        seen = shows(img, rgb)
        inside = int((seen & masks[label]).sum())
        if inside == 0:
            fail("(a) colours", f"{name}: fragment {label}'s palette colour #%02X%02X%02X is not "
                 "drawn where its balls are" % rgb)
        share = int(seen.sum()) / area
        if not DISC_MIN <= share <= DISC_MAX:
            fail("(b) discs", f"{name}: fragment {label}: {int(seen.sum())} pixels of its colour, "
                 f"{share:.3f} of the {area} pixels its balls cover at their true radius "
                 f"(allowed {DISC_MIN} to {DISC_MAX})")
        ok("(a)+(b)", f"{name}: fragment {label} #%02X%02X%02X, {share:.3f} of its disc area "
           "(%d px)" % (*rgb, area))


def check_selection(name, masks, removed):
    """(c): the fragments in `removed` are not drawn, the others are, in the picture NAME."""
    img = read_png(os.path.join(WORK, name + ".png"))
    for label, rgb in EXPECTED_COLOUR.items():
        area = int(masks[label].sum())
        inside = int((shows(img, rgb) & masks[label]).sum()) / area
        if label in removed and inside > ABSENT_MAX:
            fail("(c) selection", f"{name}: fragment {label} should be removed, yet {inside:.3f} "
                 "of its disc area shows its colour")
        if label not in removed and inside < DISC_MIN:
            fail("(c) selection", f"{name}: fragment {label} should be drawn, yet only "
                 f"{inside:.3f} of its disc area shows its colour")
    ok("(c) selection", f"{name}: fragments {sorted(removed)} removed, the others drawn")


def check_broken_bonds_hidden(img, frame, cam):
    """(c): a broken bond joins two balls now apart; the middle of its segment lies in the gap
    between their discs, where a drawn line (2 px, dark) would show. Intact bond lines are
    drawn there too if the threshold is lost, so the gap must stay light."""
    to_pixel = project(cam, img.shape)
    broken = frame["bonds"][frame["intact"] == 0]
    if len(broken) == 0:
        fail("(c) broken bonds", "the scene broke no bond, so the check could not fail")
    value = img.max(axis=2)
    for i, j in broken:
        u, v, _ = to_pixel(0.5 * (frame["x"][i] + frame["x"][j]))
        window = value[int(v) - 2:int(v) + 3, int(u) - 2:int(u) + 3]  # 5 x 5 px around it
        if window.min() < 0.6:  # background and walls are > 0.8, a bond line is < 0.3
            fail("(c) broken bonds", f"a dark line crosses the gap of broken bond {i}-{j} at "
                 f"pixel ({u:.0f}, {v:.0f}): broken bonds are drawn")
    ok("(c) broken bonds", f"the {len(broken)} broken bonds are not drawn")


def check_contacts():
    green = (0x1A, 0xCC, 0x1A)  # open_run.py's sliding-contact colour (0.1, 0.8, 0.1)
    shown = int(shows(read_png(os.path.join(WORK, "contacts.png")), green).sum())
    hidden = int(shows(read_png(os.path.join(WORK, "contacts_hidden.png")), green).sum())
    # a sliding tube in front is tens of pixels long and several wide; none without --contacts
    if shown < 50 or hidden > 0:
        fail("contacts", f"{shown} sliding-contact pixels with --contacts (want >= 50), "
             f"{hidden} without (want 0)")
    ok("contacts", f"tubes drawn with --contacts ({shown} px of sliding contacts), hidden without")


def check_state(frame):
    """(d): crumble.pvsm loads back, its readers find the frames, it renders the same picture;
    and loaded from a moved copy of the run with data_directory, the readers follow the copy."""
    from paraview import simple as pv
    state = os.path.join(RUN, "crumble.pvsm")
    if not os.path.isfile(state):
        fail("(d) state", f"{state} was not written")
    pv.LoadState(state)
    reader = pv.FindSource("frames.pvd")
    if reader is None or os.path.realpath(reader.FileName) != os.path.realpath(
            os.path.join(RUN, "frames.pvd")):
        fail("(d) state", f"{state}: no reader 'frames.pvd' of {RUN}/frames.pvd")
    view = pv.GetActiveView()
    view.OrientationAxesVisibility = 0  # as in open_run.py's screenshots
    again = os.path.join(WORK, "state.png")
    pv.SaveScreenshot(again, view, ImageResolution=[800, 600], TransparentBackground=0)
    a, b = read_png(os.path.join(WORK, "all.png")), read_png(again)
    same = float((np.abs(a - b).max(axis=2) < 2.5 / 255.0).mean())
    # same data, pipeline and renderer: only antialiasing of edges may differ
    if same < 0.99:
        fail("(d) state", f"the loaded state renders {same:.4f} of the pixels as open_run.py did "
             "(want >= 0.99)")
    ok("(d) state", f"{state} loads and renders the same picture ({same:.4f} of the pixels)")

    moved = os.path.join(WORK, "moved")
    shutil.copytree(RUN, moved)
    pv.ResetSession()  # LoadState keeps the sources of the state loaded before
    pv.LoadState(os.path.join(moved, "crumble.pvsm"), data_directory=moved,
                 restrict_to_data_directory=True)
    reader = pv.FindSource("frames.pvd")
    if not os.path.realpath(reader.FileName).startswith(os.path.realpath(moved) + os.sep):
        fail("(d) state", f"loaded with data_directory={moved}, the reader still reads "
             f"{reader.FileName}")
    reader.UpdatePipeline(max(reader.TimestepValues))
    n = reader.GetDataInformation().GetNumberOfPoints()
    if n != len(frame["r"]):
        fail("(d) state", f"the moved state's frames.pvd has {n} balls, not {len(frame['r'])}")
    ok("(d) state", f"a moved copy loads with data_directory ({n} balls from {moved})")


def main():
    frame = read_frame(LAST_FRAME)
    cam = check_camera(frame)
    img = read_png(os.path.join(WORK, "all.png"))
    masks = disc_masks(frame, cam, img.shape)
    check_colours_and_discs(img, masks, "open_run.py")
    # crumble-render's picture under the same rule: the two tools agree on each fragment
    check_colours_and_discs(read_png(os.path.join(WORK, "render.png")), masks, "crumble-render")
    check_broken_bonds_hidden(img, frame, cam)
    # --only-broken: fragment 0 is its whole agglomerate 0; fragments 1 and 7 are the two
    # halves of agglomerate 1. --cut x: agglomerate 1 lies above the mid plane x = 0.
    check_selection("only_broken", masks, {0})
    check_selection("cut_x", masks, {1, 7})
    check_contacts()
    check_state(frame)
    print("check_paraview: all checks passed")


main()
