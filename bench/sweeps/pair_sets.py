#!/usr/bin/python3
"""Compare the lubrication pair sets on one state: triangulation edges (the /pairs export of a run with
lubrication.pairs = "triangulation") against the cut-off set h < c a computed from the same positions.
  bench/sweeps/pair_sets.py RUN.h5 [c ...]
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run  # noqa: E402

path = sys.argv[1]
cuts = [float(c) for c in sys.argv[2:]] or [0.5]
run = Run(path)
g = run.pairs(-1, columns=["id_i", "id_j", "gap"])
step = g.step
ids = np.stack([g["id_i"], g["id_j"]], 1)
gap = g["gap"]
# the particle frame written at the same step, rows sorted by id
fr = run.frame(int(np.where(run.particle_steps() == step)[0][0]), by_id=True)
pos, rad = fr["position"], fr["radius"]
Lx, H, Lz = fr.box
n = len(rad)
a_mean = rad.mean()
tri = {(int(i), int(j)) for i, j in ids}
d = pos[None, :, :] - pos[:, None, :]
d[..., 0] -= Lx * np.round(d[..., 0] / Lx)
d[..., 2] -= Lz * np.round(d[..., 2] / Lz)
h = np.sqrt((d ** 2).sum(-1)) - rad[:, None] - rad[None, :]
am = 0.5 * (rad[:, None] + rad[None, :])
iu = np.triu_indices(n, 1)
print(f"state: step {step}, N = {n}")
print(f"triangulation: {len(tri)} pairs with active lubrication or contact ({2 * len(tri) / n:.2f} per sphere); "
      f"gap/a quartiles {np.percentile(gap / a_mean, [25, 50, 75]).round(3)}, max {gap.max() / a_mean:.2f}")
for c in cuts:
    sel = h[iu] < c * am[iu]
    cut = {(int(i), int(j)) for i, j in zip(iu[0][sel], iu[1][sel])}
    both = tri & cut
    print(f"cut-off h < {c} a: {len(cut)} pairs ({2 * len(cut) / n:.2f} per sphere); in both {len(both)}; "
          f"only triangulation {len(tri - cut)}; only cut-off {len(cut - tri)}")
