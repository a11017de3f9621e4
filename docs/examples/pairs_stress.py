#!/usr/bin/python3
"""Sum the stress of every part from /pairs of a densus run.h5 and compare it with the observables of
the same step (with the analysis package tools/python/densus_analysis; docs/pairs-format.md describes the layout).

  docs/examples/pairs_stress.py RUN.h5 [FRAME]        (FRAME: index into /pairs, default the last)

sigma_ab^part = (1/V) sum_rows f_a l_b over every row, sphere-sphere and sphere-plate (id_j = -1 bottom,
-2 top), with f the force of that part on sphere i (id_i), l = branch and V = L_x H L_z from the frame's
box_edges (the volume the observables of that step divide by). Each ratio should be 1 to round-off.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run, stress  # noqa: E402

PARTS = {"contact": ("xy", "yy", "xx", "zz"), "lub_normal": ("xy", "yy"), "lub_shear": ("xy", "yy")}


def main(path, frame=-1):
    worst = 0.0
    run = Run(path)
    g = run.pairs(frame)
    branch, id_j = g["branch"], g["id_j"]
    plate = ~g.spheres
    print(f"{path}: /pairs/{g.name}, step {g.step}, strain {g.strain:.4f}, {len(branch)} rows "
          f"({int(plate.sum())} with a plate), {int(g['contact'].sum())} in contact, V = {g.volume:.6g} m^3")
    compared = stress.against_observables(run, g)  # {name: (rows, observable)}, at an observation step
    on_plates = stress.stress_parts(g, rows=plate)
    for part, comps in PARTS.items():
        for c in comps:
            name = stress.observable_name(part, c)
            if name not in compared:
                continue  # not observed at this step (pick a frame whose step is an observe step)
            s, ref = compared[name]
            a, b = stress.AXIS[c[0]], stress.AXIS[c[1]]
            ratio = s / ref if ref else float("nan")
            if ref:
                worst = max(worst, abs(ratio - 1))
            print(f"  sigma_{c} {part:10s} rows {s:+.9e} Pa (plate rows {on_plates[part][a, b]:+.3e}),"
                  f" observable {ref:+.9e} Pa, ratio {ratio:.12f}")
    # A glued sphere's plate row holds the sphere against everything on it: its lubrication columns
    # hold the lubrication load of its sphere rows (so that share counts as lubrication, as in the
    # observables), f_contact the rest. Check it from the sphere rows themselves:
    body, id_i = g["body"], g["id_i"]
    held = plate & (body > 0)
    for part in ("lub_normal", "lub_shear"):
        fl = g[f"f_{part}"]
        on = {}
        for k in np.nonzero(~plate)[0]:
            on[id_i[k]] = on.get(id_i[k], 0) + fl[k]
            on[id_j[k]] = on.get(id_j[k], 0) - fl[k]
        if held.any():
            expect = np.array([-on.get(id_i[k], np.zeros(3)) for k in np.nonzero(held)[0]])
            off = float(np.abs(fl[held] - expect).max()) / max(float(np.abs(fl).max()), 1e-300)
            holding = stress.stress_parts(g, rows=held)[part][0, 1]
            print(f"  sigma_xy {part}: glued spheres' holding rows {holding:+.6e} Pa"
                  f" (their load from the sphere rows to {off:.1e})")
    if held.any():
        holding = stress.stress_parts(g, rows=held)["contact"][0, 1]
        print(f"  sigma_xy contact: glued spheres' holding rows {holding:+.6e} Pa")
    print(f"largest |rows/observable - 1| = {worst:.2e}")
    return worst


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else -1)
