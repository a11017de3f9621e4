#!/usr/bin/python3
"""Packings for side-by-side permeability runs of densus and YADE (bench/peers/permeability.sh).

Each packing is a CSV of rows x,y,z,r (SI) between a bottom plate at y = 0 and a top plate at y = H, periodic
in x and z, plus a one-line JSON of its box beside it (FILE.json: Lx, H, Lz, N, phi):

    packings.py random RUN.h5 OUT.csv           the first frame of a densus run.h5 (a confined packing)
    packings.py sc PHI NX NY OUT.csv [JITTER]   simple cubic, NX x NY x NX spheres of radius 0.025
    packings.py fcc PHI NX NY OUT.csv [JITTER]  face-centred cubic, NX x NY x NX conventional cells

JITTER (default 1e-3) displaces every centre by a uniform random vector of up to JITTER radii per component
(seeded): an exact lattice puts the power centres of the cells of one cube together (co-spherical
vertices), which the regular triangulation splits arbitrarily.
"""
import json
import os
import sys

import numpy as np

RADIUS = 0.025


def write(out, pos, rad, box):
    np.savetxt(out, np.column_stack([pos, rad]), delimiter=",", header="x,y,z,r", fmt="%.17g")
    Lx, H, Lz = box
    phi = float(np.sum(4 / 3 * np.pi * rad**3) / (Lx * H * Lz))
    with open(out + ".json", "w") as f:
        json.dump({"Lx": Lx, "H": H, "Lz": Lz, "N": int(len(rad)), "phi": phi}, f)
    print(f"{out}: N = {len(rad)}, box {Lx:.6g} x {H:.6g} x {Lz:.6g}, phi = {phi:.4f}")


def jittered(pos, jitter, seed=7):
    rng = np.random.default_rng(seed)
    return pos + rng.uniform(-jitter * RADIUS, jitter * RADIUS, pos.shape)


def lattice(kind, phi, nx, ny, jitter):
    if kind == "sc":
        s = RADIUS * (4 * np.pi / (3 * phi)) ** (1 / 3)  # spacing
        g = np.arange(nx) + 0.5
        gy = np.arange(ny) + 0.5
        X, Y, Z = np.meshgrid(g, gy, g, indexing="ij")
        pos = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()]) * s
        box = (nx * s, ny * s, nx * s)
    else:
        c = RADIUS * (16 * np.pi / (3 * phi)) ** (1 / 3)  # conventional cell side, 4 spheres per cell
        basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) + 0.25
        cells = np.array([[i, j, k] for i in range(nx) for j in range(ny) for k in range(nx)], dtype=float)
        pos = (cells[:, None, :] + basis[None, :, :]).reshape(-1, 3) * c
        # Layers c/2 apart; the plates stand c/4 from the outer layers, or 1.05 radii where that would cut them.
        y0 = max(0.25 * c, 1.05 * RADIUS)
        pos[:, 1] += y0 - pos[:, 1].min()
        box = (nx * c, pos[:, 1].max() + y0, nx * c)
    rad = np.full(len(pos), RADIUS)
    return jittered(pos, jitter), rad, box


def main(argv):
    kind = argv[1]
    if kind == "random":
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
        from densus_analysis import Run

        fr = Run(argv[2]).frame(0)
        write(argv[3], fr["position"], fr["radius"], tuple(float(x) for x in fr.box))
    elif kind in ("sc", "fcc"):
        phi, nx, ny, out = float(argv[2]), int(argv[3]), int(argv[4]), argv[5]
        jitter = float(argv[6]) if len(argv) > 6 else 1e-3
        pos, rad, box = lattice(kind, phi, nx, ny, jitter)
        write(out, pos, rad, box)
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
