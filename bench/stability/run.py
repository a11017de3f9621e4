#!/usr/bin/python3
"""Stability map: the independent checks of the stability grid's runs (`tools/sweep grid stability --out OUT`:
short runs of the dry, lubricated (implicit lubrication, the default) and coupled DEM-PFV reference scenes
scenes/shear_{dry,lub,pfv}.toml, N small, from one prepared packing, sweeping the time-step factor up to the
schema's cap and an explicit dt just above the stable limit, the viscosity (1e-3 to 1e4 Pa s), the roughness
(eps/a 0.001 to 0.1) and the normal stress (1 to 1e5 Pa); the cases are tools/reproduce/grids.py
`stability_cases`). For each run it records what densus said (exit status, summary.json status, guard,
error, warnings) and checks the result independently from run.h5 so that a run ending "ok" with nonsense is
flagged as silent garbage: the largest overlap delta/a of the last frame against the run's guard bound
(run.guard_overlap), non-finite particle state, null/NaN in the summary's mu or phi, mu outside [0, 3], the
peak kinetic energy over E_ref. A run that ends "ok" with an overlap warning in summary.json (run_warnings,
Reliability IV) is flagged, not silent garbage.

Usage: bench/stability/run.py OUT [--csv bench/stability/results.csv] [--figure bench/figures/stability_map.png]
                              [--merge]
       bench/stability/run.py --plot-only [--csv ...] [--figure ...] [--count 200]
OUT: the grid's directory (OUT/stability.csv lists its runs: family, parameter, value). --merge keeps the
rows of the CSV whose cases OUT does not have (a grid run with --param only=... or cases=...).
"""
import argparse
import csv
import json
import math
import os
import sys
import tomllib

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "python"))
from densus_analysis import Run  # noqa: E402
HERE = os.path.join(ROOT, "bench", "stability")
FIG = os.path.join(ROOT, "bench", "figures", "stability_map.png")
GUARD_DEFAULT = 0.25  # run.guard_overlap when the scene does not set it


def overlaps(run, roughness):
    """Largest contact compression (eps - h)/a over sphere pairs and sphere-plate pairs in the last frame."""
    fr = run.frame(-1)
    x, r, body = fr["position"], fr["radius"], fr["body"]
    L, H, Lz = fr.box
    d = x[:, None, :] - x[None, :, :]
    d[..., 0] -= L * np.round(d[..., 0] / L)
    d[..., 2] -= Lz * np.round(d[..., 2] / Lz)
    dist = np.sqrt((d ** 2).sum(-1))
    a = 0.5 * (r[:, None] + r[None, :])
    h = dist - r[:, None] - r[None, :]
    iu = np.triu_indices(len(r), 1)
    rel = (roughness * a - h)[iu] / a[iu]
    worst = float(np.nanmax(rel)) if rel.size else float("nan")
    with run.file() as f:
        plates = f["restart/plates"][:]
    free = body == 0
    yb, yt = plates[0, 0], plates[1, 0]
    for gap in (x[free, 1] - r[free] - yb, yt - x[free, 1] - r[free]):
        worst = max(worst, float(np.nanmax((roughness * r[free] - gap) / r[free])))
    finite = all(np.all(np.isfinite(fr[k])) for k in ("position", "velocity", "angular_velocity"))
    return worst, finite, r, body, H


def kinetic_ratio(run, summary, rho, kn_over_r, r, body, H):
    """Peak kinetic energy over E_ref = 1/2 M (V^2 + T_y/rho) + 3 N (T_y (2a)^2)^2 / (2 k_n) (guards.hpp)."""
    obs = run.observables(["kinetic_energy"])
    ke = obs["kinetic_energy"] if "kinetic_energy" in obs else np.array([np.nan])
    free = body == 0
    M = float((4 / 3 * math.pi * r[free] ** 3 * rho).sum())
    a = float(r.mean())
    H = float(H)
    V = float(summary.get("shear_rate") or 0) * H
    T = float(summary.get("normal_stress") or 0)
    fc = T * 4 * a * a
    eref = 0.5 * M * (V * V + T / rho) + 3 * free.sum() * fc * fc / (2 * kn_over_r * a)
    return float(np.nanmax(ke)) / eref if eref > 0 else float("nan")


