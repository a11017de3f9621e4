#!/usr/bin/python3
"""Compare the lubrication pair sets on one state: triangulation edges (the /pairs export of a run with
lubrication.pairs = "triangulation") against the cut-off set h < c a computed from the same positions.
  bench/sweeps/pair_sets.py RUN.h5 [c ...]
"""
import sys

import h5py
import numpy as np

path = sys.argv[1]
cuts = [float(c) for c in sys.argv[2:]] or [0.5]
with h5py.File(path, "r") as f:
    frames = sorted(f["pairs"].keys())
    g = f["pairs"][frames[-1]]
    step = g.attrs["step"]
    ids = np.stack([g["id_i"][:], g["id_j"][:]], 1)
    gap = g["gap"][:]
    # the particle frame written at the same step
    ps = f["particles/grains/position/step"][:]
    k = int(np.where(ps == step)[0][0])
    pos = f["particles/grains/position/value"][k]
    rad = f["particles/grains/radius/value"][k]
    pid = f["particles/grains/id/value"][k]
    Lx, H, Lz = f["particles/grains/box/edges/value"][k]
order = np.argsort(pid)
pos, rad = pos[order], rad[order]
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
