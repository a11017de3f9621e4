#!/usr/bin/python3
"""Table and figure of the ablation runs (`tools/sweep grid ablation --out OUT`): one row per run.

  /usr/bin/python3 bench/sweeps/ablation.py OUT [FIGURE.png]

OUT: the grid's directory (the runs in OUT/runs/ablation/<row>_iv<Iv>/) or the directory of the runs.

mu, phi, phi_bulk with the block errors of summary.json; the stress parts sigma_xy^part / T_y (contact,
normal and shear lubrication, inertial) block-averaged over the same window with the same 10-block
error (ecs/io/summary.cpp's estimator); Boyer, Guazzelli & Pouliquen (2011) mu_B and phi_B (docs/model.md
section 9) and their contact term mu_cB = mu1 + (mu2 - mu1)/(1 + I0/Iv) and hydrodynamic term
mu_hB = Iv + 5/2 phi_m Iv^(1/2). "glued": the part of sigma_xy^contact (/ T_y) that holds the
lubrication forces on the glued spheres, from the /pairs frames in the window (docs/pairs-format.md:
the lubrication force on glued sphere k is the sum of f_lub_* over its sphere rows, with the sign of
i or j; its holding row has branch l to the plate plane), mean +- standard error over frames. The split
in % of mu attributes that part to lubrication (normal and shear separately)."""
import json
import os
import pathlib
import re
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run, block_average, boyer, series_dir  # noqa: E402

ORDER = ["ref", "dt_quarter", "stiff", "rough_half", "rough_double", "cutoff1.5", "rolling1.5", "floor0.1",
         "shift", "maxwell_off", "N4000"]
LABEL = {"ref": "reference", "dt_quarter": "dt / 4", "stiff": "k_n x 4.5", "rough_half": "eps / 2",
         "rough_double": "eps x 2", "cutoff1.5": "cut-off 1.5 a", "rolling1.5": "c_r = 3/2",
         "floor0.1": "gap_floor 0.1", "shift": "shift reg.", "maxwell_off": "no Maxwell film", "N4000": "N = 4000"}


def law(iv):
    """Boyer's mu, its contact and hydrodynamic parts, and phi."""
    return boyer.mu(iv), boyer.mu_contact(iv), boyer.mu_hydro(iv), boyer.phi(iv)


def block(strain, x, start, blocks=10):
    """summary.json's block average of x over strain >= start: (mean, standard error)."""
    return block_average(strain, x, start, blocks)[:2]


def glued(run, start, Ty):
    """Per /pairs frame in the window: sigma_xy held by the glued rows against lubrication, / T_y."""
    dn, ds = [], []
    for g in run.pairs_frames(from_strain=start):
        V = g.volume
        id_i, id_j, body, br = g["id_i"], g["id_j"], g["body"], g["branch"]
        sph = id_j >= 0
        held = (id_j < 0) & (body > 0)
        n = int(max(id_i.max(), id_j.max())) + 1
        out = []
        for col in ("f_lub_normal", "f_lub_shear"):
            fl = g[col]
            on = np.zeros((n, 3))
            np.add.at(on, id_i[sph], fl[sph])
            np.add.at(on, id_j[sph], -fl[sph])
            out.append(float((-on[id_i[held], 0] * br[held, 1]).sum() / V / Ty))
        dn.append(out[0])
        ds.append(out[1])
    if not dn:
        return None
    se = lambda a: np.std(a, ddof=1) / np.sqrt(len(a)) if len(a) > 1 else np.nan
    return np.mean(dn), se(dn), np.mean(ds), se(ds), len(dn)


GAPS = [-1, 0.035, 0.07, 0.15, 0.3, 0.6, 1.0, 10]  # h/a bin edges (a the mean radius of the pair)


