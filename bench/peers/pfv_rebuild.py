#!/usr/bin/python3
"""Compares coupled transients run under different network rebuild criteria (bench/peers/pfv_rebuild.sh):
peak T_x/T_y (running mean of 5 observation rows) and its strain, the minimum of the mean pore pressure,
phi at the end, RMS differences of the T_x/T_y and pore-pressure curves against the first run, network
builds per unit strain and CPU per step. Usage: pfv_rebuild.py OUT RUN [RUN ...]"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run  # noqa: E402


def series(path):
    return dict(Run(path).observables(("strain", "T_x", "T_y", "phi", "pore_pressure", "pore_pressure_bottom"),
                                      skip_first=True))


def smooth(x, n=5):
    return np.convolve(x, np.ones(n) / n, mode="same") if len(x) > n else x


out, names = sys.argv[1], sys.argv[2:]
ref = None
print("| criterion | network builds | per unit strain | peak T_x/T_y (strain) | min mean p, Pa (strain) | min p bottom, Pa "
      "| phi at the end | RMS d(T_x/T_y) | RMS d(p), Pa | CPU per step, ms |")
print("|---|---|---|---|---|---|---|---|---|---|")
for name in names:
    s = series(f"{out}/{name}/run.h5")
    summ = json.load(open(f"{out}/{name}/summary.json"))
    user, system = map(float, open(f"{out}/{name}.cpu").read().split())
    mu = smooth(s["T_x"] / s["T_y"])
    g = s["strain"]
    k, q = int(np.argmax(mu[2:-2])) + 2, int(np.argmin(s["pore_pressure"]))
    if ref is None:
        ref = (g, mu, s["pore_pressure"])
    n = min(len(g), len(ref[0]))
    dmu = np.sqrt(np.mean((mu[:n] - ref[1][:n]) ** 2))
    dp = np.sqrt(np.mean((s["pore_pressure"][:n] - ref[2][:n]) ** 2))
    b = summ["flow_builds"]
    print("| %s | %d | %.1f | %.3f (%.2f) | %.0f (%.2f) | %.0f | %.4f | %.4f | %.0f | %.2f |"
          % (name, b, b / g[-1], mu[k], g[k], s["pore_pressure"][q], g[q], np.min(s["pore_pressure_bottom"]),
             s["phi"][-1], dmu, dp, 1e3 * (user + system) / summ["steps"]))
