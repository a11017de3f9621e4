#!/usr/bin/python3
"""mu and phi_bulk against Iv_run for the two rate controls, with Boyer, Guazzelli & Pouliquen (2011).

  bench/rate_control/figure.py RUNS_DIR [RUNS_DIR ...] [--labels A,B] --out bench/figures/rate_modes.png

RUNS_DIR holds one run directory per point and seed (the rate_control grid's OUT/runs/rate_control and
OUT/runs/rate_long, tools/reproduce/grids.py; `tools/sweep grid rate_control` draws this figure). Filled
markers: the mean over the seeds of a point, error bar the seed-to-seed standard error; open markers: single
runs (seed 1), error bar the block-average standard error (bench/rate_control/table.py).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools", "reproduce"))
sys.path.insert(0, HERE)
import rheology  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out_dirs", nargs="+")
    ap.add_argument("--labels", help="comma-separated, one per OUT_DIR")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    import table  # noqa: E402 (beside this script)

    labels = a.labels.split(",") if a.labels else [""] * len(a.out_dirs)
    fig, ax = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    (axm, axp), (axdm, axdp) = ax
    iv = np.logspace(np.log10(0.03), np.log10(0.7), 200)
    axm.plot(iv, rheology.boyer_mu(iv), "k-", lw=1, label="Boyer et al. 2011")
    axp.plot(iv, rheology.boyer_phi(iv), "k-", lw=1)
    axdm.axhline(1, color="k", lw=1)
    axdp.axhline(0, color="k", lw=1)
    # per OUT_DIR: (rate marker, velocity marker); in the lower panels a small horizontal shift per series keeps
    # the bars apart (x = Iv_run times the factor the legend gives)
    markers = [("o", "s"), ("D", "^"), ("P", "X")]
    series = 0
    for d, (out_dir, tag) in enumerate(zip(a.out_dirs, labels)):
        points = table.pooled(table.load(out_dir))
        style = {"rate": (markers[d][0], "C0", "rate (V = gammadot H(t))", 1.0),
                 "velocity": (markers[d][1], "C3", "velocity (V = gammadot H_0)", 1.0)}
        for mode, (marker, colour, label, _) in style.items():
            for pooled_seeds in (True, False):
                sel = sorted((q for (m, _), q in points.items() if m == mode and (q["n"] > 1) == pooled_seeds),
                             key=lambda q: q["Iv_run"])
                if not sel:
                    continue
                shift = 1 + 0.02 * series
                series += 1
                x = np.array([q["Iv_run"] for q in sel])
                mu = np.array([q["mu"] for q in sel])
                mue = np.array([q["mu_err"] for q in sel])
                ph = np.array([q["phi_bulk"] for q in sel])
                phe = np.array([q["phi_bulk_err"] for q in sel])
                what = f"mean of {sel[0]['n']} seeds" if pooled_seeds else "seed 1"
                kw = dict(fmt=marker, color=colour, capsize=3, ms=6, mfc=colour if pooled_seeds else "none",
                          label=f"{label}, {what}" + (f", {tag}" if tag else "") + f"; lower row x {shift:.2f}")
                axm.errorbar(x, mu, yerr=mue, **kw)
                axp.errorbar(x, ph, yerr=phe, **kw | {"label": None})
                mb = rheology.boyer_mu(x)
                axdm.errorbar(x * shift, mu / mb, yerr=mue / mb, **kw | {"label": None})
                axdp.errorbar(x * shift, ph - rheology.boyer_phi(x), yerr=phe, **kw | {"label": None})
    for a_, name in ((axm, "mu = T_x / T_y"), (axp, "phi_bulk (central half of the gap)"),
                     (axdm, "mu / mu_Boyer(Iv_run)"), (axdp, "phi_bulk - phi_Boyer(Iv_run)")):
        a_.set_xscale("log")
        a_.set_ylabel(name)
        a_.grid(alpha=0.3, which="both")
    for a_ in (axdm, axdp):
        a_.set_xlabel("Iv_run (the viscous number run over the averaging window)")
    fig.legend(loc="lower center", ncol=2, fontsize=7.5, frameon=False)
    fig.suptitle("scenes/shear_lub.toml, N = 1000, I_run = 0.14: the two rate controls at the same rate run "
                 "(lower row: against the law at each point's own Iv_run)", fontsize=10)
    fig.tight_layout(rect=(0, 0.1, 1, 0.97))
    fig.savefig(a.out, dpi=120)

if __name__ == "__main__":
    main()
