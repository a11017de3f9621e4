"""The reproduction workflow's rerun rules, with a stand-in densus (ctest: reproduce_workflow).

A point must rerun only when its scene or the binary changed: run a two-point sweep through tools/sweep
(Snakemake), then check which points a second invocation runs after each kind of change. The stand-in
binary answers `check` and `run` like densus (summary.json, run.h5) and counts its runs, so the test
takes seconds; the real binary runs in tools/reproduce/run --quick (bench/RESULTS.md).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "reproduce"))
import points  # noqa: E402

FAKE = """#!/usr/bin/python3
# stand-in densus {tag}
import json, os, sys
if sys.argv[1] == "check":
    print("shear: strain 2, about 1000 steps after preparation")
    sys.exit(2 if any("coupling" in a for a in sys.argv) else 0)
scene, out = sys.argv[2], sys.argv[sys.argv.index("--out") + 1]
os.makedirs(out, exist_ok=True)
text = open(scene).read()
iv = float(text.split("viscous_number = ")[1].split()[0])
json.dump({{"status": "ok", "Iv": iv, "mu": 0.3 + iv, "phi": 0.58}}, open(os.path.join(out, "summary.json"), "w"))
open(os.path.join(out, "run.h5"), "w").write("stand-in")
with open(os.environ["FAKE_LOG"], "a") as f:
    f.write(os.path.basename(out) + "\\n")
