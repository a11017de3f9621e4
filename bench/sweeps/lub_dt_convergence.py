#!/usr/bin/python3
"""Table of the lubrication time-step convergence runs (`tools/sweep grid lub_dt --out OUT`).

  /usr/bin/python3 bench/sweeps/lub_dt_convergence.py OUT [CONTACT_MS]

OUT: the grid's directory (the runs in OUT/runs/lub_dt/) or the directory of the runs.

Prints one markdown row per run: scheme, Iv, dt factor (dt / contact limit), dt, mean/max dt S, solver
iterations per step, mu and phi_bulk with their block errors, the differences to the reference run of
the same Iv (the smallest-dt implicit run), the wall time per unit strain from summary.json, and the
step cost in units of the contact kernel's time in the same run (load-independent on a shared machine:
both schemes run the same contact kernel on the same packing) with the wall time per unit strain it
implies at CONTACT_MS per contact pass (argument 2, default 0.281 ms: N = 1000 on an unloaded core)."""
import json
import os
import pathlib
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run, series_dir  # noqa: E402

out = pathlib.Path(series_dir(sys.argv[1] if len(sys.argv) > 1 else "out/lub_dt", "lub_dt"))
contact_ms = float(sys.argv[2]) if len(sys.argv) > 2 else 0.281
rows = []
for d in sorted(out.iterdir()):
    s = d / "summary.json"
    if not d.is_dir() or not s.exists():
        continue
    j = json.loads(s.read_text())
    if j.get("status") != "ok" or j.get("mu") is None:
        continue
    o = Run(d).observables(["strain", "lub_iterations", "mean_dt_D", "max_dt_D"])
    sel = o["strain"] >= j["average_from_strain"]
    it = o["lub_iterations"][sel].mean() if "lub_iterations" in o else float("nan")
    mean_dtD = o["mean_dt_D"][sel].mean()
    max_dtD = o["max_dt_D"][sel].max()
    dt_crit = 0.00153573  # the contact limit of this packing (densus check)
    rows.append(dict(name=d.name, scheme="implicit" if d.name.startswith("new") else "explicit", Iv=j["Iv"],
                     dt=j["dt"], f=j["dt"] / dt_crit, it=it, mdtD=mean_dtD, xdtD=max_dtD, mu=j["mu"],
                     mue=j["mu_err"], phi=j["phi_bulk"], phie=j["phi_bulk_err"], phic=j["phi"], phice=j["phi_err"],
                     wall=j["wall_seconds"] / j["strain"], steps=j["steps"] / j["strain"],
                     units=sum(v for k, v in j.items() if k.startswith("time_") and k != "time_triangulation")
                     / j["time_contact"]))
print("| scheme | Iv | dt / dt_contact | dt (s) | mean / max dt S | CG iterations | mu | phi (cell) | phi_bulk "
      "| mu - mu_ref | phi_bulk - ref | steps per unit strain | step / contact pass | s per unit strain: measured (shared) / at CONTACT_MS |")
print("|---" * 14 + "|")
for iv in sorted({r["Iv"] for r in rows}):
    sub = [r for r in rows if abs(r["Iv"] - iv) < 1e-9]
    ref = min((r for r in sub if r["scheme"] == "implicit"), key=lambda r: r["dt"], default=None)
    for r in sorted(sub, key=lambda r: (r["scheme"], -r["dt"])):
        if ref is None:
            dmu = dph = "-"
        elif r is ref:
            dmu = dph = "reference"
        else:
            dmu = f"{(r['mu'] - ref['mu']) / ref['mu'] * 100:+.1f} % +- {np.hypot(r['mue'], ref['mue']) / ref['mu'] * 100:.1f}"
            dph = f"{r['phi'] - ref['phi']:+.4f} +- {np.hypot(r['phie'], ref['phie']):.4f}"
        its = "-" if np.isnan(r["it"]) or r["scheme"] == "explicit" else f"{r['it']:.1f}"
        print(f"| {r['scheme']} | {iv:g} | {r['f']:.3f} | {r['dt']:.3g} | {r['mdtD']:.2f} / {r['xdtD']:.2f} | {its} "
              f"| {r['mu']:.3f} +- {r['mue']:.3f} | {r['phic']:.4f} +- {r['phice']:.4f} | {r['phi']:.4f} +- {r['phie']:.4f} | {dmu} | {dph} | {r['steps']:.0f} | {r['units']:.1f} | {r['wall']:.0f} / {r['steps'] * r['units'] * contact_ms / 1000:.1f} |")
