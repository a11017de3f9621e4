"""The Python module `densus` against the command line (ctest: python_module; DENSUS_PYTHON = the directory of the
built module, DENSUS = the densus binary). A 200-sphere dry scene: its arrays are views of the simulation that
follow the steps, its pair arrays keep their values, and a run driven from Python, partly in memory, ends with the
N, steps and mu of `densus run` on the same scene bit for bit."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import tomllib
import unittest

import numpy as np

sys.path.insert(0, os.environ.get("DENSUS_PYTHON", ""))
import densus  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))))
SCENE = os.path.join(ROOT, "scenes", "shear_dry.toml")
SETS = {"particles.count": 200, "run.strain": 0.3, "run.average_from_strain": 0.1, "run.observe_interval": 100}


class Module(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp()
        cmd = [os.environ["DENSUS"], "run", SCENE, "--out", os.path.join(cls.dir, "cli"), "--threads", "1", "--quiet"]
        for k, v in SETS.items():
            cmd += ["--set", f"{k}={v}"]
        subprocess.run(cmd, check=True, capture_output=True)
        with open(os.path.join(cls.dir, "cli", "summary.json")) as f:
            cls.cli = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def test_views_follow_the_steps(self):
        sim = densus.Simulation(SCENE, set=SETS, out=os.path.join(self.dir, "views"))
        sim.prepare()
        self.assertEqual((sim.N, sim.phase, sim.step_count), (200, "shear", 0))
        p = sim.particles
        x, ids = p["position"], p["id"]
        self.assertEqual(x.shape, (200, 3))
        self.assertEqual(sorted(ids), list(range(200)))
        self.assertFalse(x.flags.writeable)
        with self.assertRaises(ValueError):
            x[0, 0] = 1.0
        x0, ids0 = x.copy(), ids.copy()
        sim.step(3000)  # several neighbour rebuilds, each reordering the particles along the Morton curve
        self.assertEqual(sim.step_count, 3000)
        fresh = sim.particles
        # the arrays read before the steps show the state after them, without being read again
        self.assertTrue(np.shares_memory(x, fresh["position"]))
        np.testing.assert_array_equal(x, fresh["position"])
        np.testing.assert_array_equal(ids, fresh["id"])
        self.assertFalse(np.array_equal(ids, ids0), "no reorder in 3000 steps: the test would not see one")
        # positions changed: sphere by sphere (rows matched by id), the shear moved them
        moved = x[np.argsort(ids)] - x0[np.argsort(ids0)]
        self.assertGreater(np.abs(moved[:, 0]).max(), 0.0)
        self.assertEqual(sim.observables["strain"].shape, (1 + 3000 // 100,))

    def test_pair_arrays_keep_their_values(self):
        sim = densus.Simulation(SCENE, set=SETS)
        sim.run_until(steps=500)
        q = sim.pairs
        self.assertGreater(len(q["i"]), 200)
        self.assertTrue(np.all(q["i"] < q["j"]))
        self.assertEqual(q["f_contact"].shape, (len(q["i"]), 3))
        kept = {k: q[k].copy() for k in ("i", "j", "f_contact", "gap")}
        sim.step(1000)
        for k, v in kept.items():
            np.testing.assert_array_equal(q[k], v)  # the moment they were read, still readable
        now = sim.pairs
        self.assertFalse(np.shares_memory(now["gap"], q["gap"]))
        self.assertFalse(len(now["gap"]) == len(kept["gap"]) and np.array_equal(now["gap"], kept["gap"]))

    def test_run_driven_from_python_is_the_clis(self):
        """prepare, steps in memory, run_until a strain, then run(): the same run as `densus run`."""
        out = os.path.join(self.dir, "py")
        sim = densus.Simulation(SCENE, set=SETS, out=out)
        sim.prepare()
        sim.step(250)
        self.assertEqual(sim.run_until(strain=0.05), "strain")
        self.assertGreaterEqual(sim.strain, 0.05)
        mid = sim.summary()
        self.assertEqual((mid["status"], mid["particles"], mid["steps"]), ("running", 200, sim.step_count))
        self.assertFalse(os.path.exists(os.path.join(out, "summary.json")))  # in memory until run()
        s = sim.run()
        self.assertEqual(s["status"], "ok")
        for key in ("particles", "steps", "strain", "mu", "mu_err", "phi_bulk"):
            self.assertEqual(s[key], self.cli[key], key)
        self.assertEqual(sim.summary(), s)
        with self.assertRaises(RuntimeError):
            sim.step()
        with self.assertRaises(densus.SceneError):  # a finished run is not replaced
            densus.Simulation(SCENE, set=SETS, out=out).run()

    def test_dict_scene_and_run_until_the_end(self):
        """The scene as a dict (sections), steps to the scene's own end in memory, then run(): the CLI's mu."""
        with open(SCENE, "rb") as f:
            scene = tomllib.load(f)
        sim = densus.Simulation(scene, set=[f"{k}={v}" for k, v in SETS.items()])
        self.assertEqual(sim.run_until(), "end")
        self.assertTrue(sim.finished)
        s = sim.run()
        self.assertEqual((s["particles"], s["mu"], s["steps"]), (self.cli["particles"], self.cli["mu"], self.cli["steps"]))
        self.assertTrue(os.path.exists(os.path.join(sim.out, "run.h5")))
        shutil.rmtree(sim.out)

    def test_scene_errors(self):
        with self.assertRaisesRegex(densus.SceneError, "particles.cont"):
            densus.Simulation(SCENE, set={"particles.cont": 3})
        with self.assertRaisesRegex(ValueError, "section.key"):
            densus.Simulation({"count": 3})


if __name__ == "__main__":
    unittest.main()
