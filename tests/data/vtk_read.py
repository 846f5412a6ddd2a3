"""Read a .vtu or .pvd with VTK's own XML readers (what ParaView uses).

usage: python vtk_read.py file.vtu   -> prints points, cells, then "name ncomp sum" per array
       python vtk_read.py file.pvd   -> prints the number of datasets, then each as above
Used by tests/io_vtk.rs when DSM_VTK_PYTHON names a Python with `vtk` (pip install vtk).
"""
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
from vtkmodules.util.numpy_support import vtk_to_numpy


def show(path):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise SystemExit("vtk reader error %d on %s" % (r.GetErrorCode(), path))
    g = r.GetOutput()
    print(g.GetNumberOfPoints(), g.GetNumberOfCells(), g.GetCellType(0) if g.GetNumberOfCells() else -1)
    pts = vtk_to_numpy(g.GetPoints().GetData())
    print("points 3 %.17e" % pts.sum())
    for data in (g.GetPointData(), g.GetCellData()):
        for k in range(data.GetNumberOfArrays()):
            a = data.GetArray(k)
            print("%s %d %.17e" % (a.GetName(), a.GetNumberOfComponents(), vtk_to_numpy(a).sum()))


p = sys.argv[1]
if p.endswith(".pvd"):
    sets = ET.parse(p).getroot().find("Collection").findall("DataSet")
    print(len(sets))
    for s in sets:
        show(os.path.join(os.path.dirname(p), s.get("file")))
else:
    show(p)
