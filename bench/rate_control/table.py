#!/usr/bin/python3
"""The table of the rate-control comparison: one row per run directory's summary.json.

  bench/rate_control/table.py OUT_DIR
"""
import glob
import json
import os
import sys

rows = []
for f in sorted(glob.glob(os.path.join(sys.argv[1], "*", "summary.json"))):
    s = json.load(open(f))
    rows.append(s | {"dir": os.path.basename(os.path.dirname(f))})
rows.sort(key=lambda s: (s["rate_control"], s["Iv_run"]))
print("| mode | Iv nominal | I nominal | Iv_run | I_run | mu | phi_bulk | strain | window | stop | wall s |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for s in rows:
    w = s.get("window_strain") or [s["average_from_strain"], s["strain"]]
    print(f"| {s['rate_control']} | {s['Iv']:.4g} | {s['I']:.4g} | {s['Iv_run']:.4f} | {s['I_run']:.4f} "
          f"| {s['mu']:.3f} +- {s['mu_err']:.3f} | {s['phi_bulk']:.4f} +- {s['phi_bulk_err']:.4f} "
          f"| {s['strain']:.2f} | {w[0]:.2f}-{w[1]:.2f} | {s.get('stop_reason', '')} | {s['wall_seconds']:.0f} |")
