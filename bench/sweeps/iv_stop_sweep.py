#!/usr/bin/python3
"""The 8-point mu(Iv) sweep with the stopping rule: a table against the law of
Boyer, Guazzelli & Pouliquen (2011) with and without the fluid's own viscous stress, the stop of each run, its
CPU seconds, and the wall time the sweep would take on 2 free cores (the runs' CPU seconds packed two at a
time in the sweep's order); figure of mu, phi and phi_bulk against Iv.

  bench/sweeps/iv_stop_sweep.py SWEEP.csv FIG.png [--wall SECONDS]   (--wall: the measured wall of the sweep)
"""
import argparse
import heapq
import math
import os
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "reproduce"))
import rheology as R  # noqa: E402  (the sweep CSV readers)
from densus_analysis import boyer  # noqa: E402  (on the path that rheology puts it on)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("csv")
    p.add_argument("fig")
    p.add_argument("--wall", type=float, default=math.nan)
    a = p.parse_args()
    rows = sorted(R.ok_rows(a.csv), key=lambda r: R.num(r, "Iv"))
    n = R.num
    print("| Iv (set) | stop | strain | transient | window | mu +- err | mu_visc | mu - mu_visc | mu_B | (mu - mu_B)/mu_B "
          "| (mu - mu_visc - mu_B)/mu_B | phi | phi_bulk | phi_B | phi_bulk - phi_B | C / N / S / fluid (%) "
          "| CPU s | wall s |")
    print("|" + "---|" * 19)
    for r in rows:
        iv = n(r, "Iv")
        mu, err, mv = n(r, "mu"), n(r, "mu_err"), n(r, "mu_fluid_viscous")
        mv = 0.0 if math.isnan(mv) else mv
        mub, phib = boyer.mu(iv), boyer.phi(iv)
        parts = [n(r, k) for k in ("mu_contact", "mu_lub_normal", "mu_lub_shear")] + [mv]
        tot = sum(parts)
        split = " / ".join(f"{100 * x / tot:.0f}" for x in parts)
        tr = n(r, "transient_strain")
        try:
            w0, w1 = (float(v) for v in str(r.get("window_strain", "")).strip("[]").split(","))
            win = f"{w0:.2f}-{w1:.2f}"
        except ValueError:
            win = "-"

        print(f"| {iv:g} | {r.get('stop_reason', '')} | {n(r, 'strain'):.2f} | "
              f"{'-' if math.isnan(tr) else f'{tr:.2f}'} | {win} | {mu:.3f} +- {err:.3f} | {mv:.4f} | {mu - mv:.3f} | "
              f"{mub:.3f} | {100 * (mu - mub) / mub:+.1f} % | {100 * (mu - mv - mub) / mub:+.1f} % | {n(r, 'phi'):.4f} | "
              f"{n(r, 'phi_bulk'):.4f} | {phib:.4f} | {n(r, 'phi_bulk') - phib:+.4f} | {split} | "
              f"{n(r, 'cpu_seconds'):.0f} | {n(r, 'wall_seconds'):.0f} |")
    cpu = [n(r, "cpu_seconds") for r in R.read_csv(a.csv)]  # the sweep's order (snakemake's, roughly)
    slots = [0.0, 0.0]
    for c in cpu:
        t = heapq.heappop(slots)
        heapq.heappush(slots, t + c)
    lpt = [0.0, 0.0]
    for c in sorted(cpu, reverse=True):
        t = heapq.heappop(lpt)
        heapq.heappush(lpt, t + c)
    print(f"\nCPU seconds (shear loops): {sum(cpu):.0f}; on 2 free cores, two runs at a time: {max(slots):.0f} s in the "
          f"sweep's order, {max(lpt):.0f} s longest first; measured wall of the sweep: {a.wall:.0f} s")
    iv = np.array([n(r, "Iv") for r in rows])
    f, ax = plt.subplots(1, 2, figsize=(10, 4))
    x = np.logspace(np.log10(0.003), np.log10(0.6), 200)
    ax[0].plot(x, boyer.mu(x), "k-", lw=1, label="Boyer et al. 2011")
    ax[0].fill_between(x, 0.9 * boyer.mu(x), 1.1 * boyer.mu(x), color="0.9")
    mv = np.array([0.0 if math.isnan(n(r, "mu_fluid_viscous")) else n(r, "mu_fluid_viscous") for r in rows])
    mu = np.array([n(r, "mu") for r in rows])
    ax[0].errorbar(iv, mu, yerr=[n(r, "mu_err") for r in rows], fmt="o", ms=4, capsize=2,
                   label="with the fluid's eta gammadot")
    ax[0].plot(iv, mu - mv, "s", mfc="none", ms=5, label="pairs only (without it)")
    ax[0].set_xscale("log")
    ax[0].set_xlabel("$I_v$")
    ax[0].set_ylabel(r"$\mu$")
    ax[0].legend(fontsize=8)
    ax[1].plot(x, boyer.phi(x), "k-", lw=1, label="Boyer et al. 2011")
    ax[1].fill_between(x, boyer.phi(x) - 0.02, boyer.phi(x) + 0.02, color="0.9")
    ax[1].plot(iv, [n(r, "phi") for r in rows], "o", ms=4, label="phi (cell)")
    ax[1].plot(iv, [n(r, "phi_bulk") for r in rows], "s", ms=4, label="phi_bulk")
    ax[1].set_xscale("log")
    ax[1].set_xlabel("$I_v$")
    ax[1].set_ylabel(r"$\phi$")
    ax[1].legend(fontsize=8)
    f.suptitle("mu(Iv) sweep with run.target_mu_rel_err = 0.01 (cap strain 10), N = 1000, I = 0.14")
    f.tight_layout()
    f.savefig(a.fig, dpi=130)
    print(f"wrote {a.fig}")


if __name__ == "__main__":
    main()
