"""Named grids with the real densus at N = 60 (ctest: sweep_grid), each a few hundred steps:
- stability: three cases from one packing, one of them an explicit dt 5 % above the stable limit that densus
  refuses; bench/stability/run.py, the grid's analysis, flags none as silent garbage and writes the figure;
- fast: a two-point chain, the second continued from the first's last frame at the rate derived from the
  gaps (the packing's and its predecessor's) and the first run's shear rate;
- pfv_transient: the coupled and uncoupled runs from one packing, each continued by restart;
- rate_control and viscous_limit: a few points each through their analysis (bench/rate_control/table.py and
  figure.py; bench/viscous_limit/table.py's JSON and plot.py's figure).
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import tomllib
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "python"))
from densus_analysis import Run  # noqa: E402

SWEEP = os.path.join(ROOT, "tools", "sweep")
SMALL = ["--set", "particles.count=60"]


def grid(*args):
    cmd = [SWEEP, "grid", *args]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed:\n{r.stdout}{r.stderr}")
    return r.stdout + r.stderr


class Grids(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="densus_grid_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def test_stability(self):
        out = os.path.join(self.dir, "stab")
        grid("stability", "--out", out, "--jobs", "1", "--param", "count=60", "--param", "steps=300", "--param",
             "cases=dry:step_factor:0.2,dry:dt_over_limit:1.05,lub:step_factor:0.2", "--", "--quiet")
        with open(os.path.join(out, "results", "stability.csv")) as f:
            rows = {(r["family"], r["parameter"], r["value"]): r for r in csv.DictReader(f)}
        self.assertEqual(set(rows), {("dry", "step_factor", "0.2"), ("dry", "dt_over_limit", "1.05"),
                                     ("lub", "step_factor", "0.2")})
        refused = rows[("dry", "dt_over_limit", "1.05")]
        self.assertEqual((refused["exit"], refused["status"]), ("2", "refused"))
        self.assertIn("time.dt", refused["error"])
        for k in (("dry", "step_factor", "0.2"), ("lub", "step_factor", "0.2")):
            r = rows[k]
            self.assertEqual((r["exit"], r["status"], r["finite"], r["silent_garbage"]), ("0", "ok", "True", ""), k)
            self.assertLess(float(r["max_overlap"]), 0.25)
            self.assertEqual(r["steps"], "300" if k[0] == "dry" else "40")
        self.assertGreater(os.path.getsize(os.path.join(out, "figures", "stability_map.png")), 10000)

    def test_fast_chain(self):
        out = os.path.join(self.dir, "fast")
        grid("fast", "--out", out, "--jobs", "1", *SMALL, "--set", "run.average_from_strain=0.01", "--param",
             "chains=0.02,0.05", "--param", "cap=0.03", "--", "--quiet")
        with open(os.path.join(out, "runs", "fast", "iv0.02", "summary.json")) as f:
            first = json.load(f)
        with open(os.path.join(out, "runs", "fast", "iv0.05", "scene.toml"), "rb") as f:
            cont = tomllib.load(f)
        gap = lambda key: float(Run(os.path.join(out, "runs", key)).frame(-1).box[1])  # noqa: E731
        self.assertEqual(cont["particles"]["file"], "../../fast/iv0.02/run.h5")
        self.assertEqual(cont["shear"]["shear_rate"], first["shear_rate"] * gap("pack/lub") / gap("fast/iv0.02"))
        self.assertEqual(cont["fluid"]["viscosity"], 0.05 * first["normal_stress"] / first["shear_rate"])
        self.assertNotIn("viscous_number", cont["fluid"])
        self.assertNotEqual(gap("pack/lub"), gap("fast/iv0.02"))  # the packing dilated: the rate is corrected
        with open(os.path.join(out, "runs", "fast", "iv0.05", "summary.json")) as f:
            self.assertEqual(json.load(f)["status"], "ok")
        with open(os.path.join(out, "runs", "pack", "lub", "summary.json")) as f:
            self.assertEqual(json.load(f)["steps"], 1)  # the packing kept its one step under --set
        with open(os.path.join(out, "results", "fast.md")) as f:
            table = f.read()
        self.assertIn("| 0.05 | strain | 0.03 |", table)

    def test_pfv_transient_restarts(self):
        out = os.path.join(self.dir, "pfv")
        grid("pfv_transient", "--out", out, "--jobs", "1", *SMALL, "--param", "strain=0.01", "--param", "more=0.02",
             "--", "pfv_transient.csv", "--quiet")
        for k in ("coupled", "uncoupled"):
            with open(os.path.join(out, "runs", "pfv_transient", f"{k}_more", "summary.json")) as f:
                s = json.load(f)
            self.assertEqual(s["status"], "ok")
            self.assertEqual(s["restart_from"], f"runs/pfv_transient/{k}/run.h5")
            self.assertAlmostEqual(s["strain"], 0.02, delta=0.002)
        with open(os.path.join(out, "pfv_transient.csv")) as f:
            self.assertEqual(sorted(r["run"] for r in csv.DictReader(f)),
                             ["runs/pack/pfv"] + [f"runs/pfv_transient/{k}" for k in
                                                  ("coupled", "coupled_more", "uncoupled", "uncoupled_more")])

    def test_rate_control(self):
        out = os.path.join(self.dir, "rate")
        grid("rate_control", "--out", out, "--jobs", "1", *SMALL, "--set", "run.average_from_strain=0.01", "--set",
             "run.observe_interval=2", "--param", "ivs=0.2", "--param", "seeds=2", "--param", "cap=0.02", "--", "--quiet")
        with open(os.path.join(out, "results", "rate_control.md")) as f:
            table = f.read()
        self.assertIn("| velocity | 0.2891 | 0.2024 | 2 | 0.2891 | 0.2024 |", table)  # the seed from the run's name
        self.assertIn("| rate | 0.2 | 2 | 0.2000 | 0.1400 |", table)  # seeds 1 and 2 pooled
        self.assertGreater(os.path.getsize(os.path.join(out, "figures", "rate_modes.png")), 10000)

    def test_viscous_limit(self):
        out = os.path.join(self.dir, "viscous")
        grid("viscous_limit", "--out", out, "--jobs", "1", *SMALL, "--set", "run.average_from_strain=0.01", "--set",
             "run.observe_interval=2", "--set", "run.snapshot_interval=10", "--param", "ivs=0.2", "--param",
             "inertial=0.14", "--param", "cap=0.02", "--param", "extra=0.2 0.14 contact.roughness=0.07", "--", "--quiet")
        with open(os.path.join(out, "results", "viscous_limit.json")) as f:
            rows = {r["dir"]: r for r in json.load(f)}
        self.assertEqual(set(rows), {"runs/viscous_limit/iv0.2_I0.14", "runs/viscous_limit/iv0.2_I0.14_roughness0.07"})
        self.assertEqual([rows[k]["roughness"] for k in sorted(rows)], [0.035, 0.07])
        plain = rows["runs/viscous_limit/iv0.2_I0.14"]
        self.assertAlmostEqual(plain["Iv_run"], 0.2, places=9)  # rate mode: the Iv asked is the Iv run
        self.assertGreater(plain["shell_ratio"], 1)  # frames in the window
        with open(os.path.join(out, "results", "viscous_limit.md")) as f:
            self.assertIn("| iv0.2_I0.14_roughness0.07 | 0.2 | 0.14 |", f.read())
        self.assertGreater(os.path.getsize(os.path.join(out, "figures", "viscous_limit.png")), 10000)


if __name__ == "__main__":
    unittest.main()
