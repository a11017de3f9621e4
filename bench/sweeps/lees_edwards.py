#!/usr/bin/python3
"""The Lees-Edwards cell against the plate cell: one row per run.

  /usr/bin/python3 bench/sweeps/lees_edwards.py NAME=RUN_DIR ...

(`tools/sweep grid lees_edwards --out OUT` runs it on its runs: plate=OUT/runs/ablation/ref_iv0.2,
LE=OUT/runs/le/le_iv0.2, the same at Iv = 0.02, "plate dry"=OUT/runs/le/plate_dry, "LE dry"=OUT/runs/le/le_dry.)

Per run (its run.h5 observables, the window of its summary.json): mu, phi, phi_bulk with the 10-block
errors of summary.json; <T_y> (the plate's measured load, or -sigma_yy of the Lees-Edwards cell: the servo
check) and <H>; the stress parts sigma_xy^part / T_y (contact, normal and shear lubrication, inertial,
T_y the imposed stress) block-averaged over the same window; the split in % of their sum; Boyer, Guazzelli
& Pouliquen (2011) mu_B and phi_B (docs/model.md section 9), as bench/sweeps/ablation.py. Then, per Iv with a
plate and a Lees-Edwards run: the phi gap to Boyer and the wall layering's share of it. Both cells hold the
wall speed V = gammadot H_0 of the start of shear, so the shear rate run is V/<H>, below the nominal one as
the packing dilates: its ratio (the slope of strain against time over the window) and the I and Iv it
gives are a column, with mu_B at that Iv beside the nominal."""
import json
import os
import pathlib
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run, block_average, boyer  # noqa: E402

PARTS = ["contact", "lub_normal", "lub_shear", "inertial"]


def law(iv):
    """Boyer's mu and phi at Iv (NaN for the dry runs, Iv = 0)."""
    if iv <= 0:
        return float("nan"), float("nan")
    return boyer.mu(iv), boyer.phi(iv)


def block(strain, x, start, blocks=10):
    """summary.json's block average of x over strain >= start: (mean, standard error)."""
    return block_average(strain, x, start, blocks)[:2]


def row(name, d):
    d = pathlib.Path(d)
    j = json.loads((d / "summary.json").read_text())
    a = j["average_from_strain"]
    o = Run(d).observables()
    st, t = o["strain"], o.time
    w = st >= a
    ratio = np.polyfit(t[w], st[w], 1)[0] / j["shear_rate"]  # the shear rate V/H actually run, / nominal
    r = {"name": name, "iv": j["Iv"], "mu": (j["mu"], j["mu_err"]), "phi": (j["phi"], j["phi_err"]),
         "phi_bulk": (j["phi_bulk"], j["phi_bulk_err"]), "Ty": block(st, o["T_y"], a),
         "H": block(st, o["H"], a), "strain": j["strain"], "window": a, "ratio": ratio,
         "I": j["I"]}
    for p in PARTS:
        r[p] = block(st, o[f"sigma_xy_{p}"] / j["normal_stress"], a)
    return r


def pm(v, f="%.3f"):
    return (f + " +- " + f) % v


rows = [row(*arg.split("=", 1)) for arg in sys.argv[1:]]
print("| run | Iv | gammadot / nominal: I, Iv run | mu | (mu - mu_B)/mu_B | at the Iv run | phi (cell) | phi_bulk | phi_B | <T_y> (Pa) | <H> (m) | contact | lub N | "
      "lub S | inertial | split C / N / S (%) | strain (window) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    mub, phib = law(r["iv"])
    mua = law(r["iv"] * r["ratio"])[0]
    tot = sum(r[p][0] for p in PARTS[:3])
    split = " / ".join("%.0f" % (100 * r[p][0] / tot) for p in PARTS[:3]) if r["iv"] > 0 else "100 / 0 / 0"
    print(f"| {r['name']} | {r['iv']:.3g} | {r['ratio']:.3f}: {r['I'] * r['ratio']:.3f}, {r['iv'] * r['ratio']:.4f} | "
          f"{pm(r['mu'])} | {100 * (r['mu'][0] - mub) / mub:+.1f} % | {100 * (r['mu'][0] - mua) / mua:+.1f} % | "
          f"{pm(r['phi'], '%.4f')} | {pm(r['phi_bulk'], '%.4f')} | {phib:.3f} | {r['Ty'][0]:.0f} +- {r['Ty'][1]:.0f} | "
          f"{r['H'][0]:.4f} | {pm(r['contact'])} | {pm(r['lub_normal'])} | {pm(r['lub_shear'])} | "
          f"{r['inertial'][0]:.4f} | {split} | {r['strain']:.1f} ({r['window']:.0f}-{r['strain']:.0f}) |")
print()
print("| Iv | phi_B (nominal / at the Iv run) | plate phi (cell) | plate phi_bulk | LE phi | wall layering: plate bulk - "
      "cell | LE - plate bulk | LE - phi_B (nominal / run) | walls' share of the cell's phi gap (nominal / run) |")
print("|---|---|---|---|---|---|---|---|---|")
by = {}
for r in rows:
    by.setdefault(round(r["iv"], 4), {})["le" if "LE" in r["name"] else "plate"] = r
for iv, g in sorted(by.items()):
    if "le" not in g or "plate" not in g:
        continue
    p, l = g["plate"], g["le"]
    wall = l["phi"][0] - p["phi"][0]
    cols = []
    for phib in (law(iv)[1], law(iv * 0.5 * (p["ratio"] + l["ratio"]))[1]):
        cols.append((phib, l["phi"][0] - phib, 100 * wall / (phib - p["phi"][0])))
    print(f"| {iv:.3g} | {cols[0][0]:.3f} / {cols[1][0]:.3f} | {p['phi'][0]:.4f} | {p['phi_bulk'][0]:.4f} | "
          f"{l['phi'][0]:.4f} | {p['phi_bulk'][0] - p['phi'][0]:+.4f} | {l['phi'][0] - p['phi_bulk'][0]:+.4f} +- "
          f"{np.hypot(l['phi'][1], p['phi_bulk'][1]):.4f} | {cols[0][1]:+.4f} / {cols[1][1]:+.4f} | "
          f"{cols[0][2]:.0f} % / {cols[1][2]:.0f} % |")
