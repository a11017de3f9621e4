#!/usr/bin/python3
"""Coupled against uncoupled start-up transient (the paper's figure of T_x, p and phi against strain).

  tools/reproduce/transients.py COUPLED/run.h5 UNCOUPLED/run.h5 --out FIG.png --table TABLE.md [--iv 0.21]

Reads the observables of two runs of the same scene and packing, one with the DEM-PFV coupling and one
without: T_x/T_y, phi, and the pore pressure (mean, and at the bottom plate, which is undrained) against
strain; writes the figure and a Markdown table (peak of T_x/T_y and its strain, window means over the
second half of the run, the pore-pressure minimum). Debian's /usr/bin/python3 (numpy, h5py, matplotlib).
"""
import os
import sys

import numpy as np

import rheology

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from densus_analysis import Run, boyer  # noqa: E402

NAMES = ["strain", "T_x", "T_y", "phi", "sigma_xy", "pore_pressure", "pore_pressure_bottom"]


def series(path):
    """The observables of a run.h5 as arrays; row 0 (before the first shear step) is dropped."""
    return dict(Run(path).observables(NAMES, skip_first=True))


def smooth(x, n=5):
    """Running mean over n rows (edges kept raw): the peak of a noisy series."""
    x = np.asarray(x, float)
    if len(x) <= n:
        return x
    y = x.copy()
    y[n // 2: len(x) - n // 2] = np.convolve(x, np.ones(n) / n, mode="valid")
    return y


def summarise(r):
    """Peak of T_x/T_y (running mean of 5 rows), window means over the second half of the strain."""
    g, mu = r["strain"], r["T_x"] / r["T_y"]
    ms = smooth(mu)
    i = int(np.argmax(ms))
    late = g >= 0.5 * g[-1]
    out = {"peak_mu": ms[i], "peak_strain": g[i], "from": 0.5 * g[-1], "to": g[-1], "mu": float(np.mean(mu[late])),
           "phi": float(np.mean(r["phi"][late])), "phi_min": float(np.min(r["phi"]))}
    if "pore_pressure" in r:
        p = r["pore_pressure"]
        j = int(np.argmin(p))
        out.update(p_min=p[j], p_min_strain=g[j], p_late=float(np.mean(p[late])),
                   p_bottom_late=float(np.mean(r["pore_pressure_bottom"][late])))
    return out


def table(runs, iv):
    rows = ["| run | peak T_x/T_y (strain) | T_x/T_y, late | phi, late | min phi | mean pore pressure: min (strain) |"
            " late | at the bottom plate, late |", "|---|---|---|---|---|---|---|---|"]
    for name, r in runs.items():
        s = summarise(r)
        p = (f"{s['p_min']:.0f} Pa ({s['p_min_strain']:.2f}) | {s['p_late']:.0f} Pa | {s['p_bottom_late']:.0f} Pa"
             if "p_min" in s else " | | ")
        rows.append(f"| {name} | {s['peak_mu']:.2f} ({s['peak_strain']:.2f}) | {s['mu']:.3f} | {s['phi']:.3f} | "
                    f"{s['phi_min']:.3f} | {p} |")
    rows.append(f"| Boyer et al. 2011, Iv = {iv:g} | | {boyer.mu(iv):.3f} | {boyer.phi(iv):.3f} | | | | |")
    late = summarise(next(iter(runs.values())))
    return ("\n".join(rows) + f"\n\n(late: strain {late['from']:.2f}-{late['to']:.2f}; peak: running mean of 5 "
            "observation rows.) The paper: the coupled run's pore pressure goes negative, which raises the effective "
            "stress and the shear-stress peak; both runs reach similar steady states with p ~ 0.\n")


def plot(runs, out, iv):
    plt = rheology._pyplot()
    fig, ax = plt.subplots(3, 1, figsize=(7, 8.5), sharex=True)
    for (name, r), style in zip(runs.items(), ("-", "--")):
        g = r["strain"]
        ax[0].plot(g, smooth(r["T_x"] / r["T_y"]), style, label=f"{name}: T_x/T_y")
        ax[1].plot(g, r["phi"], style, label=name)
        if "pore_pressure" in r:
            ax[2].plot(g, r["pore_pressure"], style, label=f"{name}: mean pore pressure")
            ax[2].plot(g, r["pore_pressure_bottom"], ":", label=f"{name}: at the bottom plate")
    ax[0].axhline(boyer.mu(iv), color="grey", lw=0.8, label=f"Boyer et al. 2011, Iv = {iv:g}")
    ax[1].axhline(boyer.phi(iv), color="grey", lw=0.8, label="Boyer et al. 2011")
    ax[2].axhline(0, color="grey", lw=0.8)
    ax[0].set_ylabel("T_x / T_y (running mean of 5 rows)")
    ax[1].set_ylabel(r"$\phi$")
    ax[2].set_ylabel("p (Pa)")
    ax[2].set_xlabel(r"strain $\gamma$")
    for a in ax:
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    rheology.save_figure(fig, out, dpi=110)


def main(argv):
    import argparse
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("coupled")
    p.add_argument("uncoupled")
    p.add_argument("--out", required=True)
    p.add_argument("--table", required=True)
    p.add_argument("--iv", type=float, default=0.21)
    a = p.parse_args(argv)
    runs = {"coupled": series(a.coupled), "uncoupled": series(a.uncoupled)}
    plot(runs, a.out, a.iv)
    with open(a.table, "w") as f:
        f.write(table(runs, a.iv))
    print(f"transients: wrote {a.out} and {a.table}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