def by_gap(path, start, Ty):
    """sigma_xy of normal and shear lubrication (/ T_y) and pairs per sphere, per h/a bin, from the sphere
    rows of the /pairs frames in the window (mean over frames)."""
    acc, cnt, nf = np.zeros((2, len(GAPS) - 1)), np.zeros(len(GAPS) - 1), 0
    for g in Run(path).pairs_frames(from_strain=start):
        sph = g.spheres
        br, gap = g["branch"][sph], g["gap"][sph]
        h_a = gap / ((np.linalg.norm(br, axis=1) - gap) / 2)
        for q, col in enumerate(("f_lub_normal", "f_lub_shear")):
            acc[q] += np.histogram(h_a, GAPS, weights=g[col][sph][:, 0] * br[:, 1] / (g.volume * Ty))[0]
        cnt += np.histogram(h_a, GAPS)[0]
        nf += 1
    return acc / nf, cnt / nf


def load(out):
    rows = []
    for d in sorted(pathlib.Path(out).iterdir()):
        m = re.fullmatch(r"(.+)_iv([0-9.]+)", d.name)
        s = d / "summary.json"
        if not (m and s.exists()):
            continue
        j = json.loads(s.read_text())
        if j.get("status") != "ok" or j.get("mu") is None:
            continue
        r = dict(name=m.group(1), Iv=j["Iv"], j=j, dir_iv=m.group(2))
        run = Run(d)
        o = run.observables()
        a = j["average_from_strain"]
        for p in ("contact", "lub_normal", "lub_shear", "inertial"):
            r[p] = block(o["strain"], o[f"sigma_xy_{p}"] / j["normal_stress"], a)
        r["glued"] = glued(run, a, j["normal_stress"])
        rows.append(r)
    return rows


def pm(x, e, f=".3f"):
    return f"{x:{f}} +- {e:{f}}"


def table(rows):
    print("| Iv | change | mu | mu - mu_ref | (mu - mu_B)/mu_B | phi (cell) | phi_bulk | phi_bulk - phi_B "
          "| contact | lub N | lub S | inertial | glued N + S | split C / N / S (%) | mean / max dt S | dt (s) |")
    print("|---" * 16 + "|")
    for iv in sorted({round(r["Iv"], 9) for r in rows}):
        sub = sorted((r for r in rows if abs(r["Iv"] - iv) < 1e-9),
                     key=lambda r: ORDER.index(r["name"]) if r["name"] in ORDER else 99)
        ref = next((r for r in sub if r["name"] == "ref"), None)
        muB, mucB, muhB, phiB = law(iv)
        for r in sub:
            j = r["j"]
            dmu = "-" if ref is None or r is ref else pm(j["mu"] - ref["j"]["mu"], np.hypot(j["mu_err"], ref["j"]["mu_err"]))
            g = r["glued"]
            c, n, s = r["contact"][0], r["lub_normal"][0], r["lub_shear"][0]
            if g:
                gl = pm(g[0] + g[2], np.hypot(g[1], g[3]))
                c, n, s = c - g[0] - g[2], n + g[0], s + g[2]
            else:
                gl = "-"
            tot = c + n + s
            print(f"| {iv:g} | {LABEL.get(r['name'], r['name'])} | {pm(j['mu'], j['mu_err'])} | {dmu} "
                  f"| {(j['mu'] - muB) / muB * 100:+.1f} % | {pm(j['phi'], j['phi_err'], '.4f')} "
                  f"| {pm(j['phi_bulk'], j['phi_bulk_err'], '.4f')} | {j['phi_bulk'] - phiB:+.3f} "
                  f"| {pm(*r['contact'])} | {pm(*r['lub_normal'])} | {pm(*r['lub_shear'])} | {r['inertial'][0]:.4f} "
                  f"| {gl} | {c / tot * 100:.0f} / {n / tot * 100:.0f} / {s / tot * 100:.0f} "
                  f"| {j['mean_dt_D']:.2f} / {j['max_dt_D']:.2f} | {j['dt']:.3g} |")
        print(f"| {iv:g} | Boyer law | {muB:.3f} (contact {mucB:.3f}, hydro {muhB:.3f}) | | | | {phiB:.3f} | | "
              f"{mucB:.3f} | {muhB:.3f} (N + S) | | | | {mucB / muB * 100:.0f} / {muhB / muB * 100:.0f} (N + S) | | |")


