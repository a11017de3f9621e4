#!/usr/bin/python3
"""Throat-by-throat comparison of densus's conductances with YADE's on the same packing.

    throats.py DENSUS.csv YADE.csv

DENSUS.csv: `densus_permeability --throats` (both pores' slot particle ids, conductance); YADE.csv:
bench/peers/yade_permeability.py's THROATS output (a real cell's 4 body ids, facet index, conductance). A
throat is matched by its facet's three ids and the id of the pore's vertex opposite it (plates: -1 bottom, -2
top in both). Prints how many matched, the quantiles of K_densus / K_YADE and the worst throats.
"""
import sys

import numpy as np


def densus_sides(path):
    d = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    out = {}
    for row in d:
        a, b = [int(v) for v in row[0:4]], [int(v) for v in row[4:8]]
        facet = set(a) & set(b)
        if len(facet) != 3:
            continue  # a pore facing its own image, or an id twice: not matchable by ids
        key = tuple(sorted(facet))
        for pore in (a, b):
            (opp,) = set(pore) - facet
            out[key + (opp,)] = row[11]
    return out


def yade_sides(path):
    d = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    out = {}
    for row in d:
        ids = [int(v) for v in row[0:4]]
        ids = [-1 if i == -2 else (-2 if i == -1 else i) for i in ids]  # YADE's bottom wall is body 0, top 1
        j = int(row[4])
        facet = ids[:j] + ids[j + 1 :]
        out[tuple(sorted(facet)) + (ids[j],)] = row[5]
    return out


def main(dpath, ypath):
    d, y = densus_sides(dpath), yade_sides(ypath)
    keys = [k for k in d if k in y and y[k] > 0]
    ratio = np.array([d[k] / y[k] for k in keys])
    q = np.quantile(ratio, [0.01, 0.1, 0.5, 0.9, 0.99])
    print(f"throat sides: densus {len(d)}, YADE {len(y)}, matched {len(keys)}")
    print("K_densus / K_YADE quantiles 1 10 50 90 99 %: " + " ".join(f"{v:.4f}" for v in q))
    print(f"within 1e-6: {np.mean(np.abs(ratio - 1) < 1e-6):.4f}, within 1 %: {np.mean(np.abs(ratio - 1) < 0.01):.4f}")
    worst = np.argsort(-np.abs(np.log(ratio)))[:8]
    for i in worst:
        print(f"  {keys[i]}: densus {d[keys[i]]:.6g} YADE {y[keys[i]]:.6g} ratio {ratio[i]:.4f}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
