#!/usr/bin/python3
"""Coupled against uncoupled shear to the steady state (`tools/sweep grid pfv_transient --out OUT --param
strain=S --param more=MORE`: the same packing, scenes/shear_pfv.toml with and without fluid.coupling, continued
by restart to strain MORE; OUT the grid's directory or the directory of the runs).

    pfv_steady.py OUT [FROM] [FIGURE]

Joins each run's legs (OUT/k and OUT/k_more), prints T_x/T_y, phi_bulk and the mean pore pressure over T_y
in windows of 2 units of strain, the earliest strain from which the means to the end agree (mu within 3 %,
phi_bulk within 0.005, |p| / T_y below 0.02), the block averages (10 blocks, summary.json's estimator) from
strain FROM (default 12) to the end with their standard errors and the coupled-minus-uncoupled differences, and
draws T_x/T_y, phi_bulk and
p / T_y against strain for both (FIGURE, default bench/figures/pfv_steady.png).
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run, batch_means, series_dir  # noqa: E402

NAMES = ("strain", "T_x", "T_y", "phi_bulk", "pore_pressure", "H", "shear_rate")


def load(out, k):
    # A continued run's run.h5 holds the observables of the first leg too (the restart copies them).
    for leg in (k + "_more", k):
        try:
            return dict(Run(f"{out}/{leg}").observables(NAMES, skip_first=True))
        except (OSError, FileNotFoundError):
            pass
    raise SystemExit(f"no run.h5 in {out}/{k}")


def block(x, blocks=10):
    """(mean, standard error) of `blocks` batch means, as summary.json's averages."""
    b = batch_means(x, blocks)
    return b["mean"], b["err"]


def smooth(x, n=9):  # running mean over n rows, edges kept raw
    if len(x) <= n:
        return x
    y = np.array(x, float)
    y[n // 2 : len(x) - n // 2] = np.convolve(x, np.ones(n) / n, mode="valid")
    return y


def main():
    out = series_dir(sys.argv[1], "pfv_transient")
    start = float(sys.argv[2]) if len(sys.argv) > 2 else 12.0
    fig_path = sys.argv[3] if len(sys.argv) > 3 else "bench/figures/pfv_steady.png"
    c, u = load(out, "coupled"), load(out, "uncoupled")
    for r in (c, u):
        r["mu"] = r["T_x"] / r["T_y"]
    end = min(c["strain"][-1], u["strain"][-1])
    print("| strain | T_x/T_y coupled | uncoupled | phi_bulk coupled | uncoupled | p / T_y coupled |")
    print("|---|---|---|---|---|---|")
    agree_from = None
    for a in np.arange(0, np.floor(end / 2) * 2, 2.0):
        mc = (c["strain"] >= a) & (c["strain"] < a + 2)
        mu = (u["strain"] >= a) & (u["strain"] < a + 2)
        x = [c["mu"][mc].mean(), u["mu"][mu].mean(), c["phi_bulk"][mc].mean(), u["phi_bulk"][mu].mean(),
             (c["pore_pressure"][mc] / c["T_y"][mc]).mean()]
        print(f"| {a:.0f}-{a + 2:.0f} | {x[0]:.3f} | {x[1]:.3f} | {x[2]:.4f} | {x[3]:.4f} | {x[4]:+.4f} |")
    # The earliest start from which the means to the end agree (mu within 3 %, phi_bulk within 0.005,
    # |p| / T_y below 0.02): the windows of 2 fluctuate more than that (single windows reach |p| / T_y = 0.05).
    for a in np.arange(0, end - 4, 1.0):
        mc, mu = c["strain"] >= a, u["strain"] >= a
        if (abs(c["mu"][mc].mean() / u["mu"][mu].mean() - 1) < 0.03
                and abs(c["phi_bulk"][mc].mean() - u["phi_bulk"][mu].mean()) < 0.005
                and abs((c["pore_pressure"][mc] / c["T_y"][mc]).mean()) < 0.02):
            agree_from = a
            break
    print(f"means from strain {agree_from} to the end agree (mu 3 %, phi_bulk 0.005, |p| / T_y 0.02)")
    mc, mu = c["strain"] >= start, u["strain"] >= start
    res = {}
    for name, rc, ru in (("T_x/T_y", c["mu"][mc], u["mu"][mu]), ("phi_bulk", c["phi_bulk"][mc], u["phi_bulk"][mu])):
        (a, ea), (b, eb) = block(rc), block(ru)
        res[name] = (a, ea, b, eb)
        print(f"strain {start:g}-{end:.1f}, {name}: coupled {a:.4f} +- {ea:.4f}, uncoupled {b:.4f} +- {eb:.4f}, "
              f"difference {a - b:+.4f} +- {np.hypot(ea, eb):.4f} ({100 * (a / b - 1):+.2f} %)")
    p, ep = block(c["pore_pressure"][mc] / c["T_y"][mc])
    print(f"strain {start:g}-{end:.1f}, mean pore pressure / T_y (coupled): {p:+.4f} +- {ep:.4f}")

    fig, ax = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    for r, lab, style in ((c, "coupled", "-"), (u, "uncoupled", "--")):
        ax[0].plot(r["strain"], smooth(r["mu"]), style, lw=1, label=lab)
        ax[1].plot(r["strain"], smooth(r["phi_bulk"]), style, lw=1, label=lab)
    ax[2].plot(c["strain"], smooth(c["pore_pressure"] / c["T_y"]), "-", lw=1, label="coupled: mean pore pressure")
    ax[2].axhspan(-0.02, 0.02, color="grey", alpha=0.2, label="+-2 % of T_y")
    for a in ax[:2]:
        a.axvline(start, color="grey", lw=0.8)
    ax[0].set_ylabel("T_x / T_y (running mean of 9 rows)")
    ax[1].set_ylabel("phi_bulk")
    ax[2].set_ylabel("p / T_y")
    ax[2].set_xlabel("strain")
    for a in ax:
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    ax[0].set_title(f"shear_pfv, N = 1000, alpha = 100: from strain {start:g}, T_x/T_y "
                    f"{res['T_x/T_y'][0]:.3f} vs {res['T_x/T_y'][2]:.3f}", fontsize=9)
    fig.tight_layout()
    fig.savefig(fig_path, dpi=110)
    print(f"figure: {fig_path}")


if __name__ == "__main__":
    main()
