#!/usr/bin/python3
"""run.xdmf opened by ParaView itself, with both of its XDMF readers (ctest: xdmf_paraview).

  test_paraview.py DENSUS SOURCE_DIR

Runs a tiny lubricated scene (200 spheres, 400 shear steps, particle and pair frames every 100 steps), reads
its run.xdmf with pvpython (Debian's paraview and python3-paraview; `tools/setup` installs them) through the
XDMF 2 reader (XDMFReader) and the XDMF 3 reader (Xdmf3ReaderS), each dumped by pv_dump.py, and compares
what ParaView shows with run.h5 read by h5py: the time steps, and at every particle frame's time N points in
N poly-vertex cells with the frame's positions and its radius, velocity, angular_velocity, force, id and body
arrays; at every /pairs frame's time one 2-point line cell per row, from x_i to x_i + branch, with the
frame's columns as cell arrays. A missing pvpython fails the test.
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

DENSUS, SOURCE = sys.argv[1:3] if len(sys.argv) >= 3 else (None, None)
WORK = None
VTK_POLY_VERTEX, VTK_POLY_LINE = 2, 4
PARTICLE_ARRAYS = {"radius", "velocity", "angular_velocity", "force", "id", "body"}


class ParaView(unittest.TestCase):
    dumps = {}

    @classmethod
    def setUpClass(cls):
        pvpython = os.environ.get("PVPYTHON") or shutil.which("pvpython")
        if not pvpython:
            raise RuntimeError("pvpython not found: install Debian's paraview and python3-paraview (tools/setup does)")
        cls.run_dir = os.path.join(WORK, "run")
        cmd = [DENSUS, "run", os.path.join(SOURCE, "scenes/shear_lub.toml"), "--out", cls.run_dir, "--threads", "1",
               "--quiet"]
        for kv in ("particles.count=200", "run.steps=400", "run.snapshot_interval=100", "run.observe_interval=100",
                   "output.pairs_interval=100", "output.progress=false"):
            cmd += ["--set", kv]
        subprocess.run(cmd, check=True, capture_output=True)
        xdmf = os.path.abspath(os.path.join(cls.run_dir, "run.xdmf"))
        for reader in ("xdmf2", "xdmf3"):
            out = os.path.join(WORK, reader + ".npz")
            r = subprocess.run([pvpython, "--force-offscreen-rendering", os.path.join(SOURCE, "tests/xdmf/pv_dump.py"),
                                xdmf, reader, out], capture_output=True, text=True, timeout=240)
            if r.returncode != 0 or "Skipping unrecognized array type" in r.stderr:
                raise RuntimeError(f"pvpython {reader} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
            cls.dumps[reader] = dict(np.load(out, allow_pickle=True))

    def blocks(self, d, k, cell_type):
        """The blocks of time step k whose cells are all of cell_type, as dicts of their arrays."""
        out = []
        for b in range(len(d[f"t{k}/blocks"])):
            prefix = f"t{k}/b{b}/"
            block = {key[len(prefix):]: v for key, v in d.items() if key.startswith(prefix)}
            if len(block["cell_types"]) and set(block["cell_types"].tolist()) == {cell_type}:
                out.append(block)
        return out

    def check_reader(self, reader):
        d = self.dumps[reader]
        times = list(d["times"])
        with h5py.File(os.path.join(self.run_dir, "run.h5"), "r") as f:
            g = f["particles/grains"]
            frames, n = g["radius/value"].shape
            pair_names = sorted(f["pairs"])
            pair_times = [f["pairs"][p].attrs["time"] for p in pair_names]
            self.assertEqual((frames, len(pair_names)), (5, 4))
            self.assertEqual(times, sorted(set(g["position/time"][:]) | set(pair_times)))
            self.assertGreater(len(set(g["radius/value"][0])), n // 2)  # distinct radii: the order is checked
            for k in range(frames):
                [p] = self.blocks(d, times.index(g["position/time"][k]), VTK_POLY_VERTEX)
                self.assertEqual(p["points"].shape, (n, 3))
                self.assertEqual(sorted(np.concatenate(p["connectivity"]).tolist()), list(range(n)))
                np.testing.assert_array_equal(p["points"], g["position/value"][k])
                self.assertEqual({key.split(":", 1)[1] for key in p if key.startswith("point:")}, PARTICLE_ARRAYS)
                for name in PARTICLE_ARRAYS:
                    np.testing.assert_array_equal(p["point:" + name], g[name + "/value"][k], err_msg=name)
            for name, t in zip(pair_names, pair_times):
                q = f["pairs"][name]
                m = len(q["gap"])
                [lines] = self.blocks(d, times.index(t), VTK_POLY_LINE)
                self.assertEqual((len(lines["cell_types"]), len(lines["points"])), (m, 2 * m))
                ends = lines["points"][np.asarray(lines["connectivity"].tolist())]  # (m, 2, 3)
                np.testing.assert_array_equal(ends[:, 0], q["position_i"][:])
                np.testing.assert_allclose(ends[:, 1] - ends[:, 0], q["branch"][:], rtol=1e-12, atol=1e-15)
                columns = {c for c in q if c not in ("position_i",)}
                self.assertEqual({key.split(":", 1)[1] for key in lines if key.startswith("cell:")}, columns)
                for c in ("gap", "f_contact", "f_lub_normal", "contact", "id_i", "id_j", "normal"):
                    np.testing.assert_array_equal(lines["cell:" + c], q[c][:], err_msg=c)
                plate = q["id_j"][:] < 0  # sphere-plate rows end on the plate plane
                self.assertGreater(plate.sum(), 0)
                plane = np.asarray(q.attrs["plate_y"])[np.where(q["id_j"][plate] == -1, 0, 1)]
                np.testing.assert_allclose(ends[plate, 1, 1], plane, rtol=0, atol=1e-14)
            # no pairs block at the particle-only times (step 0 and the run's last step)
            for t in set(g["position/time"][:]) - set(pair_times):
                self.assertEqual(self.blocks(d, times.index(t), VTK_POLY_LINE), [])

    def test_xdmf2_reader(self):
        self.check_reader("xdmf2")

    def test_xdmf3_reader(self):
        self.check_reader("xdmf3")


if __name__ == "__main__":
    if None in (DENSUS, SOURCE):
        sys.exit(__doc__)
    with tempfile.TemporaryDirectory() as WORK:
        unittest.main(argv=sys.argv[:1])
