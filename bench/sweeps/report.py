#!/usr/bin/python3
"""Markdown tables of sweep results against the Boyer et al. (2011) law.
  bench/sweeps/report.py CSV [CSV ...]
For each CSV: Iv, mu +- err, mu_B, relative deviation, phi +- err, phi_B, deviation, phi_bulk, the
stress parts over T_y, and the Iv where lubrication (normal + shear) overtakes contacts.
"""
import csv
import math
import os
import sys

MU1, MU2, I0, PHI_M = 0.32, 0.7, 0.005, 0.585


def mu_b(iv):
    return MU1 + (MU2 - MU1) / (1 + I0 / iv) + iv + 2.5 * PHI_M * math.sqrt(iv)


def phi_b(iv):
    return PHI_M / (1 + math.sqrt(iv))


def f(r, k):
    try:
        return float(r[k])
    except (KeyError, ValueError):
        return float("nan")


for path in sys.argv[1:]:
    rows = [r for r in csv.DictReader(open(path)) if r.get("exit_code") == "0"]
    rows.sort(key=lambda r: f(r, "Iv"))
    label = rows[0]["label"] if rows else path
    print(f"\n{label} ({path})\n")
    print("| Iv | I | mu | mu_B | (mu-mu_B)/mu_B | phi | phi_B | phi-phi_B | phi_bulk | contact | lub N | lub S | inertial | sigma_xy/T_x | max/mean dt S |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    prev = None
    crossing = None
    for r in rows:
        iv = f(r, "Iv")
        mu, phi = f(r, "mu"), f(r, "phi")
        c, ln, ls = f(r, "mu_contact"), f(r, "mu_lub_normal"), f(r, "mu_lub_shear")
        lub = (0 if math.isnan(ln) else ln) + (0 if math.isnan(ls) else ls)
        print(f"| {iv:.3g} | {f(r, 'I'):.3g} | {mu:.3f} +- {f(r, 'mu_err'):.3f} | {mu_b(iv):.3f} | "
              f"{100 * (mu - mu_b(iv)) / mu_b(iv):+.1f} % | {phi:.3f} +- {f(r, 'phi_err'):.3f} | {phi_b(iv):.3f} | "
              f"{phi - phi_b(iv):+.3f} | {f(r, 'phi_bulk'):.3f} | {c:.3f} | {ln:.3f} | {ls:.3f} | {f(r, 'mu_inertial'):.4f} | "
              f"{f(r, 'sigma_xy_over_Tx'):.3f} | {f(r, 'max_dt_D'):.2f}/{f(r, 'mean_dt_D'):.2f} |")
        d = lub - c
        if prev is not None and prev[1] < 0 <= d and crossing is None:
            crossing = prev[0] + (iv - prev[0]) * (-prev[1]) / (d - prev[1])
        prev = (iv, d)
    if crossing:
        print(f"\nlubrication (normal + shear) overtakes contacts at Iv = {crossing:.3f} (linear interpolation)")
    elif rows:
        print("\nlubrication does not overtake contacts in this range")
