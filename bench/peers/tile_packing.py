#!/usr/bin/python3
"""Tile the first frame of a densus run.h5 n x n x n (or nx x ny x nz, ny along the plates' normal) into a
minimal H5MD file (position, radius, box edges, /restart dt) for the YADE peer: the same packing the Google
Benchmark tiles.
  bench/peers/tile_packing.py RUN.h5 N_TILES OUT.h5        (or NX,NY,NZ)
"""
import sys

import h5py
import numpy as np

src, n, dst = sys.argv[1], sys.argv[2], sys.argv[3]
counts = [int(c) for c in n.split(",")] if "," in n else [int(n)] * 3
with h5py.File(src, "r") as f:
    pos = f["particles/grains/position/value"][0]
    rad = f["particles/grains/radius/value"][0]
    L = f["particles/grains/box/edges/value"][0]
    dt = f["restart"].attrs["dt"]
shifts = np.array([(a, b, c) for a in range(counts[0]) for b in range(counts[1]) for c in range(counts[2])],
                  float) * L
P = np.concatenate([pos + s for s in shifts])
R = np.tile(rad, len(shifts))
with h5py.File(dst, "w") as g:
    g["particles/grains/position/value"] = P[None]
    g["particles/grains/radius/value"] = R[None]
    g["particles/grains/box/edges/value"] = (L * np.array(counts, float))[None]
    g.create_group("restart").attrs["dt"] = dt
print(f"{dst}: {len(R)} spheres, box {L * np.array(counts, float)}")
