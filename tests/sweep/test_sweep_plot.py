"""tools/sweep as a user runs it, with the real densus (ctest: sweep_plot): a two-point sweep of
fluid.viscous_number (0.02 and 0.45, N = 150 to strain 1.5), then `tools/sweep plot`. sweep.csv has a column
for the swept key; the plot puts each run at the Iv it went at (Iv_run, below the nominal Iv as the packing
dilates), plots phi_bulk (not phi over the whole gap) with the error bars mu_err and phi_bulk_err, names the
sweep in the legend (not the CSV path) and crosses out the run whose summary.json says steady = false. The
plotted data are read back from the matplotlib objects and from the JSON sidecar the plot writes.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "reproduce"))
import rheology  # noqa: E402

SWEEP = os.path.join(ROOT, "tools", "sweep")
IVS = ["0.02", "0.45"]


class SweepPlot(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="densus_sweep_")
        cls.out = os.path.join(cls.dir, "iv")
        cmd = [SWEEP, "run", os.path.join(ROOT, "scenes", "shear_lub.toml"), "--out", cls.out, "--jobs", "1",
               "--grid", "fluid.viscous_number=" + ",".join(IVS), "--set", "particles.count=150",
               "--set", "run.strain=1.5", "--set", "run.average_from_strain=0.5", "--set", "run.observe_interval=40",
               "--set", "run.guard_overlap=0.5", "--", "--quiet"]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise AssertionError(f"{' '.join(cmd)} failed:\n{r.stdout}{r.stderr}")
        cls.sweep_output = r.stdout + r.stderr
        cls.csv = os.path.join(cls.out, "sweep.csv")
        with open(cls.csv) as f:
            reader = csv.DictReader(f)
            cls.columns = reader.fieldnames
            cls.rows = list(reader)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def test_csv_has_a_column_for_the_swept_key(self):
        self.assertEqual(self.columns[:4], ["run", "label", "exit_code", "fluid.viscous_number"])
        self.assertEqual(sorted(float(r["fluid.viscous_number"]) for r in self.rows), [float(v) for v in IVS])
        for r in self.rows:
            self.assertEqual(r["exit_code"], "0")
            self.assertAlmostEqual(float(r["Iv"]), float(r["fluid.viscous_number"]), places=12)
            self.assertIn(r["steady"], ("True", "False"))
        # the Iv = 0.45 point is still in its transient at strain 1.5 (mu falls through the window), the
        # Iv = 0.02 one is steady (measured: mu 0.75 at Iv_run 0.018; 4.3 at 0.35, trend 8 times its error)
        by_iv = {r["fluid.viscous_number"]: r for r in self.rows}
        self.assertEqual(by_iv["0.45"]["steady"], "False", by_iv["0.45"]["steady_reason"])
        self.assertEqual(by_iv["0.02"]["steady"], "True", by_iv["0.02"]["steady_reason"])
        self.assertIn("fluid.viscous_number=0.45: ok", self.sweep_output)
        self.assertIn("NOT STEADY: ", self.sweep_output.split("fluid.viscous_number=0.45: ok")[1].splitlines()[0])

    def test_plot_shows_iv_run_phi_bulk_error_bars_and_flags(self):
        figures = []
        save = rheology.save_figure

        def keep(fig, out, dpi=120):
            figures.append(fig)
            save(fig, out, dpi)

        rheology.save_figure = keep
        try:
            png = os.path.join(self.dir, "in_process.png")
            rheology.plot_mu_phi([self.csv], png)
        finally:
            rheology.save_figure = save
        (a1, a2), = [fig.axes for fig in figures]
        rows = sorted(self.rows, key=lambda r: float(r["Iv_run"]))
        col = lambda key: [float(r[key]) for r in rows]  # noqa: E731
        for ax, y, err in ((a1, "mu", "mu_err"), (a2, "phi_bulk", "phi_bulk_err")):
            bars = ax.containers[0]
            line, _, (segments,) = bars
            self.assertEqual(list(line.get_xdata()), col("Iv_run"))
            self.assertEqual(list(line.get_ydata()), col(y))
            half = [(s[1][1] - s[0][1]) / 2 for s in segments.get_segments()]
            for h, e in zip(half, col(err)):
                self.assertAlmostEqual(h, e, delta=1e-12 * max(1.0, abs(e)))
            labels = [t.get_text() for t in ax.get_legend().get_texts()]
            self.assertIn("shear_lub: fluid.viscous_number", labels)
            self.assertFalse([t for t in labels if self.csv in t or "sweep.csv" in t], labels)
            crossed = [ln for ln in ax.lines if ln.get_marker() == "x"]
            bad = [r for r in rows if r["steady"] == "False"]
            self.assertEqual(len(bad), 1)
            self.assertEqual(len(crossed), 1)
            self.assertEqual(list(crossed[0].get_xdata()), [float(r["Iv_run"]) for r in bad])
            self.assertIn("not steady (summary.json)", labels)
        for r in rows:  # what the plot is about: the run's Iv is not the nominal one, nor phi_bulk phi
            self.assertLess(float(r["Iv_run"]), 0.95 * float(r["Iv"]))
            self.assertNotEqual(float(r["phi_bulk"]), float(r["phi"]))

    def test_cli_plot_writes_the_points_beside_the_png(self):
        png = os.path.join(self.dir, "mu_phi.png")
        r = subprocess.run([SWEEP, "plot", self.csv, "--out", png], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertGreater(os.path.getsize(png), 10000)
        with open(os.path.join(self.dir, "mu_phi.json")) as f:
            side = json.load(f)
        self.assertEqual(side["x"], "Iv_run")
        (series,) = side["series"]
        self.assertEqual(series["label"], "shear_lub: fluid.viscous_number")
        by_run = {r["run"]: r for r in self.rows}
        self.assertEqual(len(series["points"]), len(self.rows))
        for p in series["points"]:
            row = by_run[p["run"]]
            for key, col in (("x", "Iv_run"), ("mu", "mu"), ("mu_err", "mu_err"), ("phi_bulk", "phi_bulk"),
                             ("phi_bulk_err", "phi_bulk_err")):
                self.assertEqual(p[key], float(row[col]), key)
            self.assertEqual(p["steady"], row["steady"] == "True")

    def test_a_csv_without_iv_run_is_refused_by_name(self):
        old = os.path.join(self.dir, "old.csv")
        with open(self.csv) as f, open(old, "w", newline="") as g:
            rows = list(csv.DictReader(f))
            keys = [k for k in rows[0] if k != "Iv_run"]
            w = csv.DictWriter(g, fieldnames=keys, extrasaction="ignore")
            w.writeheader()
            w.writerows(rows)
        r = subprocess.run([SWEEP, "plot", old, "--out", os.path.join(self.dir, "old.png")], capture_output=True,
                           text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(f"{old}: no column 'Iv_run'", r.stderr)
        self.assertIn("--x Iv", r.stderr)


if __name__ == "__main__":
    unittest.main()
