#!/usr/bin/python3
"""Coupled against uncoupled shear transient (`tools/sweep grid pfv_transient --out OUT`): T_x/T_y, phi and
the pore pressure against strain, the peak of T_x/T_y and the late-window means; writes the figure.
Usage: pfv_transient.py OUT [FIGURE]
OUT: the grid's directory (runs in OUT/runs/pfv_transient/{coupled,uncoupled}[_more]) or the directory of the runs."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run, boyer, series_dir  # noqa: E402


def series(path, names):
    # row 0 is the state before the first step (no plate force yet from a loaded packing)
    return dict(Run(path).observables(names, skip_first=True))


def smooth(x, n=5):  # running mean over n rows (observe_interval 100 steps each), edges kept raw
    if len(x) <= n:
        return x
    y = np.array(x, float)
    y[n // 2 : len(x) - n // 2] = np.convolve(x, np.ones(n) / n, mode="valid")
    return y


def run_dir(out, k):  # the continued run (OUT/k_more, its history included) when there is one
    return f"{out}/{k}_more" if os.path.exists(f"{out}/{k}_more/summary.json") else f"{out}/{k}"


def main():
    out = series_dir(sys.argv[1], "pfv_transient")
    fig_path = sys.argv[2] if len(sys.argv) > 2 else "bench/figures/pfv_transient.png"
    names = ["strain", "T_x", "T_y", "mu", "phi", "sigma_xy", "sigma_xy_fluid", "pore_pressure",
             "pore_pressure_bottom", "pore_pressure_min", "pore_pressure_max", "max_dt_D_fluid"]
    runs = {k: series(f"{run_dir(out, k)}/run.h5", names) for k in ("coupled", "uncoupled")}
    fig, ax = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    for k, style in (("coupled", "-"), ("uncoupled", "--")):
        r = runs[k]
        g = r["strain"]
        ax[0].plot(g, smooth(r["T_x"] / r["T_y"]), style, label=f"{k}: T_x/T_y")
        ax[0].plot(g, smooth(r["sigma_xy"] / r["T_y"]), style, alpha=0.4, label=f"{k}: sigma_xy/T_y")
        ax[1].plot(g, r["phi"], style, label=k)
        if "pore_pressure" in r:
            ax[2].plot(g, r["pore_pressure"], style, label="mean pore pressure")
            ax[2].plot(g, r["pore_pressure_bottom"], ":", label="at the bottom plate")
    ax[0].axhline(boyer.mu(0.21), color="grey", lw=0.8, label="Boyer et al. 2011, Iv = 0.21")
    ax[1].axhline(boyer.phi(0.21), color="grey", lw=0.8, label="Boyer et al. 2011")
    ax[0].set_ylabel("T_x / T_y (running mean of 5 rows)")
    ax[1].set_ylabel("phi")
    ax[2].set_ylabel("p (Pa)")
    ax[2].set_xlabel("strain")
    for a in ax:
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    ax[0].set_title("N = 1000, I = 0.14, Iv = 0.21, alpha = 100: coupled vs uncoupled")
    fig.tight_layout()
    fig.savefig(fig_path, dpi=110)
    print(f"figure: {fig_path}")
    for k, r in runs.items():
        g, mu = r["strain"], smooth(r["T_x"] / r["T_y"])
        i = int(np.argmax(mu))
        late = g >= 0.5 * g[-1]
        line = (f"{k}: peak T_x/T_y {mu[i]:.3f} at strain {g[i]:.3f}; strain {0.5 * g[-1]:.2f}-{g[-1]:.2f}: "
                f"T_x/T_y {np.mean(r['T_x'][late] / r['T_y'][late]):.3f}, sigma_xy/T_x "
                f"{np.mean(r['sigma_xy'][late]) / np.mean(r['T_x'][late]):.3f}, phi {np.mean(r['phi'][late]):.4f} "
                f"(start {r['phi'][0]:.4f}, min {np.min(r['phi']):.4f})")
        if "pore_pressure" in r:
            p = r["pore_pressure"]
            j = int(np.argmin(p))
            line += (f"; pore pressure min {p[j]:.1f} Pa at strain {g[j]:.3f}, late mean {np.mean(p[late]):.1f} Pa, "
                     f"bottom late mean {np.mean(r['pore_pressure_bottom'][late]):.1f} Pa, "
                     f"mu_fluid late {np.mean(r['sigma_xy_fluid'][late]) / np.mean(r['T_y'][late]):.4f}, "
                     f"max dt D_fluid {np.max(r['max_dt_D_fluid']):.3g}")
        print(line)
        for d in sorted({f"{out}/{k}", run_dir(out, k)}):
            s = json.load(open(f"{d}/summary.json"))
            keys = [x for x in s if x.startswith("time_") or x in ("flow_builds", "factorisations_per_strain",
                                                                      "steps", "strain", "wall_seconds", "mu_fluid",
                                                                      "pore_pressure", "mu", "phi")]
            print("  ", d, {x: s[x] for x in keys})


if __name__ == "__main__":
    main()
