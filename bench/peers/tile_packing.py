#!/usr/bin/python3
"""Tile the first frame of a densus run.h5 n x n x n into a minimal H5MD file (position, radius, box
edges, /restart dt) for the YADE peer: the same packing the Google Benchmark tiles.
  bench/peers/tile_packing.py RUN.h5 N_TILES OUT.h5
"""
import sys

import h5py
import numpy as np

src, n, dst = sys.argv[1], int(sys.argv[2]), sys.argv[3]
with h5py.File(src, "r") as f:
    pos = f["particles/grains/position/value"][0]
    rad = f["particles/grains/radius/value"][0]
    L = f["particles/grains/box/edges/value"][0]
    dt = f["restart"].attrs["dt"]
shifts = np.array([(a, b, c) for a in range(n) for b in range(n) for c in range(n)], float) * L
P = np.concatenate([pos + s for s in shifts])
R = np.tile(rad, len(shifts))
with h5py.File(dst, "w") as g:
    g["particles/grains/position/value"] = P[None]
    g["particles/grains/radius/value"] = R[None]
    g["particles/grains/box/edges/value"] = (L * n)[None]
    g.create_group("restart").attrs["dt"] = dt
print(f"{dst}: {len(R)} spheres, box {L * n}")
