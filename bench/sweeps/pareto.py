#!/usr/bin/python3
"""Run time against error: mu and phi_bulk at Iv = 0.02 and 0.2 (scenes/shear_lub.toml,
N = 1000, one prepared packing) against a converged reference, for the time-step factor, the triangulation
rebuild tolerance, N, the averaging window and the stopping rule, plotted against CPU seconds per estimate
with the Pareto front.

  bench/sweeps/pareto.py RUNS.json FIG.png

RUNS.json: {"reference": {"0.02": DIR, "0.2": DIR}, "cost": {"0.02": DIR, ...} (runs with cpu_seconds, the
default settings), "points": [{"iv": "0.02", "family": "dt factor", "label": "0.1", "dir": DIR}, ...],
"series": {"0.02": [DIR, ...]} (default-settings runs whose observables give the window and stopping-rule
points)}. Window and stopping-rule points are replays of the observed mu series (densus_analysis.steady, the
C++ rule); their error is the RMS over the series of |estimate - reference|.
CPU cost of a run without cpu_seconds (older runs, wall time on a loaded machine): its steps
per unit strain times its step cost in contact-kernel passes (wall / time_contact of the same run, which the
load scales alike) times N, relative to the cost run's, times the cost run's CPU seconds per unit strain.
"""
import json
import math
import os
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run, steady  # noqa: E402


