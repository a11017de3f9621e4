#!/usr/bin/python3
"""mu and phi_bulk against Iv_run for the two rate controls, with Boyer, Guazzelli & Pouliquen (2011).

  bench/rate_control/figure.py OUT_DIR --out bench/figures/rate_modes.png

OUT_DIR holds one run directory per point and seed (bench/rate_control/run.sh). Filled markers: the mean over
the seeds of a point, error bar the seed-to-seed standard error; open markers: single runs (seed 1), error bar
the block-average standard error (bench/rate_control/table.py).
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
    ap.add_argument("out_dir")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    import table  # noqa: E402 (beside this script)

    points = table.pooled(table.load(a.out_dir))
    fig, (axm, axp) = plt.subplots(1, 2, figsize=(10, 4.2))
    iv = np.logspace(np.log10(0.02), np.log10(0.8), 200)
    axm.plot(iv, rheology.boyer_mu(iv), "k-", lw=1, label="Boyer et al. 2011")
    axp.plot(iv, rheology.boyer_phi(iv), "k-", lw=1, label="Boyer et al. 2011")
    style = {"rate": ("o", "C0", "rate: V = gammadot H(t)"), "velocity": ("s", "C3", "velocity: V = gammadot H_0")}
    for mode, (marker, colour, label) in style.items():
        for pooled_seeds in (True, False):
            sel = sorted((q for (m, _), q in points.items() if m == mode and (q["n"] > 1) == pooled_seeds),
                         key=lambda q: q["Iv_run"])
            if not sel:
                continue
            x = [q["Iv_run"] for q in sel]
            kw = dict(fmt=marker, color=colour, capsize=3, mfc=colour if pooled_seeds else "none",
                      label=f"{label}, mean of {sel[0]['n']} seeds" if pooled_seeds else f"{label}, seed 1")
            axm.errorbar(x, [q["mu"] for q in sel], yerr=[q["mu_err"] for q in sel], **kw)
            axp.errorbar(x, [q["phi_bulk"] for q in sel], yerr=[q["phi_bulk_err"] for q in sel], **kw)
    for ax, name in ((axm, "mu = T_x / T_y"), (axp, "phi_bulk (central half of the gap)")):
        ax.set_xscale("log")
        ax.set_xlabel("Iv_run (the viscous number run over the window)")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle("scenes/shear_lub.toml, N = 1000, I_run = 0.13-0.14: the two rate controls at the same rate run",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)


if __name__ == "__main__":
    main()
