#!/usr/bin/python3
"""Bitwise comparison of two run.h5 files: every particle frame and every observable series.

  bench/rate_control/same_bits.py A/run.h5 B/run.h5

Prints one line per dataset that differs (and the number compared); exit 1 if any differs.
"""
import sys

import h5py
import numpy as np


def datasets(f):
    out = {}
    for top in ("particles/grains", "observables"):
        if top not in f:
            continue
        for name, g in f[top].items():
            if isinstance(g, h5py.Group) and "value" in g:
                out[f"{top}/{name}"] = g
    return out


def main(a, b):
    fa, fb = h5py.File(a, "r"), h5py.File(b, "r")
    da, db = datasets(fa), datasets(fb)
    bad = 0
    for k in sorted(set(da) | set(db)):
        if k not in da or k not in db:
            print(f"{k}: only in {'A' if k in da else 'B'}")
            bad += 1
            continue
        for part in ("step", "value"):
            x, y = np.asarray(da[k][part]), np.asarray(db[k][part])
            if x.shape != y.shape or x.tobytes() != y.tobytes():
                print(f"{k}/{part}: differs (shapes {x.shape} {y.shape})")
                bad += 1
    print(f"{len(set(da) & set(db))} series compared, {bad} differ")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
