"""The package against the C++ on real 200-sphere runs (ctest: analysis_densus, DENSUS = the binary):
the stress parts from the /pairs rows equal the observables, the coordination from the rows equals the
observable, and the block averages and the stopping rule replayed on the observables give summary.json's
numbers bit for bit. Skipped without DENSUS (run by hand: DENSUS=build/densus python3 -m unittest ...)."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
sys.path.insert(0, os.path.dirname(HERE))
import densus_analysis as da  # noqa: E402

DENSUS = os.environ.get("DENSUS")


def run(scene, out, *sets):
    cmd = [DENSUS, "run", os.path.join(ROOT, "scenes", scene), "--out", out, "--threads", "1", "--quiet",
           "--set", "particles.count=200"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {r.stderr}")
    return da.Run(out)


@unittest.skipUnless(DENSUS, "DENSUS (the densus binary) not set")
class AgainstDensus(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp()
        # lubricated, 400 steps, a /pairs frame and an observation row every 100 steps
        cls.lub = run("shear_lub.toml", os.path.join(cls.dir, "lub"), "run.steps=400", "output.pairs_interval=100",
                      "run.observe_interval=100", "run.average_from_strain=0")
        # dry, stopping itself with run.target_mu_rel_err (strain cap 4; it stops near strain 0.35)
        cls.dry = run("shear_dry.toml", os.path.join(cls.dir, "dry"), "run.strain=4", "run.target_mu_rel_err=0.03",
                      "run.observe_interval=100", "run.average_from_strain=1")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def test_row_stress_equals_the_observables(self):
        frames = list(self.lub.pairs_frames())
        self.assertEqual([f.step for f in frames], [100, 200, 300, 400])
        obs = self.lub.observables()
        for fr in frames:
            pairs = da.stress.against_observables(self.lub, fr)
            # contact xy, yy, xx, zz; normal and shear lubrication xy, yy
            self.assertEqual(len(pairs), 8, sorted(pairs))
            for name, (rows, observed) in pairs.items():
                self.assertNotEqual(observed, 0.0, name)
                self.assertLess(abs(rows / observed - 1), 1e-12, f"{name} at step {fr.step}")
            r = list(obs.step).index(fr.step)
            self.assertEqual(da.fabric.coordination(fr, 200), obs["coordination"][r])
            F = da.contact_fabric(fr)
            self.assertAlmostEqual(np.trace(F), 1.0, places=14)

    def test_frames_and_scene(self):
        fr = self.lub.frame(-1, by_id=True)
        np.testing.assert_array_equal(fr["id"], np.arange(200))
        self.assertEqual(fr["position"].shape, (200, 3))
        self.assertTrue(np.all((fr["position"][:, 0] >= 0) & (fr["position"][:, 0] < fr.box[0])))
        self.assertEqual(fr.step, 400)
        self.assertEqual(self.lub.setting("particles.count"), 200)
        self.assertEqual(self.lub.summary["particles"], 200)

    def test_block_averages_are_the_summarys(self):
        for r in (self.lub, self.dry):
            s, obs = r.summary, r.observables()
            for key in ("mu", "phi", "phi_bulk", "T_x", "T_y"):
                mean, err, n = da.block_average(obs["strain"], obs[key], s["average_from_strain"],
                                                r.setting("run.blocks"))
                self.assertEqual(mean, s[key], key)  # bit for bit: the same sums in the same order
                if key + "_err" in s:
                    self.assertEqual(err, s[key + "_err"], key)
            self.assertEqual(n, s["average_samples"])

    def test_worked_examples_run(self):
        """docs/examples/analysis.py (docs/python.md) and pairs_stress.py on the lubricated run."""
        fig = os.path.join(self.dir, "mu.png")
        r = subprocess.run([sys.executable, os.path.join(ROOT, "docs", "examples", "analysis.py"), self.lub.dir, fig],
                           capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertGreater(os.path.getsize(fig), 1000)
        self.assertIn(f"summary.json: {self.lub.summary['mu']:.4f}", r.stdout)
        r = subprocess.run([sys.executable, os.path.join(ROOT, "docs", "examples", "pairs_stress.py"),
                            os.path.join(self.lub.dir, "run.h5")], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        worst = float(r.stdout.rsplit("=", 1)[1])
        self.assertLess(worst, 1e-12)

    def test_stopping_rule_is_the_runs(self):
        s, obs = self.dry.summary, self.dry.observables()
        self.assertEqual(s["stop_reason"], "target_mu_err")
        st = da.steady.run_steady_state(self.dry)
        self.assertTrue(st["converged"])
        self.assertEqual(st["detected"], s["transient_detected"])
        self.assertEqual(st["transient_strain"], s["transient_strain"])
        self.assertEqual(st["err"], s["mu_err_reached"])
        self.assertEqual(st["lag1"], s["mu_batch_lag1"])
        self.assertEqual(st["samples"], s["window_samples"])
        self.assertEqual(list(st["window"]), s["window_strain"])
        # the run stopped at the first observation row at which the rule held
        n = da.stop_index(obs["mu"], 20, 0.0, 0.03, strain=obs["strain"])
        self.assertEqual(n, len(obs["mu"]))


if __name__ == "__main__":
    unittest.main()
