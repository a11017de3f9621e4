#!/usr/bin/python3
"""Table of the fast 8-point sweep (`tools/sweep grid fast --out OUT`): each point's stop, window, mu and
phi_bulk against the values of the earlier, independent sweep (fresh packing for every point, strain cap 10,
bench/RESULTS.md "Run time against error, the stopping rule, the 8-point sweep...", 2026-12-13) and, at
Iv = 0.02 and 0.2, against the converged small-dt references of that section (pairs-only mu, mu - mu_visc);
the CPU seconds per run, their total, and the wall two free cores would take (the longer chain's CPU).

  bench/sweeps/fast_sweep.py OUT

OUT: the grid's directory (runs in OUT/runs/fast/iv<Iv>/, its chains in OUT/fast.grid.json), or a directory
of iv<Iv>/ runs with the default chains. The measured wall is OUT/wall.txt if there is one, else the span of
the runs' meta.json (first start to last end).
"""
import datetime
import json
import math
import os
import sys

# Earlier sweep: Iv -> (mu, mu_err, phi_bulk)  (its table, fluid.viscous_stress = true)
EARLIER = {0.005: (0.559, 0.009, 0.5183), 0.01: (0.652, 0.009, 0.5051), 0.02: (0.767, 0.016, 0.4904),
           0.05: (0.981, 0.011, 0.4598), 0.1: (1.242, 0.010, 0.4307), 0.2: (1.595, 0.010, 0.3954),
           0.3: (1.899, 0.012, 0.3778), 0.45: (2.315, 0.020, 0.3595)}
# Converged references (implicit, dt factor 0.05, strain 8, window 2-8): pairs-only mu +- err, phi_bulk
CONVERGED = {0.02: (0.745, 0.011, 0.4898), 0.2: (1.463, 0.007, 0.3977)}
CHAINS = ([0.005, 0.01, 0.02, 0.05], [0.1, 0.2, 0.3, 0.45])


def layout(out):
    """(directory of the iv<Iv> runs, the chains) of OUT."""
    runs = os.path.join(out, "runs", "fast")
    if not os.path.isdir(runs):
        return out, CHAINS
    chains = CHAINS
    try:
        with open(os.path.join(out, "fast.grid.json")) as f:
            chains = [[float(x) for x in c.split(",")] for c in json.load(f)["params"]["chains"].split(";")]
    except (OSError, KeyError, ValueError):
        pass
    return runs, chains


def measured_wall(out, runs, chains):
    """OUT/wall.txt, else the span of the runs from their meta.json."""
    wf = os.path.join(out, "wall.txt")
    if os.path.exists(wf):
        return open(wf).read().strip()
    spans = []
    for iv in (iv for c in chains for iv in c):
        try:
            with open(os.path.join(runs, f"iv{iv:g}", "meta.json")) as f:
                m = json.load(f)
        except (OSError, ValueError):
            continue
        t0 = datetime.datetime.fromisoformat(m["started"]).timestamp()
        spans.append((t0, t0 + m["wall_seconds"]))
    if not spans:
        return "-"
    return f"wall {max(e for _, e in spans) - min(s for s, _ in spans):.0f} s (the runs' meta.json)"


def main():
    out = sys.argv[1]
    runs, chains = layout(out)
    print("| Iv | stop | strain | transient | window | mu +- err | earlier mu +- err | mu / earlier - 1 (sigma) "
          "| pairs-only mu | converged | pairs-only / converged - 1 (sigma) | phi_bulk | earlier phi_bulk | CPU s |")
    print("|" + "---|" * 14)
    cpu_chain = []
    worst = 0.0
    for chain in chains:
        total = 0.0
        for iv in chain:
            with open(os.path.join(runs, f"iv{iv:g}", "summary.json")) as f:
                s = json.load(f)
            if s.get("mu") is None:  # no window (a run cut short): its stop only
                print(f"| {iv:g} | {s.get('stop_reason')} | {s['strain']:.2f} | no averages |" + " |" * 10)
                total += s.get("cpu_seconds") or 0.0
                continue
            mu, err, mv = s["mu"], s["mu_err"], s.get("mu_fluid_viscous") or 0.0
            m0, e0, pb0 = EARLIER.get(iv, (math.nan, math.nan, math.nan))
            d = mu / m0 - 1
            sig = math.hypot(err, e0) / m0
            worst = max(worst, abs(d)) if math.isfinite(d) else worst
            tr = s.get("transient_strain")
            w = s.get("window_strain") or [math.nan, math.nan]
            conv = ""
            if iv in CONVERGED:
                c, ce, _ = CONVERGED[iv]
                dc = (mu - mv) / c - 1
                conv = f"{mu - mv:.3f} | {c:.3f} +- {ce:.3f} | {100 * dc:+.1f} % ({100 * math.hypot(err, ce) / c:.1f})"
            else:
                conv = f"{mu - mv:.3f} | - | -"
            total += s["cpu_seconds"]
            print(f"| {iv} | {s['stop_reason']} | {s['strain']:.2f} | {'-' if tr is None else f'{tr:.2f}'} "
                  f"| {w[0]:.2f}-{w[1]:.2f} | {mu:.3f} +- {err:.3f} | {m0:.3f} +- {e0:.3f} | {100 * d:+.1f} % "
                  f"({100 * sig:.1f}) | {conv} | {s['phi_bulk']:.4f} | {pb0:.4f} | {s['cpu_seconds']:.0f} |")
        cpu_chain.append(total)
    wall = measured_wall(out, runs, chains)
    print(f"\nCPU seconds (shear loops): {sum(cpu_chain):.0f} (chains {' + '.join(f'{c:.0f}' for c in cpu_chain)}); "
          f"on 2 free cores the sweep takes the longer chain, {max(cpu_chain):.0f} s; measured: {wall}; "
          f"largest |mu / earlier - 1|: {100 * worst:.1f} %")


if __name__ == "__main__":
    main()
