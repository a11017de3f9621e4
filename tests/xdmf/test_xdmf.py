#!/usr/bin/python3
"""XDMF of a real run read back by a real reader (ctest: xdmf_roundtrip).

  test_xdmf.py DENSUS DENSUS_XDMF XDMF_DUMP SOURCE_DIR

Runs a tiny lubricated scene (200 spheres, 400 shear steps, particle and pair frames every 100 steps),
writes run.xdmf with densus-xdmf, reads it with libXdmf 3 (xdmf_dump, the reference XDMF library behind
ParaView's Xdmf3 readers) and compares every particle frame (point count, positions, radius, velocity,
id, body, time) with run.h5 read by h5py. Pair geometry: the export writes `position_i`, so run.xdmf has
one 2-node line per /pairs row (sphere pairs and sphere-plate rows), ends x_i and x_i + branch (a plate
row ends on the plate plane); a copy of run.h5 given `segment` (2P x 3, preferred by the writer) must give
the same lines. The run loop itself writes run.xdmf beside run.h5.
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

DENSUS, DENSUS_XDMF, XDMF_DUMP, SOURCE = sys.argv[1:5] if len(sys.argv) >= 5 else (None,) * 4
WORK = None


def dump(xdmf):
    """Parse xdmf_dump's output: a list of grids, each a dict with its arrays."""
    out = subprocess.run([XDMF_DUMP, xdmf], capture_output=True, text=True, check=True).stdout
    grids = []
    for line in out.splitlines():
        w = line.split()
        if w[0] == "grid":
            grids.append({"collection": w[1], "name": w[2], "time": float(w[4]), "points": int(w[6]),
                          "cells": int(w[8]), "geometry": np.array(w[10:], float).reshape(-1, 3)})
        elif w[0] == "connectivity":
            grids[-1]["connectivity"] = np.array(w[1:], int)
        elif w[0] == "attribute":
            grids[-1][w[1]] = np.array(w[3:], float)
    return grids


def add_segment(path):
    """Give every /pairs frame `segment` (2P x 3: x_i, x_i + branch per row) from its position_i."""
    with h5py.File(path, "r+") as f:
        for name in f["pairs"]:
            p = f["pairs"][name]
            xi = p["position_i"][:]
            seg = np.empty((2 * len(xi), 3))
            seg[0::2], seg[1::2] = xi, xi + p["branch"][:]
            p["segment"] = seg