def gap_table(rows, out):
    print("\nsigma_xy of lubrication by gap (/ T_y) and pair rows / N, /pairs frames in the window; bins of h/a "
          "(the first is the contact range at the reference eps/a = 0.035):\n")
    edges = [f"{lo:g}-{hi:g}" if lo >= 0 else f"< {hi:g}" for lo, hi in zip(GAPS[:-1], GAPS[1:])]
    edges[-1] = f"> {GAPS[-2]:g}"
    print("| Iv | run | part | " + " | ".join(edges) + " | sum |")
    print("|---" * (len(edges) + 4) + "|")
    for r in rows:
        if r["name"] not in ("ref", "rough_half"):
            continue
        j = r["j"]
        acc, cnt = by_gap(pathlib.Path(out) / f"{r['name']}_iv{r['dir_iv']}" / "run.h5", j["average_from_strain"],
                          j["normal_stress"])
        lab = LABEL.get(r["name"], r["name"])
        for q, part in enumerate(("lub N", "lub S")):
            print(f"| {r['Iv']:g} | {lab} | {part} | " + " | ".join(f"{x:.4f}" for x in acc[q]) + f" | {acc[q].sum():.4f} |")
        print(f"| {r['Iv']:g} | {lab} | rows / N | " + " | ".join(f"{x / j['particles']:.2f}" for x in cnt)
              + f" | {cnt.sum() / j['particles']:.2f} |")


def figure(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ivs = sorted({round(r["Iv"], 9) for r in rows})
    fig, ax = plt.subplots(2, len(ivs), figsize=(6.5 * len(ivs), 7.5), squeeze=False)
    for k, iv in enumerate(ivs):
        sub = sorted((r for r in rows if abs(r["Iv"] - iv) < 1e-9),
                     key=lambda r: ORDER.index(r["name"]) if r["name"] in ORDER else 99)
        muB, mucB, muhB, phiB = law(iv)
        x = np.arange(len(sub))
        lab = [LABEL.get(r["name"], r["name"]) for r in sub]
        c = np.array([r["contact"][0] for r in sub])
        n = np.array([r["lub_normal"][0] for r in sub])
        s = np.array([r["lub_shear"][0] for r in sub])
        a = ax[0, k]
        a.bar(x, c, color="tab:blue", label="contact")
        a.bar(x, n, bottom=c, color="tab:orange", label="lub normal")
        a.bar(x, s, bottom=c + n, color="tab:green", label="lub shear")
        a.errorbar(x, [r["j"]["mu"] for r in sub], [r["j"]["mu_err"] for r in sub], fmt="k.", capsize=3, label="mu")
        a.axhline(muB, color="k", ls="--", label="Boyer mu_B")
        a.axhline(mucB, color="tab:blue", ls=":", label="Boyer contact term")
        a.axhline(0.9 * muB, color="gray", ls="-.", lw=0.8, label="0.9 mu_B")
        a.set_title(f"Iv = {iv:g}, I = 0.14")
        a.set_ylabel("mu and sigma_xy parts / T_y")
        a.set_xticks(x, lab, rotation=40, ha="right")
        a.legend(fontsize=7, loc="lower right")
        b = ax[1, k]
        b.errorbar(x, [r["j"]["phi_bulk"] for r in sub], [r["j"]["phi_bulk_err"] for r in sub], fmt="o", capsize=3,
                   label="phi_bulk")
        b.errorbar(x, [r["j"]["phi"] for r in sub], [r["j"]["phi_err"] for r in sub], fmt="s", mfc="none", capsize=3,
                   label="phi (cell)")
        b.axhline(phiB, color="k", ls="--", label="Boyer phi_B")
        b.axhspan(phiB - 0.02, phiB + 0.02, color="gray", alpha=0.15, label="phi_B +- 0.02")
        b.set_ylabel("solid fraction")
        b.set_xticks(x, lab, rotation=40, ha="right")
        b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    runs = series_dir(sys.argv[1], "ablation")
    rows = load(runs)
    table(rows)
    gap_table(rows, runs)
    if len(sys.argv) > 2:
        figure(rows, sys.argv[2])
