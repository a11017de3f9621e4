#!/usr/bin/python3
"""tools/view on a real run (ctest: view_png).

  test_view.py DENSUS SOURCE_DIR

Runs a tiny lubricated scene with particle and pair frames, renders frame 2 with tools/view (pvpython,
offscreen, on a virtual display (Xvfb) without one) and checks the picture: its size, that it is not blank (the
spheres cover a good part of it), that it holds the force-chain colours (red tubes) and the speed colours
(the viridis spheres), and the line tools/view prints (the frame's step and the /pairs frame it drew).
A frame that does not exist and a directory without a run are refused with their names, writing nothing.
"""
import os
import subprocess
import sys
import tempfile
import unittest

import h5py
import matplotlib.image
import numpy as np

DENSUS, SOURCE = sys.argv[1:3] if len(sys.argv) >= 3 else (None, None)
WORK = None


class View(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.run_dir = os.path.join(WORK, "run")
        cmd = [DENSUS, "run", os.path.join(SOURCE, "scenes/shear_lub.toml"), "--out", cls.run_dir, "--threads", "1",
               "--quiet"]
        for kv in ("particles.count=200", "run.steps=400", "run.snapshot_interval=100", "run.observe_interval=100",
                   "output.pairs_interval=100", "output.progress=false"):
            cmd += ["--set", kv]
        subprocess.run(cmd, check=True, capture_output=True)
        cls.view = os.path.join(SOURCE, "tools/view")

    def test_picture(self):
        png = os.path.join(WORK, "frame2.png")
        r = subprocess.run([self.view, self.run_dir, "--frame", "2", "--out", png, "--size", "800x700"],
                           capture_output=True, text=True, timeout=240)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        with h5py.File(os.path.join(self.run_dir, "run.h5"), "r") as f:
            step = int(f["particles/grains/position/step"][2])
            pair = [n for n in f["pairs"] if f["pairs"][n].attrs["step"] == step]
        self.assertEqual(len(pair), 1)
        self.assertIn(f"frame 2 of 5, step {step};", r.stdout)
        self.assertIn(f"contact force lines from /pairs/{pair[0]}", r.stdout)
        img = matplotlib.image.imread(png)[..., :3]
        self.assertEqual(img.shape[:2], (700, 800))
        background = np.all(img > 0.97, axis=-1)
        self.assertGreater(1 - background.mean(), 0.15)  # the cell covers a good part of the picture
        red = (img[..., 0] > 0.5) & (img[..., 1] < 0.35) & (img[..., 2] < 0.35)
        self.assertGreater(red.mean(), 0.002)  # force chains
        green = (img[..., 1] > img[..., 0] + 0.15) & (img[..., 1] > img[..., 2])
        self.assertGreater(green.mean(), 0.01)  # spheres coloured by speed (viridis greens and yellows)

    def test_bad_frame(self):
        png = os.path.join(WORK, "bad.png")
        r = subprocess.run([self.view, self.run_dir, "--frame", "5", "--out", png], capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("--frame 5", r.stderr)
        self.assertIn("has 5 particle frames", r.stderr)
        self.assertFalse(os.path.exists(png))

    def test_not_a_run(self):
        empty = os.path.join(WORK, "empty")
        os.makedirs(empty, exist_ok=True)
        r = subprocess.run([self.view, empty, "--out", os.path.join(WORK, "x.png")], capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(os.path.join(empty, "run.h5"), r.stderr)


if __name__ == "__main__":
    if None in (DENSUS, SOURCE):
        sys.exit(__doc__)
    with tempfile.TemporaryDirectory() as WORK:
        unittest.main(argv=sys.argv[:1])