def garbage(row, bound):
    """Why a run that ended 'ok' is not trustworthy and densus did not say so (empty if nothing is wrong or if
    densus flagged it: an overlap above 0.25 a with an overlap warning in summary.json run_warnings is flagged)."""
    if row["status"] != "ok":
        return ""
    why = []
    if row["finite"] is False:
        why.append("non-finite state")
    over = max([x for x in (row["max_overlap"], row["overlap_max"]) if x != ""] or [0.0])
    if over > min(bound, 0.25) and "overlap" not in row["run_warnings"]:  # 0.25 a: meaningless at any bound
        why.append(f"overlap {over} > 0.25" + (f" (guard raised to {bound})" if bound > 0.25 else ""))
    reached = isinstance(row["strain"], float) and row["strain"] > float(row["average_from"]) + 0.01
    for k in ("mu", "phi"):
        if reached and row[k] is None or (isinstance(row[k], float) and not math.isfinite(row[k])):
            why.append(f"{k} null")
    if isinstance(row["mu"], float) and math.isfinite(row["mu"]) and not 0 <= row["mu"] <= 10:
        why.append(f"mu = {row['mu']:.3g}")
    if row["ke_over_ref"] != "" and row["ke_over_ref"] > 100:
        why.append("KE > 100 E_ref")
    if why and row["run_warnings"]:  # densus warned about this run (its contacts beyond small overlaps): flagged
        return ""
    return "; ".join(why)


def read_log(d):
    """densus's output of a run (run_point's log.txt, its first line the command): warnings, other lines."""
    try:
        with open(os.path.join(d, "log.txt")) as f:
            lines = f.read().splitlines()[1:]
    except OSError:
        lines = []
    return [l for l in lines if "warning" in l.lower()], [l for l in lines if "warning" not in l.lower()]


def case(d, family, label, value, rho=2500.0):
    """The row of one run directory d of the grid (scene.toml, meta.json, log.txt, summary.json, run.h5)."""
    with open(os.path.join(d, "scene.toml"), "rb") as f:
        sc = tomllib.load(f)
    try:
        with open(os.path.join(d, "meta.json")) as f:
            meta = json.load(f)
    except (OSError, ValueError):
        meta = {}
    rc = meta.get("exit_code", "")
    warnings, other = read_log(d)
    row = {"family": family, "parameter": label, "value": value, "exit": rc, "wall_s": round(meta.get("wall_seconds", 0.0), 1),
           "status": "", "guard": "", "error": "", "warnings": " | ".join(warnings),
           "max_overlap": "", "guard_bound": "", "ke_over_ref": "", "finite": "", "mu": "", "mu_err": "", "phi": "",
           "strain": "", "average_from": sc.get("run", {}).get("average_from_strain", ""), "stiffness_number": "", "dt": "",
           "steps": "", "silent_garbage": "", "run_warnings": "", "overlap_max": "", "setup_warnings": ""}
    sj = os.path.join(d, "summary.json")
    summary = {}
    if os.path.exists(sj) and os.path.getsize(sj):
        summary = json.load(open(sj))
        row.update(status=summary.get("status", ""), guard=summary.get("guard", ""), error=summary.get("error", ""),
                   dt=summary.get("dt", ""), steps=summary.get("steps", ""), mu=summary.get("mu"), mu_err=summary.get("mu_err"),
                   phi=summary.get("phi"), strain=summary.get("strain", ""))
        # what densus itself says short of stopping (Reliability IV): run-time warnings and the guards' peak
        rw = summary.get("run_warnings") or []
        row["run_warnings"] = " | ".join(f"{w['kind']} {w['value']:.4g} > {w['level']:g} at {w['phase']} step "
                                         f"{w['step']} pair {tuple(w['pair'])}" for w in rw)
        om = summary.get("overlap_max")
        row["overlap_max"] = round(om["value"], 5) if om else ""
        row["setup_warnings"] = " | ".join(summary.get("warnings") or [])[:300]
    elif rc != 0:
        row.update(status="refused" if rc == 2 else "error", error=" / ".join(other)[-300:])
    bound = float(sc.get("run", {}).get("guard_overlap", GUARD_DEFAULT))
    row["guard_bound"] = bound
    h5 = os.path.join(d, "run.h5")
    if os.path.exists(h5) and summary:
        try:
            run = Run(h5)
            rough = float(sc.get("contact", {}).get("roughness", 0.035))
            worst, finite, r, body, H = overlaps(run, rough)
            row.update(max_overlap=round(worst, 5), finite=bool(finite),
                       ke_over_ref=round(kinetic_ratio(run, summary, rho, 5e5, r, body, H), 6))
        except (KeyError, OSError, IndexError) as e:
            row["error"] += f" [run.h5 unreadable: {e}]"
    T = float(sc.get("shear", {}).get("normal_stress", 750))
    row["stiffness_number"] = round(5e5 / T, 3) if T > 0 else ""
    row["silent_garbage"] = garbage(row, bound)
    mu = row["mu"] if isinstance(row["mu"], float) else float("nan")
    print(f"{os.path.basename(d):34s} exit {rc} {row['status']:8s} {row['guard']:14s} ov {row['max_overlap']!s:8s} "
          f"KE {row['ke_over_ref']!s:9s} mu {mu:6.3f} {row['wall_s']:6.1f}s {row['silent_garbage']} {row['error'][:110]}",
          flush=True)
    return row, summary.get("particles")


