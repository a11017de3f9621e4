#!/usr/bin/python3
"""The rate-control comparison: one row per run (summary.json), then the seeds of each point pooled.

  bench/rate_control/table.py RUNS_DIR

RUNS_DIR holds one run directory per point and seed, <mode>_iv<Iv>[_s<seed>] (the rate_control grid's
OUT/runs/rate_control and OUT/runs/rate_long, tools/reproduce/grids.py). Pooled: mean over the seeds of a point (mode, nominal Iv); its error is the larger of the seed-to-seed standard
error (std / sqrt(n)) and the runs' mean block-average error / sqrt(n) (both printed). Then, per Iv, the
two modes' difference in units of the combined error.
"""
import glob
import json
import math
import os
import statistics
import sys


def load(out_dir):
    rows = []
    for f in sorted(glob.glob(os.path.join(out_dir, "*", "summary.json"))):
        s = json.load(open(f))
        if s.get("status") == "ok":
            rows.append(s | {"dir": os.path.basename(os.path.dirname(f))})
    return rows


def pooled(rows):
    """(mode, Iv nominal) -> dict of means and errors over the seeds."""
    groups = {}
    for s in rows:
        groups.setdefault((s["rate_control"], s["Iv"]), []).append(s)
    out = {}
    for key, g in groups.items():
        n = len(g)
        p = {"n": n}
        for k in ("Iv_run", "I_run", "mu", "phi_bulk"):
            v = [s[k] for s in g]
            p[k] = statistics.fmean(v)
            p[k + "_seed_err"] = statistics.stdev(v) / math.sqrt(n) if n > 1 else float("nan")
        for k in ("mu", "phi_bulk"):
            p[k + "_block_err"] = statistics.fmean(s[k + "_err"] for s in g) / math.sqrt(n)
            # the larger of the two: a scatter of two or three seeds can be small by chance
            p[k + "_err"] = max(p[k + "_seed_err"], p[k + "_block_err"]) if n > 1 else g[0][k + "_err"]
        out[key] = p
    return out


def main(out_dir):
    rows = load(out_dir)
    rows.sort(key=lambda s: (s["rate_control"], s["Iv_run"], s["dir"]))
    print("| mode | Iv nominal | I nominal | seed | Iv_run | I_run | mu | phi_bulk | strain | window | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for s in rows:
        w = s.get("window_strain") or [s["average_from_strain"], s["strain"]]
        seed = s["dir"].rsplit("_s", 1)[1] if "_s" in s["dir"] else "1"
        print(f"| {s['rate_control']} | {s['Iv']:.4g} | {s['I']:.4g} | {seed} | {s['Iv_run']:.4f} | {s['I_run']:.4f} "
              f"| {s['mu']:.3f} +- {s['mu_err']:.3f} | {s['phi_bulk']:.4f} +- {s['phi_bulk_err']:.4f} "
              f"| {s['strain']:.2f} | {w[0]:.2f}-{w[1]:.2f} | {s['wall_seconds']:.0f} |")
    p = pooled(rows)
    print("\nPooled over seeds (error: the larger of the seed-to-seed standard error and the runs' block error / "
          "sqrt(n); in brackets: seed, block):\n")
    print("| mode | Iv nominal | n | Iv_run | I_run | mu | phi_bulk |")
    print("|---|---|---|---|---|---|---|")
    for (mode, iv), q in sorted(p.items(), key=lambda kv: (kv[0][0], kv[1]["Iv_run"])):
        print(f"| {mode} | {iv:.4g} | {q['n']} | {q['Iv_run']:.4f} | {q['I_run']:.4f} "
              f"| {q['mu']:.3f} +- {q['mu_err']:.3f} ({q['mu_seed_err']:.3f}, {q['mu_block_err']:.3f}) "
              f"| {q['phi_bulk']:.4f} +- {q['phi_bulk_err']:.4f} ({q['phi_bulk_seed_err']:.4f}, "
              f"{q['phi_bulk_block_err']:.4f}) |")
    print("\nRate minus velocity at the same rate run (pooled points with n > 1), in combined errors:\n")
    rate = {k: v for k, v in p.items() if k[0] == "rate"}
    vel = {k: v for k, v in p.items() if k[0] == "velocity" and v["n"] > 1}
    for (_, iv), r in sorted(rate.items(), key=lambda kv: kv[0][1]):
        if r["n"] < 2 or not vel:
            continue
        v = min(vel.values(), key=lambda q: abs(math.log(q["Iv_run"] / r["Iv_run"])))
        line = [f"Iv {iv:g}: Iv_run {r['Iv_run']:.4f} / {v['Iv_run']:.4f}"]
        for k, fmt in (("mu", ".3f"), ("phi_bulk", ".4f")):
            d = r[k] - v[k]
            e = math.hypot(r[k + "_err"], v[k + "_err"])
            line.append(f"{k} {d:+{fmt}} +- {e:{fmt}} ({d / e:+.1f} sigma)")
        print("- " + ", ".join(line))


if __name__ == "__main__":
    main(sys.argv[1])
