#!/usr/bin/python3
"""mu and phi_bulk against Iv_run for the two rate controls, with Boyer, Guazzelli & Pouliquen (2011).

  bench/rate_control/figure.py OUT_DIR --out bench/figures/rate_modes.png

OUT_DIR holds one run directory per point (bench/rate_control/run.sh); each summary.json gives rate_control,
Iv_run, I_run, mu, mu_err, phi_bulk, phi_bulk_err. Error bars: one standard error (block averages).
"""
import argparse
import glob
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "reproduce"))
import rheology  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out_dir")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    runs = [json.load(open(f)) for f in glob.glob(os.path.join(a.out_dir, "*", "summary.json"))]
    fig, (axm, axp) = plt.subplots(1, 2, figsize=(10, 4.2))
    iv = np.logspace(np.log10(0.02), np.log10(0.8), 200)
    axm.plot(iv, rheology.boyer_mu(iv), "k-", lw=1, label="Boyer et al. 2011")
    axp.plot(iv, rheology.boyer_phi(iv), "k-", lw=1, label="Boyer et al. 2011")
    style = {"rate": ("o", "C0", "rate: V = gammadot H(t)"), "velocity": ("s", "C3", "velocity: V = gammadot H_0")}
    for mode, (marker, colour, label) in style.items():
        sel = sorted((r for r in runs if r["rate_control"] == mode), key=lambda r: r["Iv_run"])
        if not sel:
            continue
        x = [r["Iv_run"] for r in sel]
        axm.errorbar(x, [r["mu"] for r in sel], yerr=[r["mu_err"] for r in sel], fmt=marker, color=colour,
                     mfc="none" if mode == "velocity" else colour, capsize=3, label=label)
        axp.errorbar(x, [r["phi_bulk"] for r in sel], yerr=[r["phi_bulk_err"] for r in sel], fmt=marker,
                     color=colour, mfc="none" if mode == "velocity" else colour, capsize=3, label=label)
    for ax, name in ((axm, "mu = T_x / T_y"), (axp, "phi_bulk (central half of the gap)")):
        ax.set_xscale("log")
        ax.set_xlabel("Iv_run (the viscous number run over the window)")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle("scenes/shear_lub.toml, N = 1000, I_run = 0.14: the two rate controls at the same rate run",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)


if __name__ == "__main__":
    main()
