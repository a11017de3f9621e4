"""The bench's named grids (tools/reproduce/grids.py, `tools/sweep grid`) without densus (ctest: reproduce_workflow).

What each grid expands to (its points, what they read, the scenes the grids share), the workflow's plan of
each (-n), and one pass of the workflow with a stand-in binary through what the grids add to it: a restart
point runs `densus run --restart` with its keys as --set, a point that may fail is a job that succeeds
with its exit code in meta.json, a derived point's scene waits for the run it derives from and holds the
derived value, and NAME.csv has the point's info columns.
"""
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "reproduce"))
import grids  # noqa: E402
import points  # noqa: E402

# Answers `check` like densus (the workflow's coupling probe), and `run` with a summary.json whose dt is
# DT; logs its arguments; exits 2 (a refused scene) when the scene asks for time.dt above 1.02 DT / 0.2.
STAND_IN = """#!/usr/bin/python3
import json, os, sys, tomllib
if sys.argv[1] == "check":
    print("shear: strain 1, about 100 steps after preparation")
    sys.exit(0)
out = sys.argv[sys.argv.index("--out") + 1]
os.makedirs(out, exist_ok=True)
with open(os.environ["STAND_IN_LOG"], "a") as f:
    f.write(json.dumps(sys.argv[2:]) + "\\n")
if sys.argv[2] != "--restart":
    scene = tomllib.load(open(sys.argv[2], "rb"))
    if scene.get("time", {}).get("dt", 0) > 1.02 * 1e-4 / 0.2:
        sys.exit(2)
json.dump({"status": "ok", "dt": 1e-4, "mu": 0.5}, open(os.path.join(out, "summary.json"), "w"))
open(os.path.join(out, "run.h5"), "w").write("stand-in")
"""


def keys(pts):
    return [p.key for p in pts]