"""


class Rerun(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()
        self.bin = os.path.join(self.dir, "densus")
        self.log = os.path.join(self.dir, "runs.log")
        self.write_binary("v1")
        self.scene = os.path.join(ROOT, "scenes", "shear_lub.toml")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def write_binary(self, tag):
        with open(self.bin, "w") as f:
            f.write(FAKE.format(tag=tag))
        os.chmod(self.bin, 0o755)

    def sweep(self, ivs):
        open(self.log, "w").close()
        env = dict(os.environ, DENSUS=self.bin, FAKE_LOG=self.log)
        r = subprocess.run([os.path.join(ROOT, "tools", "sweep"), "run", self.scene, "--out",
                            os.path.join(self.dir, "out"), "--jobs", "1", "--grid", f"fluid.viscous_number={ivs}",
                            "--", "--quiet"], env=env, capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        with open(self.log) as f:
            return sorted(f.read().split())

    def test_reruns_only_what_changed(self):
        self.assertEqual(self.sweep("0.1,0.2"), ["000", "001"])
        os.utime(self.bin)  # relinked, identical binary: newer mtime, same content; scenes unchanged
        self.assertEqual(self.sweep("0.1,0.2"), [])
        self.assertEqual(self.sweep("0.1,0.3"), ["001"])  # one scene changed
        self.write_binary("v2")  # another binary
        self.assertEqual(self.sweep("0.1,0.3"), ["000", "001"])
        with open(os.path.join(self.dir, "out", "sweep.csv")) as f:
            rows = f.read().splitlines()
        self.assertEqual(len(rows), 3)
        with open(os.path.join(self.dir, "out", "runs", "sweep", "001", "meta.json")) as f:
            meta = json.load(f)
        self.assertEqual(meta["exit_code"], 0)
        for key in ("sha256", "git_commit"):
            self.assertTrue(meta["binary"][key])
        self.assertTrue(meta["machine"]["host"])
        self.assertIn("viscous_number = 0.3", meta["scene"]["text"])


class Scenes(unittest.TestCase):
    def test_overrides_like_set(self):
        base = {"shear": {"inertial_number": 0.14}, "run": {"strain": 6.0}, "fluid": {"viscous_number": 0.21}}
        s = points.apply(base, {"shear.shear_rate": 1.5, "run.steps": 10, "fluid.viscosity": 2.0, "x.y": "a"})
        self.assertEqual(s, {"shear": {"shear_rate": 1.5}, "run": {"steps": 10}, "fluid": {"viscosity": 2.0},
                             "x": {"y": "a"}})
        self.assertEqual(base["shear"], {"inertial_number": 0.14})  # the base is not modified
        self.assertEqual(points.parse_value("true"), True)
        self.assertEqual(points.parse_value("cutoff"), "cutoff")
        self.assertEqual(points.parse_value("1e-3"), 1e-3)

    def test_toml_round_trip(self):
        import tomllib
        scene = {"a": {"f": 0.1, "i": 3, "b": False, "s": 'q"uote', "rows": [[0.0, 1e-05], [2.5, 3.0]], "big": 1e300}}
        self.assertEqual(tomllib.loads(points.toml_text(scene, "header\nlines")), scene)

    def test_write_if_changed_keeps_mtime(self):
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "s", "scene.toml")
            self.assertTrue(points.write_if_changed(p, "a = 1\n"))
            os.utime(p, (1, 1))
            self.assertFalse(points.write_if_changed(p, "a = 1\n"))
            self.assertEqual(os.path.getmtime(p), 1)
            self.assertTrue(points.write_if_changed(p, "a = 2\n"))


class Presets(unittest.TestCase):
    def keys(self, preset, coupled=True):
        return [(s, n) for s, n, *_ in points.paper_points(ROOT, preset, coupled)]

    def test_full_preset_is_the_papers(self):
        k = self.keys("full")
        for series in ("N", "NS", "NSRT"):
            self.assertEqual([n for s, n in k if s == series], [f"iv{iv:g}" for iv in points.IVS_FULL])
        self.assertEqual([n for s, n in k if s == "coupled"], ["iv0.05", "iv0.21", "iv0.45"])
        self.assertEqual([n for s, n in k if s == "uncoupled"], ["iv0.21"])
        self.assertEqual(len(k), 1 + 3 * 7 + 2 + 3 + 1)
        self.assertEqual(self.keys(False), k)  # quick=False is the full preset
        # no overrides of N or strain: the scenes' own (N = 1000, strain 6)
        for s, n, base, over, *_ in points.paper_points(ROOT, "full"):
            self.assertNotIn("particles.count", over)
            self.assertNotIn("run.strain", over)

    def test_coupled_series_only_with_the_coupling(self):
        self.assertFalse([s for s, n in self.keys("quick", coupled=False) if "coupled" in s])
        pts = {(s, n): (base, over) for s, n, base, over, *_ in points.paper_points(ROOT, "quick")}
        base, over = pts[("uncoupled", "iv0.21")]
        self.assertTrue(base.endswith("scenes/shear_pfv.toml"))
        self.assertIs(over["fluid.coupling"], False)
        self.assertEqual(pts[("coupled", "iv0.21")][0], base)  # the same scene, packing and Iv
        self.assertEqual(over["particles.count"], 200)

    def test_reduced_preset(self):
        pts = points.paper_points(ROOT, "reduced")
        self.assertEqual(len(pts), 1 + 7 + 2 * 3 + 2 + 1 + 1)
        for s, n, base, over, *_ in pts:
            self.assertEqual(over["run.strain"], 4.0)
            self.assertNotIn("particles.count", over)
        with self.assertRaises(KeyError):
            points.paper_points(ROOT, "nonsense")

    def test_viscous_preset(self):
        # the full model alone, the 8 Iv in rate mode at the small I; no dry, roughness, coupled or /pairs points
        pts = points.paper_points(ROOT, "viscous")
        self.assertEqual([(s, n) for s, n, *_ in pts], [("NSRT", f"iv{iv:g}") for iv in points.IVS_VISCOUS])
        self.assertEqual(len(pts), 8)
        for s, n, base, over, label, pairs in pts:
            self.assertTrue(base.endswith("scenes/shear_lub.toml"))
            self.assertEqual(over["shear.rate_control"], "rate")
            self.assertEqual(over["shear.inertial_number"], points.VISCOUS_I)
            self.assertFalse(pairs)
        self.assertEqual(self.keys("viscous", coupled=False), self.keys("viscous"))


class Transients(unittest.TestCase):
    def test_peak_and_window_means(self):
        import numpy as np
        import transients
        g = np.linspace(0.01, 4, 400)
        mu = 1.5 + 2 * np.exp(-((g - 0.4) / 0.1) ** 2)  # a peak of 3.5 at strain 0.4
        r = {"strain": g, "T_x": 750 * mu, "T_y": np.full_like(g, 750.0), "phi": 0.4 + 0.1 * np.exp(-g),
             "pore_pressure": -3000 * np.exp(-((g - 0.5) / 0.2) ** 2), "pore_pressure_bottom": np.zeros_like(g)}
        s = transients.summarise(r)
        self.assertAlmostEqual(s["peak_strain"], 0.4, delta=0.02)
        self.assertAlmostEqual(s["peak_mu"], 3.5, delta=0.05)  # running mean of 5 rows (0.05 strain)
        self.assertAlmostEqual(s["mu"], 1.5, places=6)
        self.assertAlmostEqual(s["p_min_strain"], 0.5, delta=0.01)
        self.assertAlmostEqual(s["p_min"], -3000, delta=1)
        self.assertIn("| coupled |", transients.table({"coupled": r}, 0.21))


if __name__ == "__main__":
    unittest.main()
