"""Runs inside pvpython (ParaView's Python): reads an XDMF file with one of ParaView's readers and saves, for
every time step it offers, every block it gives (name, points, cell types, connectivity, point and cell
arrays) to an .npz file, for test_paraview.py to compare with run.h5 read by h5py.

  pvpython --force-offscreen-rendering pv_dump.py FILE.xdmf READER OUT.npz     (READER: xdmf2 or xdmf3)
"""
import sys

import numpy as np
from paraview import servermanager as sm
from paraview import simple
from vtkmodules.numpy_interface import dataset_adapter as dsa
from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet

path, kind, out = sys.argv[1:4]
reader = simple.Xdmf3ReaderS(FileName=[path]) if kind == "xdmf3" else simple.XDMFReader(FileNames=[path])
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues or [])
data = {"times": np.array(times)}


def save(prefix, block):
    d = dsa.WrapDataObject(block)
    data[prefix + "points"] = np.array(d.Points) if block.GetNumberOfPoints() else np.zeros((0, 3))
    data[prefix + "cell_types"] = np.array([block.GetCellType(c) for c in range(block.GetNumberOfCells())])
    conn = []
    for c in range(block.GetNumberOfCells()):
        ids = block.GetCell(c).GetPointIds()
        conn.append([ids.GetId(k) for k in range(ids.GetNumberOfIds())])
    data[prefix + "connectivity"] = np.array(conn, dtype=object if len({len(c) for c in conn}) > 1 else int)
    for kind_, arrays in (("point", d.PointData), ("cell", d.CellData)):
        for name in arrays.keys():
            data[f"{prefix}{kind_}:{name}"] = np.array(arrays[name])


for k, t in enumerate(times):
    reader.UpdatePipeline(t)
    obj = sm.Fetch(reader)
    blocks = []
    if obj.IsA("vtkCompositeDataSet"):
        it = obj.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            name = it.GetCurrentMetaData().Get(vtkCompositeDataSet.NAME()) if it.HasCurrentMetaData() else ""
            blocks.append((name, it.GetCurrentDataObject()))
            it.GoToNextItem()
    else:
        blocks.append(("", obj))
    data[f"t{k}/blocks"] = np.array([b[0] for b in blocks])
    for b, (name, block) in enumerate(blocks):
        save(f"t{k}/b{b}/", block)
np.savez(out, **data)