class Expansion(unittest.TestCase):
    def test_every_grid_is_consistent(self):
        for name in grids.GRIDS:
            pts = grids.points(name)
            self.assertEqual(len(set(keys(pts))), len(pts), name)
            table = points.write_scenes(pts, tempfile.mkdtemp(), None)  # no /pairs points: no densus check
            for p in pts:
                for k in p.needs + ((p.restart,) if p.restart else ()):
                    self.assertIn(k, table, f"{name}: {p.key} reads {k}")
                if p.derive:
                    self.assertIn(p.derive[0], grids.DERIVE)
                if p.overrides.get("particles.file", "").startswith("../../"):  # reads another point's run
                    self.assertIn(p.overrides["particles.file"][6:-len("/run.h5")], p.needs, p.key)
            outs = grids.GRIDS[name].outputs(grids.params(name, {}))
            self.assertTrue(outs and all(o.startswith(("results/", "figures/")) for o in outs), name)

    def test_ablation(self):
        pts = {p.key: p for p in grids.points("ablation")}
        self.assertEqual(len(pts), 2 + 11 * 2)
        ref = pts["ablation/ref_iv0.02"]
        self.assertEqual(ref.needs, ("pack/lub",))
        self.assertEqual({k: ref.overrides[k] for k in ("fluid.viscous_number", "run.strain", "run.average_from_strain",
                                                        "output.pairs_interval", "prepare.enabled")},
                         {"fluid.viscous_number": 0.02, "run.strain": 6, "run.average_from_strain": 2,
                          "output.pairs_interval": 2000, "prepare.enabled": False})
        self.assertEqual(pts["ablation/stiff_iv0.2"].overrides["output.pairs_interval"], 4000)  # the row wins
        self.assertEqual(pts["ablation/N4000_iv0.2"].needs, ("pack/lub_n4000",))
        self.assertEqual(pts["pack/lub_n4000"].overrides, {"run.steps": 1, "particles.count": 4000})
        only = grids.points("ablation", {"rows": "ref,stiff", "ivs": "0.2"})
        self.assertEqual(keys(only), ["pack/lub", "ablation/ref_iv0.2", "ablation/stiff_iv0.2"])
        with self.assertRaises(ValueError):
            grids.points("ablation", {"rows": "nonsense"})

    def test_lub_dt(self):
        names = [p.name for p in grids.points("lub_dt") if p.series == "lub_dt"]
        expected = [f"{s}_iv{iv}_{f}" for iv in ("0.02", "0.2") for s, f in
                    (("new", "f0.2"), ("new", "f0.1"), ("new", "f0.05"), ("old", "default"), ("old", "f0.1"))]
        self.assertEqual(names, expected + ["new_iv0.2_f0.025", "old_iv0.02_f0.05", "old_iv0.2_lub0.05"])

    def test_lees_edwards_shares_the_ablation_runs(self):
        le = {p.key: p for p in grids.points("lees_edwards")}
        shared = set(le) & set(keys(grids.points("ablation")))
        self.assertEqual(shared, {"pack/lub", "ablation/ref_iv0.2", "ablation/ref_iv0.02"})
        a, b = tempfile.mkdtemp(), tempfile.mkdtemp()
        points.write_scenes(grids.points("ablation"), a, None)
        points.write_scenes(grids.points("lees_edwards"), b, None)
        for k in shared:  # the same scene text: one run when both grids share OUT
            with open(os.path.join(a, "runs", k, "scene.toml")) as f, open(os.path.join(b, "runs", k, "scene.toml")) as g:
                self.assertEqual(f.read(), g.read(), k)
        self.assertEqual(le["le/le_dry"].overrides["fluid.viscosity"], 0)
        self.assertEqual(le["le/le_iv0.2"].needs, ("pack/le",))
        cmd = grids.GRIDS["lees_edwards"].analysis({}, "densus")
        self.assertIn("'plate=runs/ablation/ref_iv0.2'", cmd)
        self.assertIn("'LE dry=runs/le/le_dry'", cmd)

    def test_fast_chains(self):
        pts = grids.points("fast")
        self.assertEqual(keys(pts), ["pack/lub"] + [f"fast/iv{iv:g}" for iv in
                                                   (0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.45)])
        by = {p.key: p for p in pts}
        for first in ("fast/iv0.005", "fast/iv0.1"):
            self.assertFalse(by[first].derive)
            self.assertIs(by[first].overrides["shear.initial_profile"], True)
            self.assertEqual(by[first].overrides["run.average_from_strain"], 2)
        fn, a = by["fast/iv0.2"].derive
        self.assertEqual((fn, a["prev"], a["first"], a["pack"], a["iv"]), ("continued_rate", "fast/iv0.1", "fast/iv0.1",
                                                                          "pack/lub", 0.2))
        self.assertEqual(by["fast/iv0.2"].overrides["particles.file"], "../../fast/iv0.1/run.h5")
        self.assertIs(by["fast/iv0.2"].overrides["shear.initial_profile"], False)
        self.assertEqual(by["fast/iv0.3"].overrides["run.target_mu_rel_err"], 0.0102)
        short = grids.points("fast", {"chains": "0.02,0.05", "target": "0.01", "cap": "8"})
        self.assertEqual(keys(short), ["pack/lub", "fast/iv0.02", "fast/iv0.05"])
        self.assertEqual((short[2].overrides["run.strain"], short[2].overrides["run.target_mu_rel_err"]), (8.0, 0.01))

    def test_pfv_transient_and_terzaghi(self):
        self.assertEqual(keys(grids.points("pfv_transient")),
                         ["pack/pfv", "pfv_transient/coupled", "pfv_transient/uncoupled"])
        more = {p.key: p for p in grids.points("pfv_transient", {"strain": "8", "more": "24"})}
        self.assertEqual(more["pfv_transient/coupled"].overrides["run.average_from_strain"], 4.0)
        self.assertEqual(more["pfv_transient/uncoupled_more"].restart, "pfv_transient/uncoupled")
        self.assertEqual(more["pfv_transient/coupled_more"].overrides, {"run.strain": 24.0})
        t = {p.key: p for p in grids.points("terzaghi")}
        self.assertEqual(t["terzaghi/eq"].derive[0], "rest_copy")
        for leg in ("dry", "wet"):
            self.assertEqual(t[f"terzaghi/{leg}"].needs, ("terzaghi/eq",))
            self.assertEqual(t[f"terzaghi/{leg}"].overrides["shear.normal_stress"], 1500)
        self.assertEqual((t["terzaghi/wet"].overrides["fluid.viscosity"], t["terzaghi/wet"].overrides["run.steps"]),
                         (2.5, 16000))

    def test_stability_is_the_map_of_results_csv(self):
        pts = [p for p in grids.points("stability") if p.series == "stability"]
        with open(os.path.join(ROOT, "bench", "stability", "results.csv")) as f:
            mapped = sorted((r["family"], r["parameter"], float(r["value"])) for r in csv.DictReader(f))
        cases = sorted((dict(p.info)["family"], dict(p.info)["parameter"], float(dict(p.info)["value"])) for p in pts)
        self.assertEqual(cases, mapped)
        self.assertTrue(all(p.may_fail and p.needs == ("pack/dry_n200",) for p in pts))
        self.assertEqual({p.name for p in pts if p.derive},
                         {f"{f}_dt_over_limit_{v}" for f in ("dry", "lub", "pfv") for v in (1.0, 1.05)})
        lub = {p.name: p for p in pts}["lub_step_factor_0.2"]
        self.assertEqual((lub.overrides["run.steps"], lub.overrides["run.average_from_strain"]), (4000, 0.5))
        some = grids.points("stability", {"count": "60", "only": "pfv", "cases": "pfv:step_factor:0.2,dry:viscosity:1"})
        self.assertEqual(keys(some), ["pack/dry_n60", "stability/pfv_step_factor_0.2"])

    def test_rate_control(self):
        stop = {"run.target_mu_rel_err": 0.02, "run.strain": 20.0}
        runs = [("rate_iv0.05", "rate", 0.05, 0.14), ("velocity_iv0.0621", "velocity", 0.0621, 0.1741),
                ("rate_iv0.2", "rate", 0.2, 0.14), ("velocity_iv0.2891", "velocity", 0.2891, 0.2024),
                ("rate_iv0.45", "rate", 0.45, 0.14), ("velocity_iv0.7285", "velocity", 0.7285, 0.2267)]
        first_pass = [("velocity_iv0.061", "velocity", 0.061, 0.1707), ("velocity_iv0.278", "velocity", 0.278, 0.1944),
                      ("velocity_iv0.682", "velocity", 0.682, 0.2121)]
        expected = {}
        for seed in (1, 2, 3):
            for name, mode, iv, i in runs + (first_pass if seed == 1 else []):
                expected[f"rate_control/{name}" + (f"_s{seed}" if seed > 1 else "")] = {
                    "shear.rate_control": mode, "fluid.viscous_number": iv, "shear.inertial_number": i,
                    "particles.seed": seed, **stop}
        pts = grids.points("rate_control")
        self.assertEqual({p.key: p.overrides for p in pts}, expected)
        self.assertEqual(len(pts), 21)
        for p in pts:  # every run prepares its own packing from scenes/shear_lub.toml
            self.assertEqual((p.base, p.needs, p.restart, p.derive), (grids.scene("shear_lub.toml"), (), "", ()))
            self.assertEqual(dict(p.info), {"mode": p.overrides["shear.rate_control"],
                                            "Iv": p.overrides["fluid.viscous_number"],
                                            "I": p.overrides["shear.inertial_number"],
                                            "seed": p.overrides["particles.seed"]})
        self.assertEqual(grids.GRIDS["rate_control"].outputs(grids.params("rate_control", {})),
                         ["results/rate_control.md", "figures/rate_modes.png"])

        long = {p.key: p.overrides for p in grids.points("rate_control", {"long": "30"}) if p.series == "rate_long"}
        fixed = {"run.strain": 30.0, "run.average_from_strain": 10.0}
        self.assertEqual(long, {f"rate_long/{m}_iv{iv:g}_s{seed}": {"shear.rate_control": m, "fluid.viscous_number": iv,
                                                                   "shear.inertial_number": i, "particles.seed": seed,
                                                                   **fixed}
                                for seed in (1, 2) for m, iv, i in (("rate", 0.05, 0.14), ("velocity", 0.0621, 0.1741))})
        p = grids.params("rate_control", {"long": "30"})
        self.assertEqual(grids.GRIDS["rate_control"].outputs(p),
                         ["results/rate_control.md", "figures/rate_modes.png", "results/rate_long.md"])
        cmd = grids.GRIDS["rate_control"].analysis(p, "densus")
        self.assertIn("table.py runs/rate_long > results/rate_long.md", cmd)
        self.assertIn("figure.py runs/rate_control runs/rate_long --labels 'stopping rule at 2 %,to strain 30 from 10' "
                      "--out figures/rate_modes.png", cmd)

        one = grids.points("rate_control", {"ivs": "0.2", "seeds": "2"})
        self.assertEqual(keys(one), ["rate_control/rate_iv0.2", "rate_control/velocity_iv0.2891",
                                     "rate_control/velocity_iv0.278", "rate_control/rate_iv0.2_s2",
                                     "rate_control/velocity_iv0.2891_s2"])
        with self.assertRaises(ValueError):
            grids.points("rate_control", {"ivs": "0.1"})
        with tempfile.TemporaryDirectory() as d:  # the scene run: the scene's rate mode and viscous number replaced
            points.write_scenes(one, d, None)
            with open(os.path.join(d, "runs", "rate_control", "velocity_iv0.2891_s2", "scene.toml"), "rb") as f:
                sc = tomllib.load(f)
        self.assertEqual((sc["shear"]["rate_control"], sc["shear"]["inertial_number"], sc["fluid"]["viscous_number"],
                          sc["particles"]["seed"], sc["run"]["strain"], sc["run"]["target_mu_rel_err"]),
                         ("velocity", 0.2024, 0.2891, 2, 20.0, 0.02))

    def test_viscous_limit(self):
        base = {"shear.rate_control": "rate", "run.target_mu_rel_err": 0.02, "run.strain": 12.0,
                "run.snapshot_interval": 5000}
        plain = {f"viscous_limit/iv{iv}_I{i}": {**base, "fluid.viscous_number": float(iv), "shear.inertial_number": float(i)}
                 for i in ("0.02", "0.05", "0.14") for iv in ("0.45", "0.2", "0.02")}
        pts = grids.points("viscous_limit")
        self.assertEqual({p.key: p.overrides for p in pts}, plain)
        self.assertEqual(keys(pts)[:3], ["viscous_limit/iv0.45_I0.02", "viscous_limit/iv0.2_I0.02",
                                         "viscous_limit/iv0.02_I0.02"])  # the most steps per strain first
        self.assertTrue(all(p.base == grids.scene("shear_lub.toml") and not p.needs for p in pts))
        at = lambda iv: {**base, "fluid.viscous_number": iv, "shear.inertial_number": 0.05}  # noqa: E731
        experiments = {
            "viscous_limit/iv0.45_I0.05_rollingfalse_twistingfalse":
                {**at(0.45), "lubrication.rolling": "false", "lubrication.twisting": "false"},
            "viscous_limit/iv0.45_I0.05_shearfalse": {**at(0.45), "lubrication.shear": "false"},
            "viscous_limit/iv0.45_I0.05_roughness0.07": {**at(0.45), "contact.roughness": "0.07"},
            "viscous_limit/iv0.2_I0.05_roughness0.07": {**at(0.2), "contact.roughness": "0.07"},
        }
        more = grids.points("viscous_limit", {"experiments": "true"})
        self.assertEqual({p.key: p.overrides for p in more}, {**plain, **experiments})
        by = {p.key: p for p in more}
        self.assertEqual(dict(by["viscous_limit/iv0.45_I0.05_rollingfalse_twistingfalse"].info),
                         {"Iv": 0.45, "I": 0.05, "change": "lubrication.rolling=false lubrication.twisting=false"})
        self.assertEqual(dict(by["viscous_limit/iv0.2_I0.14"].info), {"Iv": 0.2, "I": 0.14, "change": ""})

        few = grids.points("viscous_limit", {"ivs": "0.2", "inertial": "0.14", "cap": "3",
                                             "extra": "0.2 0.14 lubrication.rolling_prefactor=0.3; 0.02 0.14 contact.roughness=0.07"})
        self.assertEqual({p.key: p.overrides for p in few}, {
            "viscous_limit/iv0.2_I0.14": {**base, "run.strain": 3.0, "fluid.viscous_number": 0.2,
                                          "shear.inertial_number": 0.14},
            "viscous_limit/iv0.2_I0.14_rolling_prefactor0.3": {**base, "run.strain": 3.0, "fluid.viscous_number": 0.2,
                                                               "shear.inertial_number": 0.14,
                                                               "lubrication.rolling_prefactor": "0.3"},
            "viscous_limit/iv0.02_I0.14_roughness0.07": {**base, "run.strain": 3.0, "fluid.viscous_number": 0.02,
                                                         "shear.inertial_number": 0.14, "contact.roughness": "0.07"}})
        with self.assertRaises(ValueError):
            grids.points("viscous_limit", {"extra": "0.2 0.14 contact.roughness"})
        with tempfile.TemporaryDirectory() as d:  # the extra keys' values are TOML in the scene
            points.write_scenes(more, d, None)
            with open(os.path.join(d, "runs", "viscous_limit", "iv0.45_I0.05_rollingfalse_twistingfalse", "scene.toml"),
                      "rb") as f:
                sc = tomllib.load(f)
        self.assertEqual((sc["lubrication"]["rolling"], sc["lubrication"]["twisting"], sc["shear"]["rate_control"],
                          sc["run"]["snapshot_interval"]), (False, False, "rate", 5000))
        self.assertEqual(grids.GRIDS["viscous_limit"].outputs({}),
                         ["results/viscous_limit.md", "results/viscous_limit.json", "figures/viscous_limit.png"])
        cmd = grids.GRIDS["viscous_limit"].analysis({}, "densus")
        self.assertIn("table.py runs/viscous_limit --json results/viscous_limit.json > results/viscous_limit.md && ", cmd)
        self.assertIn("plot.py results/viscous_limit.json figures/viscous_limit.png", cmd)

    def test_params_and_set(self):
        self.assertEqual(grids.params("stability", {"count": "60"})["count"], 60)
        with self.assertRaises(KeyError):
            grids.params("stability", {"nonsense": "1"})
        with self.assertRaises(KeyError):
            grids.params("nonsense", {})
        pts = {p.key: p for p in grids.points("pfv_transient", {"more": "2"}, {"run.strain": "0.1", "particles.count": "60"})}
        pack = points.apply({"run": {"strain": 6.0}}, pts["pack/pfv"].overrides)
        self.assertEqual(pack["run"], {"steps": 0})  # the packing keeps its run.steps
        self.assertEqual(pts["pfv_transient/coupled"].overrides["run.strain"], "0.1")
        self.assertEqual(pts["pfv_transient/coupled_more"].overrides, {"run.strain": 2.0})  # a restart: untouched

    def test_dt_limit(self):
        with tempfile.TemporaryDirectory() as d:
            os.makedirs(os.path.join(d, "runs", "pack", "p"))
            with open(os.path.join(d, "runs", "pack", "p", "summary.json"), "w") as f:
                json.dump({"dt": 3.0e-4}, f)
            pt = points.Point("stability", "x", "", {}, derive=("dt_limit", {"factor": 1.05, "pack": "pack/p"}))
            self.assertEqual(grids.derive(pt, d), {"time.dt": float(f"{1.05 * 1.5e-3 * (1 - 1e-9):.9e}")})