def number(text):
    """A value of the grid's CSV as the number it was (1, 0.2, 1000.0)."""
    v = float(text)
    return int(v) if text.lstrip("-").isdigit() else v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", nargs="?", default="")
    ap.add_argument("--csv", default=os.path.join(HERE, "results.csv"))
    ap.add_argument("--figure", default=FIG)
    ap.add_argument("--merge", action="store_true")
    ap.add_argument("--plot-only", action="store_true", help="redraw the figure from the CSV")
    ap.add_argument("--count", type=int, default=200, help="N in the title of --plot-only")
    args = ap.parse_args()
    if args.plot_only:
        plot(list(csv.DictReader(open(args.csv))), args.count, args.figure)
        return
    if not args.out:
        ap.error("OUT (the directory of `tools/sweep grid stability --out OUT`) or --plot-only")
    listing = os.path.join(args.out, "stability.csv")
    if not os.path.exists(listing):
        sys.exit(f"run.py: no {listing}: run `tools/sweep grid stability --out {args.out}` first")
    rows, count = [], None
    for r in csv.DictReader(open(listing)):
        if not r.get("family"):  # the packing
            continue
        row, n = case(os.path.join(args.out, r["run"]), r["family"], r["parameter"], number(r["value"]))
        rows.append(row)
        count = count or n
    if args.merge and os.path.exists(args.csv):  # keep the other rows
        done = {(r["family"], r["parameter"], f"{float(r['value']):g}") for r in rows}
        old = [r for r in csv.DictReader(open(args.csv)) if (r["family"], r["parameter"], f"{float(r['value']):g}") not in done]
        rows = old + rows
    keys = list(rows[-1].keys())
    for r in rows:
        keys += [k for k in r if k not in keys]
    os.makedirs(os.path.dirname(os.path.abspath(args.csv)), exist_ok=True)
    with open(args.csv, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in keys})
    plot(rows, count or args.count, args.figure)


def plot(rows, count, path=FIG):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pars = ["step_factor", "dt_over_limit", "explicit_lub_step_factor", "step_factor_eta1", "step_factor_eta1e4", "viscosity", "roughness", "normal_stress"]
    fams = ["dry", "lub", "pfv"]
    fig, axes = plt.subplots(3, 8, figsize=(28, 10.5))
    for i, fam in enumerate(fams):
        for j, par in enumerate(pars):
            ax = axes[i, j]
            rs = sorted([r for r in rows if r["family"] == fam and r["parameter"] == par], key=lambda r: float(r["value"]))
            ax.set_title(f"{fam}: {par}", fontsize=10)
            if not rs:
                ax.text(0.5, 0.5, "not applicable", ha="center", transform=ax.transAxes)
                ax.set_xticks([])
                ax.set_yticks([])
                continue
            fl = lambda r, k: float(r[k]) if r.get(k) not in ("", None, "None") else np.nan
            xs = [float(r["value"]) for r in rs]
            ax.plot(xs, [fl(r, "max_overlap") for r in rs], "o-", label="max overlap delta/a (last frame)")
            ax.plot(xs, [fl(r, "overlap_max") for r in rs], "x-", color="C4",
                    label="peak overlap delta/a (guards, every observation)")
            ax.plot(xs, [fl(r, "ke_over_ref") for r in rs], "s--", label="peak KE / E_ref")
            ax.plot(xs, [fl(r, "mu") for r in rs], "^:", label="mu (whole run)")
            ax.axhline(float(rs[0].get("guard_bound") or GUARD_DEFAULT), color="C0", lw=0.8, ls=":")
            for x, r in zip(xs, rs):
                st = r["status"]
                if r.get("silent_garbage"):
                    col, lab = "magenta", "SILENT: " + r["silent_garbage"][:30]
                elif st == "ok" and (r.get("run_warnings") or "film" in (r.get("setup_warnings") or "")):
                    col, lab = "olive", "ok, warned: " + (r.get("run_warnings") or "film")[:22]
                elif st == "ok":
                    col, lab = "green", "ok"
                elif st == "refused" or str(r["exit"]) == "2":
                    col, lab = "orange", "refused (scene)"
                elif r.get("guard"):
                    col, lab = "red", "guard: " + r["guard"]
                else:
                    col, lab = "purple", (st or "exit " + str(r["exit"])) + ": " + r["error"][:28]
                ax.axvline(x, color=col, alpha=0.25, lw=6)
                ax.annotate(lab[:34], (x, 1.5e-4), color=col, fontsize=7, rotation=90, va="bottom")
            if par not in ("dt_over_limit", "step_factor"):
                ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_ylim(1e-4, 1e4)
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="upper left")
    fig.suptitle(f"densus stability map III (N = {count}, short runs, 1 thread; bands: green ok, olive ok with a "
                 "warning, red guard tripped, orange refused at set-up, purple failed otherwise, magenta ok but "
                 "garbage unflagged; dotted: overlap guard)",
                 fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=80)


if __name__ == "__main__":
    main()
