"""Writes a synthetic contact network beside the frames of a run folder, in the layout crumble
writes with `[output] frame_contacts = true` (src/io/vtk_frames.hpp): RUN/contacts.pvd listing
frames/contacts_NNNNNN.vtp, two points per contact (the ball centres), one line per contact.

    pvpython tests/viz/data/make_contacts.py RUN

The contacts are the frame's bond pairs (every ball pair the test scene joins), with normal force
FORCE_STEP x (k + 1) for contact k, so the tubes differ in radius; contact k slides when k is odd.
Not physics: it only gives open_run.py a contacts file to draw.
"""
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLPolyDataWriter

FORCE_STEP = 1.0  # N


def array(values, name, vtk_type=None):
    a = numpy_to_vtk(np.ascontiguousarray(values), deep=1, array_type=vtk_type)
    a.SetName(name)
    return a


def contacts_of(frame):
    x = vtk_to_numpy(frame.GetPoints().GetData())
    ends = vtk_to_numpy(frame.GetLines().GetConnectivityArray()).reshape(-1, 2)
    n = len(ends)
    out = vtkPolyData()
    points = vtkPoints()
    points.SetData(array(x[ends.ravel()], "points"))
    out.SetPoints(points)
    lines = vtkCellArray()
    lines.SetData(numpy_to_vtkIdTypeArray(np.arange(0, 2 * n + 1, 2, dtype=np.int64), deep=1),
                  numpy_to_vtkIdTypeArray(np.arange(2 * n, dtype=np.int64), deep=1))
    out.SetLines(lines)
    fn = FORCE_STEP * (np.arange(n) + 1.0)
    agg = vtk_to_numpy(frame.GetPointData().GetArray("agglomerate"))
    cd = out.GetCellData()
    cd.AddArray(array(ends[:, 0].astype(np.int32), "ball_i"))
    cd.AddArray(array(ends[:, 1].astype(np.int32), "ball_j"))
    cd.AddArray(array(fn, "normal_force"))
    cd.AddArray(array(0.5 * fn, "shear_force"))
    cd.AddArray(array((np.arange(n) % 2).astype(np.uint8), "sliding"))
    cd.AddArray(array((agg[ends[:, 0]] == agg[ends[:, 1]]).astype(np.uint8), "same_agglomerate"))
    out.GetPointData().AddArray(array(np.repeat(fn, 2), "normal_force"))
    out.GetFieldData().ShallowCopy(frame.GetFieldData())
    return out


def main(run):
    root = ET.parse(os.path.join(run, "frames.pvd")).getroot()
    entries = []
    for d in root.iter("DataSet"):
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(os.path.join(run, d.get("file")))
        reader.Update()
        name = d.get("file").replace("frame_", "contacts_")
        writer = vtkXMLPolyDataWriter()
        writer.SetFileName(os.path.join(run, name))
        writer.SetInputData(contacts_of(reader.GetOutput()))
        # ASCII, not VTK's default appended data, which Debian 12's ParaView 5.11 with libexpat1
        # 2.5.0-1+deb12u5 cannot read beyond a few kB (viz/README.md)
        writer.SetDataModeToAscii()
        if writer.Write() != 1:
            sys.exit(f"make_contacts: cannot write {name}")
        entries.append(f'    <DataSet timestep="{d.get("timestep")}" part="0" file="{name}"/>')
    with open(os.path.join(run, "contacts.pvd"), "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                "  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")


main(sys.argv[1])
