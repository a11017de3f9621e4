"""Run: reading a run.h5 written here by h5py in the layout of docs/pairs-format.md (ctest: analysis_python)."""
import json
import os
import sys
import tempfile
import unittest

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from densus_analysis import Run, series_dir  # noqa: E402


def write(path):
    with h5py.File(path, "w") as f:
        f.create_group("parameters").attrs["scene"] = "[shear]\nnormal_stress = 750.0\n[run]\nblocks = 10\n"
        for name, val in (("strain", [0.0, 0.1, 0.2]), ("mu", [0.0, 0.5, 0.4])):
            o = f.create_group(f"observables/{name}")
            o["step"], o["time"], o["value"] = [0, 10, 20], [1.0, 1.1, 1.2], val
        o = f.create_group("observables/pore_pressure")  # a column that starts later
        o["step"], o["time"], o["value"] = [20], [1.2], [-3.0]
        g = f.create_group("particles/grains")
        ids = np.array([[0, 1, 2], [2, 0, 1]])  # the second frame reordered
        pos = np.array([[[0.0, 0, 0], [1, 1, 1], [2, 2, 2]], [[2.5, 2, 2], [0.5, 0, 0], [1.5, 1, 1]]])
        for e, v in (("position", pos), ("id", ids), ("radius", np.array([[0.1, 0.2, 0.3], [0.3, 0.1, 0.2]]))):
            g[f"{e}/value"], g[f"{e}/step"], g[f"{e}/time"] = v, [0, 20], [1.0, 1.2]
        g["box/edges/value"] = [[3.0, 4.0, 5.0], [3.0, 4.5, 5.0]]
        p = f.create_group("pairs/000000")
        p.attrs.update(step=20, time=1.2, strain=0.2, box_edges=[3.0, 4.5, 5.0], force_time=1.19, plate_y=[0.0, 4.5])
        p["id_i"], p["id_j"] = [0, 1], [1, -2]
        p["branch"] = [[1.0, 1, 1], [0, 1.5, 0]]
        q = f.create_group("fluid/000000")
        q.attrs.update(step=20, time=1.2)
        q["pressure"], q["volume"], q["vertices"] = [1.0, 2.0], [0.1, 0.2], [0, 1, 2, -1, 0, 1, 2, -2]


class ReadBack(unittest.TestCase):
    def setUp(self):
        self.d = tempfile.TemporaryDirectory()
        write(os.path.join(self.d.name, "run.h5"))
        self.run = Run(self.d.name)

    def tearDown(self):
        self.d.cleanup()

    def test_scene_and_summary(self):
        self.assertEqual(self.run.setting("shear.normal_stress"), 750.0)
        self.assertIsNone(self.run.setting("fluid.coupling"))
        self.assertIsNone(self.run.summary)
        with open(os.path.join(self.d.name, "summary.json"), "w") as f:
            json.dump({"mu": None, "status": "ok"}, f)
        self.assertEqual(self.run.summary, {"mu": None, "status": "ok"})
        with self.assertRaises(FileNotFoundError):
            Run(os.path.join(self.d.name, "nothing"))

    def test_observables(self):
        obs = self.run.observables()
        np.testing.assert_array_equal(obs["mu"], [0.0, 0.5, 0.4])
        np.testing.assert_array_equal(obs.step, [0, 10, 20])
        self.assertEqual(len(obs["pore_pressure"]), 1)
        cut = self.run.observables(["mu", "absent"], skip_first=True)
        self.assertEqual(list(cut), ["mu"])
        np.testing.assert_array_equal(cut["mu"], [0.5, 0.4])
        step, time, value = self.run.series("pore_pressure")
        self.assertEqual((list(step), list(value)), ([20], [-3.0]))
        with self.assertRaisesRegex(KeyError, "no observable 'phi' .*mu"):
            self.run.series("phi")

    def test_particle_frames(self):
        self.assertEqual(self.run.particle_frame_count(), 2)
        last = self.run.frame(-1)
        np.testing.assert_array_equal(last["id"], [2, 0, 1])
        s = self.run.frame(1, by_id=True)
        np.testing.assert_array_equal(s["id"], [0, 1, 2])
        np.testing.assert_array_equal(s["position"][:, 0], [0.5, 1.5, 2.5])
        np.testing.assert_array_equal(s["radius"], [0.1, 0.2, 0.3])
        self.assertEqual((s.step, s.time, s.index), (20, 1.2, 1))
        np.testing.assert_array_equal(s.box, [3.0, 4.5, 5.0])
        with self.assertRaises(IndexError):
            self.run.frame(2)

    def test_pairs_and_fluid(self):
        fr = self.run.pairs(-1)
        self.assertEqual((fr.step, fr.strain, fr.name), (20, 0.2, "000000"))
        self.assertEqual(fr.volume, 3.0 * 4.5 * 5.0)
        np.testing.assert_array_equal(fr.spheres, [True, False])
        self.assertEqual(list(self.run.pairs_frames(from_strain=0.3)), [])
        fl = self.run.fluid(0)
        self.assertEqual(fl["vertices"].shape, (2, 4))
        self.assertEqual(list(fl["vertices"][1]), [0, 1, 2, -2])



class SeriesDir(unittest.TestCase):
    def test_a_workflows_directory_or_the_runs_themselves(self):
        with tempfile.TemporaryDirectory() as d:
            self.assertEqual(series_dir(d, "ablation"), d)  # a directory of runs
            os.makedirs(os.path.join(d, "runs", "ablation"))
            self.assertEqual(series_dir(d, "ablation"), os.path.join(d, "runs", "ablation"))
            self.assertEqual(series_dir(d, "lub_dt"), d)


if __name__ == "__main__":
    unittest.main()
