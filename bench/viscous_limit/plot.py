#!/usr/bin/python3
"""The viscous limit in a figure: mu / mu_B and phi - phi_B against the inertial number I, one line per Iv
(the plain runs iv*_I* of the viscous_limit grid, read from the JSON that table.py writes with --json).

  bench/viscous_limit/plot.py TABLE.json FIGURE.png

Left: mu over Boyer's mu_B(Iv_run) with the block error. Right: phi_bulk - phi_B on the true volume (filled)
and on the contact-shell volume (open), with phi_bulk's error; the grey band is the goal (+-0.01).
"""
import json
import os
import sys

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import boyer  # noqa: E402


def main(table, figure):
    rows = [r for r in json.load(open(table)) if os.path.basename(r["dir"]).count("_") == 1]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for iv in sorted({round(r["Iv"], 9) for r in rows}):
        g = sorted((r for r in rows if round(r["Iv"], 9) == iv), key=lambda r: r["I"])
        i = [r["I"] for r in g]
        mub = [boyer.mu(r["Iv_run"]) for r in g]
        phib = [boyer.phi(r["Iv_run"]) for r in g]
        line = a.errorbar(i, [r["mu"] / m for r, m in zip(g, mub)], yerr=[r["mu_err"] / m for r, m in zip(g, mub)],
                          marker="o", capsize=3, label=f"Iv = {iv:g}")
        c = line[0].get_color()
        b.errorbar(i, [r["phi_bulk"] - p for r, p in zip(g, phib)], yerr=[r["phi_bulk_err"] for r in g], marker="o",
                   color=c, capsize=3, label=f"Iv = {iv:g}, true volume")
        b.errorbar(i, [r["phi_shell"] - p for r, p in zip(g, phib)], yerr=[r["phi_bulk_err"] for r in g], marker="o",
                   mfc="none", ls="--", color=c, capsize=3, label=f"Iv = {iv:g}, contact shell")
    a.axhspan(0.95, 1.05, color="0.85", zorder=0)
    a.axhline(1, color="k", lw=0.8)
    a.set_xscale("log")
    a.set_xlabel("inertial number I (rate mode: the I run)")
    a.set_ylabel("mu / mu_Boyer(Iv)")
    a.legend(fontsize=8)
    b.axhspan(-0.01, 0.01, color="0.85", zorder=0)
    b.axhline(0, color="k", lw=0.8)
    b.set_xscale("log")
    b.set_xlabel("inertial number I")
    b.set_ylabel("phi_bulk - phi_Boyer(Iv)")
    b.legend(fontsize=7)
    for ax in (a, b):  # the I run, as plain numbers
        ax.set_xticks(sorted({r["I"] for r in rows}))
        ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
    fig.suptitle("scenes/shear_lub.toml in rate mode, N = 1000: mu and phi against I at fixed Iv")
    fig.tight_layout()
    fig.savefig(figure, dpi=120)
    print(f"wrote {figure}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