def summary(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


def series(d):
    """strain, mu (the fluid's own viscous part taken out, to compare with references without it), phi_bulk."""
    o = Run(d).observables(["strain", "mu", "T_y", "sigma_xy_fluid_viscous", "phi_bulk"])
    strain, mu = o["strain"], o["mu"]
    if "sigma_xy_fluid_viscous" in o:
        ty = o["T_y"]
        mu = np.where(ty != 0, mu - o["sigma_xy_fluid_viscous"] / np.where(ty != 0, ty, 1), 0.0)
    return strain, mu, o["phi_bulk"]


def per_strain_cost(d, calib):
    """CPU seconds per unit strain: measured, or scaled from the calibration run (module docstring)."""
    s = summary(d)
    if s.get("cpu_seconds"):
        return s["cpu_seconds"] / s["strain"]
    c = summary(calib)

    def work(j):
        return j["steps"] / j["strain"] * j["wall_seconds"] / j["time_contact"] * j["particles"]

    return c["cpu_seconds"] / c["strain"] * work(s) / work(c)


def window_mean(strain, x, a, b):
    m = (strain >= a) & (strain <= b)
    return float(np.mean(x[m])) if m.any() else math.nan


def main(spec_path, fig):
    spec = json.load(open(spec_path))
    rows = []
    for iv, rdir in spec["reference"].items():
        ref = summary(rdir)
        mu_ref, phi_ref = ref["mu"], ref["phi_bulk"]
        calib = spec["cost"][iv]
        c0 = per_strain_cost(calib, calib)

        def add(family, label, cpu, dmu, dphi, n=1):
            rows.append(dict(iv=iv, family=family, label=label, cpu=cpu, mu_err=100 * abs(dmu) / mu_ref,
                             phi_err=abs(dphi), runs=n))

        # separate runs: their own summary window
        for p in spec["points"]:
            if p["iv"] != iv:
                continue
            s = summary(p["dir"])
            cost = per_strain_cost(p["dir"], calib) * s["strain"]
            add(p["family"], p["label"], cost, s["mu"] - mu_ref, s["phi_bulk"] - phi_ref)
        runs = [series(d) for d in spec["series"][iv]]
        # averaging window of length W after the transient (a fixed guess, strain 2, or the MSER-5
        # cut of each run): every disjoint window [a + k W, a + (k + 1) W] of each run is one estimate a fresh
        # run of strain a + W would make (the same transient, an independent stretch of the steady state)
        for w in (1, 2, 3, 4, 6):
            for kind in ("from 2", "MSER"):
                e_mu, e_phi, cost = [], [], []
                for strain, mu, phi in runs:
                    a = 2.0
                    if kind == "MSER":
                        start, ok = steady.mser5(mu[1:])  # the row before the shear left out, as the run does
                        start += 1
                        if not ok:
                            continue
                        a = strain[start]
                    k = 0
                    while strain[-1] >= a + (k + 1) * w - 1e-6:
                        lo = a + k * w
                        e_mu.append(window_mean(strain, mu, lo, lo + w) - mu_ref)
                        e_phi.append(window_mean(strain, phi, lo, lo + w) - phi_ref)
                        cost.append((a + w) * c0)
                        k += 1
                if e_mu:
                    add(f"window {kind}", f"W={w}", np.mean(cost), math.sqrt(np.mean(np.square(e_mu))),
                        math.sqrt(np.mean(np.square(e_phi))), len(e_mu))
        # the stopping rule on the prefixes of each series (checked every observation, as the run does)
        for rel in (0.03, 0.02, 0.015, 0.01, 0.007):
            e_mu, e_phi, cost = [], [], []
            for strain, mu, phi in runs:
                n = steady.stop_index(mu, rel=rel, first=50, strain=strain)
                if n is None:
                    continue
                st = steady.steady_state(mu[:n], rel=rel, strain=strain[:n])
                e_mu.append(st["mean"] - mu_ref)
                e_phi.append(float(np.mean(phi[st["start"]:n])) - phi_ref)
                cost.append(strain[n - 1] * c0)
            if e_mu:
                add("stopping rule", f"{100 * rel:g}%", np.mean(cost), math.sqrt(np.mean(np.square(e_mu))),
                    math.sqrt(np.mean(np.square(e_phi))), f"{len(e_mu)}/{len(runs)}")
    # table
    print("| Iv | lever | setting | runs | CPU s (1 core) | mu error (%) | phi_bulk error | on the front |")
    print("|---|---|---|---|---|---|---|---|")
    fam = sorted({r["family"] for r in rows})
    colors = dict(zip(fam, plt.rcParams["axes.prop_cycle"].by_key()["color"]))
    f, ax = plt.subplots(2, 2, figsize=(11, 8.5))
    for i, iv in enumerate(spec["reference"]):
        sub = [r for r in rows if r["iv"] == iv]
        ref = summary(spec["reference"][iv])
        floor = {"mu_err": 100 * ref["mu_err"] / ref["mu"], "phi_err": ref["phi_bulk_err"]}
        for j, key in enumerate(("mu_err", "phi_err")):
            pts = sorted(sub, key=lambda r: r["cpu"])
            front, best = [], math.inf
            for r in pts:
                if r[key] < best:
                    best = r[key]
                    front.append(r)
                    r.setdefault("front", []).append(key)
            a = ax[i][j]
            for r in sub:
                a.scatter(r["cpu"], max(r[key], 1e-5), color=colors[r["family"]], label=r["family"], s=25)
                a.annotate(r["label"], (r["cpu"], max(r[key], 1e-5)), fontsize=6, xytext=(2, 2),
                           textcoords="offset points")
            a.step([r["cpu"] for r in front], [max(r[key], 1e-5) for r in front], where="post", color="k", lw=0.8)
            a.axhspan(1e-5, floor[key], color="0.92", zorder=0, label="reference's own standard error")
            a.set_xscale("log")
            a.set_yscale("log")
            a.set_ylim(bottom=0.3 * min(max(r[key], 1e-5) for r in sub))
            a.set_xlabel("CPU seconds per estimate (1 core, N = 1000 unless labelled)")
            a.set_ylabel("|mu - mu_ref| / mu_ref (%)" if key == "mu_err" else "|phi_bulk - phi_ref|")
            a.set_title(f"Iv = {iv}")
            if key == "mu_err":
                a.axhline(2, color="grey", ls=":", lw=0.8)
                a.axhline(1, color="grey", ls="--", lw=0.8)
            else:
                a.axhline(0.002, color="grey", ls="--", lw=0.8)
            h, l = a.get_legend_handles_labels()
            u = dict(zip(l, h))
            a.legend(u.values(), u.keys(), fontsize=6)
        for r in sorted(sub, key=lambda r: (r["family"], r["cpu"])):
            fr = "/".join("mu" if k == "mu_err" else "phi" for k in r.get("front", []))
            print(f"| {iv} | {r['family']} | {r['label']} | {r['runs']} | {r['cpu']:.0f} | {r['mu_err']:.2f} | "
                  f"{r['phi_err']:.4f} | {fr} |")
    f.suptitle("Run time against error (scenes/shear_lub.toml, one packing; black: Pareto front)")
    f.tight_layout()
    f.savefig(fig, dpi=130)
    print(f"wrote {fig}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