class Roundtrip(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.run_dir = os.path.join(WORK, "run")
        cmd = [DENSUS, "run", os.path.join(SOURCE, "scenes/shear_lub.toml"), "--out", cls.run_dir, "--threads", "1",
               "--quiet"]
        for kv in ("particles.count=200", "run.steps=400", "run.snapshot_interval=100", "run.observe_interval=100",
                   "output.pairs_interval=100", "output.progress=false"):
            cmd += ["--set", kv]
        subprocess.run(cmd, check=True, capture_output=True)

    def xdmf_of(self, h5):
        out = subprocess.run([DENSUS_XDMF, h5], capture_output=True, text=True, check=True).stdout
        return h5[:-3] + ".xdmf", out

    def test_run_writes_its_xdmf(self):
        xdmf = os.path.join(self.run_dir, "run.xdmf")
        self.assertTrue(os.path.exists(xdmf))
        self.assertTrue(os.path.exists(xdmf + ".h5"))  # its index: the frames' views, connectivity, line ends
        collections = [x["collection"] for x in dump(xdmf)]
        self.assertEqual(collections.count("particles"), 5)
        self.assertEqual(collections.count("pairs"), 4)

    def test_particles_every_frame(self):
        xdmf, msg = self.xdmf_of(os.path.join(self.run_dir, "run.h5"))
        self.assertIn("5 particle frames, 4 pair frames, 0 pair frames without geometry", msg)
        grids = [x for x in dump(xdmf) if x["collection"] == "particles"]
        with h5py.File(os.path.join(self.run_dir, "run.h5"), "r") as f:
            g = f["particles/grains"]
            frames, n = g["radius/value"].shape
            self.assertEqual([x["collection"] for x in grids], ["particles"] * frames)
            for k, x in enumerate(grids):
                self.assertEqual(x["points"], n)
                self.assertEqual(x["cells"], n)
                self.assertEqual(x["time"], g["position/time"][k])
                np.testing.assert_array_equal(x["radius"], g["radius/value"][k])
                np.testing.assert_array_equal(x["geometry"], g["position/value"][k])
                np.testing.assert_array_equal(x["velocity"], g["velocity/value"][k].ravel())
                np.testing.assert_array_equal(x["force"], g["force/value"][k].ravel())
                np.testing.assert_array_equal(x["id"], g["id/value"][k])
                np.testing.assert_array_equal(x["body"], g["body/value"][k])
                self.assertEqual(sorted(x["connectivity"]), list(range(n)))  # every sphere is one vertex cell
            self.assertGreater(len(set(g["radius/value"][0])), n // 2)  # distinct radii: order is checked

    def check_pairs(self, kind):
        h5 = os.path.join(WORK, f"{kind}.h5")
        shutil.copy(os.path.join(self.run_dir, "run.h5"), h5)
        if kind == "segment":
            add_segment(h5)
        xdmf, msg = self.xdmf_of(h5)
        self.assertIn("4 pair frames, 0 pair frames without geometry", msg)
        grids = [x for x in dump(xdmf) if x["collection"] == "pairs"]
        self.assertEqual(len(grids), 4)
        with h5py.File(h5, "r") as f:
            for x, name in zip(grids, sorted(f["pairs"])):
                p = f["pairs"][name]
                m = len(p["gap"])
                self.assertEqual((x["cells"], x["points"]), (m, 2 * m))
                self.assertEqual(x["time"], p.attrs["time"])
                ends = x["geometry"][x["connectivity"]].reshape(m, 2, 3)
                xi = p["segment"][0::2] if kind == "segment" else p["position_i"][:]
                np.testing.assert_allclose(ends[:, 0], xi, rtol=0, atol=1e-15)
                np.testing.assert_allclose(ends[:, 1] - ends[:, 0], p["branch"][:], rtol=1e-12, atol=1e-15)
                np.testing.assert_array_equal(x["gap"], p["gap"][:])
                np.testing.assert_array_equal(x["f_contact"], p["f_contact"][:].ravel())
                np.testing.assert_array_equal(x["contact"], p["contact"][:])
                np.testing.assert_array_equal(x["id_j"], p["id_j"][:])
                plate = p["id_j"][:] < 0  # sphere-plate rows: lines from the centre to the plate plane
                self.assertGreater(plate.sum(), 0)
                plane = np.asarray(p.attrs["plate_y"])[np.where(p["id_j"][plate] == -1, 0, 1)]
                np.testing.assert_allclose(ends[plate, 1, 1], plane, rtol=0, atol=1e-14)

    def test_pairs_from_segment(self):
        self.check_pairs("segment")

    def test_pairs_from_position_i(self):
        self.check_pairs("position_i")

    def test_bad_file_is_named(self):
        bad = os.path.join(WORK, "not.h5")
        with open(bad, "w") as f:
            f.write("not hdf5")
        r = subprocess.run([DENSUS_XDMF, bad], capture_output=True, text=True)
        self.assertEqual(r.returncode, 1)
        self.assertIn(bad, r.stderr)
        self.assertFalse(os.path.exists(os.path.join(WORK, "not.xdmf")))
        self.assertFalse(os.path.exists(os.path.join(WORK, "not.xdmf.h5")))


if __name__ == "__main__":
    if None in (DENSUS, DENSUS_XDMF, XDMF_DUMP, SOURCE):
        sys.exit(__doc__)
    with tempfile.TemporaryDirectory() as WORK:
        unittest.main(argv=sys.argv[:1])