class Workflow(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()
        self.bin = os.path.join(self.dir, "densus")
        with open(self.bin, "w") as f:
            f.write(STAND_IN)
        os.chmod(self.bin, 0o755)
        self.log = os.path.join(self.dir, "runs.log")
        open(self.log, "w").close()

    def tearDown(self):
        shutil.rmtree(self.dir)

    def sweep(self, *args):
        env = dict(os.environ, DENSUS=self.bin, STAND_IN_LOG=self.log)
        r = subprocess.run([os.path.join(ROOT, "tools", "sweep"), "grid", *args], env=env, capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        return r.stdout + r.stderr

    def jobs(self, text):
        """The plan's job counts per rule (Snakemake's job stats)."""
        return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)\s+\d+\s+\d+$", text, re.M)}

    def test_plans(self):
        out = os.path.join(self.dir, "plan")
        plan = self.jobs(self.sweep("stability", "--out", out, "--", "-n"))
        self.assertEqual({k: plan.get(k) for k in ("run", "trial", "derived_scene", "grid_csv", "grid_analysis")},
                         {"run": 1, "trial": 68, "derived_scene": 6, "grid_csv": 1, "grid_analysis": 1})
        plan = self.jobs(self.sweep("pfv_transient", "--out", out, "--param", "more=3", "--", "-n"))
        self.assertEqual((plan.get("run"), plan.get("restart_run")), (3, 2))
        plan = self.jobs(self.sweep("fast", "--out", out, "--", "-n"))
        self.assertEqual((plan.get("run"), plan.get("derived_scene")), (9, 6))
        plan = self.jobs(self.sweep("rate_control", "--out", out, "--param", "long=30", "--", "-n"))
        self.assertEqual((plan.get("run"), plan.get("grid_analysis")), (25, 1))
        plan = self.jobs(self.sweep("viscous_limit", "--out", out, "--param", "experiments=true", "--", "-n"))
        self.assertEqual((plan.get("run"), plan.get("grid_analysis")), (13, 1))
        with open(self.log) as f:
            self.assertEqual(f.read(), "")  # a plan runs nothing

    def test_restart_trial_and_derived_scene(self):
        out = os.path.join(self.dir, "out")
        self.sweep("pfv_transient", "--out", out, "--jobs", "1", "--param", "more=3", "--", "pfv_transient.csv", "--quiet")
        with open(self.log) as f:
            calls = [json.loads(line) for line in f]
        restart = [c for c in calls if c[0] == "--restart"]
        self.assertEqual(len(restart), 2)
        c = next(c for c in restart if c[1] == "runs/pfv_transient/coupled/run.h5")
        self.assertIn("run.strain=3.0", c)
        self.assertEqual(c[c.index("--out") + 1], "runs/pfv_transient/coupled_more")

        open(self.log, "w").close()
        self.sweep("stability", "--out", out, "--jobs", "1", "--param", "count=60",
                   "--param", "cases=dry:step_factor:0.2,dry:dt_over_limit:1,dry:dt_over_limit:1.05", "--", "stability.csv", "--quiet")
        with open(os.path.join(out, "runs", "stability", "dry_dt_over_limit_1.0", "scene.toml"), "rb") as f:
            dt = tomllib.load(f)["time"]["dt"]
        self.assertEqual(dt, float(f"{1e-4 / 0.2 * (1 - 1e-9):.9e}"))  # from the packing's summary.json
        exits = {}
        for name in ("dry_step_factor_0.2", "dry_dt_over_limit_1.0", "dry_dt_over_limit_1.05"):
            with open(os.path.join(out, "runs", "stability", name, "meta.json")) as f:
                exits[name] = json.load(f)["exit_code"]
        self.assertEqual(exits, {"dry_step_factor_0.2": 0, "dry_dt_over_limit_1.0": 0, "dry_dt_over_limit_1.05": 2})
        with open(os.path.join(out, "stability.csv")) as f:
            rows = {r["run"]: r for r in csv.DictReader(f)}
        r = rows["runs/stability/dry_dt_over_limit_1.05"]
        self.assertEqual((r["family"], r["parameter"], r["value"], r["exit_code"]), ("dry", "dt_over_limit", "1.05", "1"))
        with open(self.log) as f:
            first = json.loads(f.readline())
        self.assertEqual(first[0], "runs/pack/dry_n60/scene.toml")  # the packing before the runs that read it


if __name__ == "__main__":
    unittest.main()
