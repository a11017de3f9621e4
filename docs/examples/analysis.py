#!/usr/bin/python3
"""A worked example of the analysis package (docs/python.md): open a run, plot mu against strain with Boyer's
law, the fabric tensor of the last /pairs frame's contacts and the contact stress from its rows beside the
observable.

  docs/examples/analysis.py RUN [FIGURE.png]      (RUN: a run directory or its run.h5, with /pairs frames)
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
import densus_analysis as da  # noqa: E402


def main(path, figure="mu_strain.png"):
    run = da.Run(path)
    obs = run.observables(["strain", "mu", "phi_bulk"])

    # mu against strain, with the window summary.json averages over and Boyer's law at the Iv run
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    s = run.summary
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(obs["strain"][1:], obs["mu"][1:], lw=0.8, label="mu = T_x / T_y")  # row 0: before the first step
    ax.axvline(s["average_from_strain"], color="grey", ls=":", label="start of the averaging window")
    if s.get("Iv_run"):
        ax.axhline(da.boyer.mu(s["Iv_run"]), color="k", ls="--", label=f"Boyer et al. 2011, Iv = {s['Iv_run']:.3g}")
    ax.set_xlabel("strain")
    ax.set_ylabel("mu")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(figure, dpi=100)

    # the window's mean and error, as summary.json has them
    mean, err, n = da.block_average(obs["strain"], obs["mu"], s["average_from_strain"], run.setting("run.blocks"))
    print(f"mu = {mean:.4f} +- {err:.4f} over {n} rows (summary.json: {s['mu']:.4f} +- {s['mu_err']:.4f})")

    # the last /pairs frame: fabric tensor of the sphere contacts, its anisotropy in the shear plane
    rows = run.pairs(-1)
    F = da.contact_fabric(rows)
    a, theta = da.planar_anisotropy(F)
    z = da.fabric.coordination(rows, s["particles"])
    print(f"/pairs/{rows.name} (strain {rows.strain:.3f}): coordination {z:.3f}, fabric diag {F[0, 0]:.3f} "
          f"{F[1, 1]:.3f} {F[2, 2]:.3f}, F_xy {F[0, 1]:+.4f}, anisotropy a = {a:.3f} along {np.degrees(theta):.0f} deg")

    # the contact stress from the rows (all of them: sphere pairs and plates) against the observable
    for name, (from_rows, observed) in da.stress.against_observables(run, rows).items():
        print(f"{name}: rows {from_rows:+.6e} Pa, observable {observed:+.6e} Pa")
    print(f"wrote {figure}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(*sys.argv[1:3])
