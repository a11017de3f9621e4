#!/usr/bin/python3
"""Steady-state rheology of a set of runs against the law of Boyer, Guazzelli & Pouliquen (2011).

  tools/reproduce/rheology.py table CSV [CSV ...]
      Markdown tables: Iv, mu +- err, mu_B, deviation, phi +- err, phi_B, deviation, phi_bulk, the stress
      parts over T_y, and the Iv where lubrication (normal + shear) overtakes contacts.
  tools/reproduce/rheology.py plot CSV [CSV ...] --out FIG.png [--labels A,B,...] [--x Iv_run]
      mu and phi_bulk against Iv_run (the Iv the run went at; --x Iv for the nominal one) for each CSV, with the
      law at the same Iv; runs whose summary.json says steady = false are crossed out; the points also go to
      FIG.json.

A CSV has one row per run (the flat keys of its summary.json, plus label and exit_code), as written by
`collect` (tools/reproduce and tools/sweep). Debian's /usr/bin/python3 (numpy, matplotlib).
"""
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from densus_analysis import boyer  # noqa: E402  (the law of Boyer, Guazzelli & Pouliquen 2011)

PARTS = [("mu_contact", "contact"), ("mu_lub_normal", "lubrication, normal"), ("mu_lub_shear", "lubrication, shear"),
         ("mu_inertial", "inertial"), ("mu_fluid_viscous", r"fluid's own $\eta\dot\gamma$")]


boyer_mu, boyer_phi = boyer.mu, boyer.phi  # the names plot_mu_phi uses


def num(row, key):
    try:
        return float(row[key])
    except (KeyError, ValueError, TypeError):
        return float("nan")


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def collect(run_dirs, path, labels=None, extra=None):
    """One CSV row per run directory: its summary.json (empty if the run failed) plus label and extras
    (extra: {run_dir: {column: value}}, placed right after run, label and exit_code)."""
    rows = []
    for k, d in enumerate(run_dirs):
        row = {}
        try:
            with open(os.path.join(d, "summary.json")) as f:
                row = json.load(f)
        except (OSError, ValueError):
            pass
        row["run"] = d
        row["label"] = (labels or {}).get(d, "")
        row["exit_code"] = 0 if row.get("status") == "ok" else 1
        row.update((extra or {}).get(d, {}))
        rows.append(row)
    keys = ["run", "label", "exit_code"]  # then the extras (a sweep's swept keys), then summary.json's keys
    for d in run_dirs:
        keys += [k for k in (extra or {}).get(d, {}) if k not in keys]
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in keys})
    return rows


def ok_rows(path):
    rows = [r for r in read_csv(path) if str(r.get("exit_code")) == "0"]
    return sorted(rows, key=lambda r: num(r, "Iv"))


def table(path, label=None):
    """The Markdown table of one CSV."""
    rows = ok_rows(path)
    label = label or (rows[-1]["label"] if rows else path)
    out = [f"\n{label} ({path})\n",
           "| Iv | I | mu | mu_B | (mu-mu_B)/mu_B | phi | phi_B | phi-phi_B | phi_bulk | contact | lub N | lub S |"
           " inertial | fluid | sigma_xy/T_x | max/mean dt D |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    prev, crossing = None, None
    for r in rows:
        iv = num(r, "Iv")
        mu, phi = num(r, "mu"), num(r, "phi")
        mub, phib = boyer.mu(iv), boyer.phi(iv)
        c, ln, ls = num(r, "mu_contact"), num(r, "mu_lub_normal"), num(r, "mu_lub_shear")
        lub = (0 if math.isnan(ln) else ln) + (0 if math.isnan(ls) else ls)
        out.append(f"| {iv:.3g} | {num(r, 'I'):.3g} | {mu:.3f} +- {num(r, 'mu_err'):.3f} | {mub:.3f} | "
                   f"{100 * (mu - mub) / mub:+.1f} % | {phi:.3f} +- {num(r, 'phi_err'):.3f} | {phib:.3f} | "
                   f"{phi - phib:+.3f} | {num(r, 'phi_bulk'):.3f} | {c:.3f} | {ln:.3f} | {ls:.3f} | "
                   f"{num(r, 'mu_inertial'):.4f} | {num(r, 'mu_fluid_viscous'):.3f} | {num(r, 'sigma_xy_over_Tx'):.3f} | "
                   f"{num(r, 'max_dt_D'):.2f}/{num(r, 'mean_dt_D'):.2f} |")
        d = lub - c
        if prev is not None and prev[1] < 0 <= d and crossing is None:
            crossing = prev[0] + (iv - prev[0]) * (-prev[1]) / (d - prev[1])
        prev = (iv, d)
    if crossing:
        out.append(f"\nlubrication (normal + shear) overtakes contacts at Iv = {crossing:.3f} (linear interpolation)")
    elif rows:
        out.append("\nlubrication does not overtake contacts in this range")
    return "\n".join(out) + "\n"


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, out, dpi=120):
    fig.tight_layout()
    fig.savefig(out, dpi=dpi)
    _pyplot().close(fig)


def steady_flag(row):
    """summary.json's `steady` in a CSV row: True, False, or None (not recorded, or no window)."""
    v = str(row.get("steady", "")).strip().lower()
    return True if v == "true" else False if v == "false" else None


def series_label(path, rows):
    """The legend of one CSV: its label column, else what its sweep varied (DIR/sweep.json beside it), else
    the name of its directory."""
    if rows and rows[0].get("label"):
        return rows[0]["label"]
    try:
        with open(os.path.join(os.path.dirname(os.path.abspath(path)), "sweep.json")) as f:
            spec = json.load(f)
        scene = os.path.splitext(os.path.basename(spec.get("scene", "")))[0]
        keys = ", ".join(spec.get("grid", {}))
        return f"{scene}: {keys}" if keys else scene
    except (OSError, ValueError, AttributeError):
        return os.path.basename(os.path.dirname(os.path.abspath(path))) or os.path.basename(path)


def plot_points(csvs, labels=(), x="Iv_run"):
    """The points plot_mu_phi draws, per CSV: label, and per run x, Iv, mu, mu_err, phi_bulk, phi_bulk_err,
    steady. Raises ValueError naming the CSV and the column when one it needs is missing."""
    series = []
    for k, path in enumerate(csvs):
        all_rows = read_csv(path)
        if all_rows:
            for key in (x, "mu", "mu_err", "phi_bulk", "phi_bulk_err"):
                if key not in all_rows[0]:
                    hint = " (a CSV of an older densus: give --x Iv for the nominal Iv)" if key == "Iv_run" else ""
                    raise ValueError(f"{path}: no column '{key}'{hint}")
        rows = sorted(ok_rows(path), key=lambda r: num(r, x))
        label = labels[k] if k < len(labels) and labels[k] else series_label(path, rows)
        pts = [{"run": r.get("run", ""), "x": num(r, x), "Iv": num(r, "Iv"), "mu": num(r, "mu"),
                "mu_err": num(r, "mu_err"), "phi_bulk": num(r, "phi_bulk"), "phi_bulk_err": num(r, "phi_bulk_err"),
                "steady": steady_flag(r)} for r in rows]
        series.append({"csv": path, "label": label, "points": pts})
    return series


def plot_mu_phi(csvs, out, labels=(), x="Iv_run"):
    """mu and phi_bulk (error bars mu_err, phi_bulk_err) against x for each CSV, with Boyer's law at the same x.
    x defaults to Iv_run, the viscous number the plates' speed gave over the window (the nominal Iv overstates
    it as the packing dilates). Points whose summary.json says steady = false are drawn open and crossed out.
    Also writes the plotted points to OUT with the extension .json; returns them (plot_points)."""
    import numpy as np
    plt = _pyplot()
    series = plot_points(csvs, labels, x)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    xmax = 0.0
    flagged = set()  # the axes whose legend already has the "not steady" entry
    for sr in series:
        pts = sr["points"]
        xs = np.array([p["x"] for p in pts], dtype=float)
        bad = np.array([p["steady"] is False for p in pts], dtype=bool)
        for ax, key in ((a1, "mu"), (a2, "phi_bulk")):
            ys = np.array([p[key] for p in pts], dtype=float)
            yerr = np.nan_to_num(np.array([p[key + "_err"] for p in pts], dtype=float), nan=0.0)
            bars = ax.errorbar(xs, ys, yerr=yerr, fmt="o-", ms=4, capsize=2, label=sr["label"])
            if bad.any():
                ax.plot(xs[bad], ys[bad], "o", ms=8, mfc="white", mec=bars.lines[0].get_color(), zorder=3)
                ax.plot(xs[bad], ys[bad], "x", ms=7, color="red", zorder=4,
                        label=None if ax in flagged else "not steady (summary.json)")
                flagged.add(ax)
        if np.isfinite(xs).any():
            xmax = max(xmax, float(np.nanmax(xs)))
    iv = np.linspace(1e-4, max(xmax, 0.1) * 1.05, 300)
    a1.plot(iv, boyer_mu(iv), "k--", label="Boyer et al. 2011")
    a2.plot(iv, boyer_phi(iv), "k--", label="Boyer et al. 2011")
    xlabel = {"Iv_run": "$I_v$ at the plates' speed over the window (Iv_run)", "Iv": "nominal $I_v$ (Iv)"}.get(x, x)
    a1.set_xlabel(xlabel)
    a1.set_ylabel(r"$\mu = T_x/T_y$")
    a2.set_xlabel(xlabel)
    a2.set_ylabel(r"$\phi$ of the bulk (central half of the gap)")
    a1.legend(fontsize=8)
    a2.legend(fontsize=8)
    save_figure(fig, out)
    sidecar = os.path.splitext(out)[0] + ".json"
    finite = [{**sr, "points": [{k: (None if isinstance(v, float) and v != v else v) for k, v in p.items()}
                                for p in sr["points"]]} for sr in series]  # NaN is not JSON: null
    with open(sidecar, "w") as f:
        json.dump({"x": x, "y": ["mu", "phi_bulk"], "series": finite}, f, indent=1)
    return series


def plot_stress_split(path, out):
    """The paper's stress split: each part of sigma_xy / T_y against Iv, with mu_c and mu_h of the law."""
    import numpy as np
    plt = _pyplot()
    rows = ok_rows(path)
    iv = np.array([num(r, "Iv") for r in rows])
    fig, ax = plt.subplots(figsize=(6, 4))
    for key, label in PARTS + [("mu", "total")]:
        ax.plot(iv, [num(r, key) for r in rows], "o-", ms=4, label=label)
    x = np.linspace(1e-4, max(float(np.nanmax(iv)) if len(iv) else 0.1, 0.1) * 1.05, 300)
    ax.plot(x, boyer.mu_contact(x), "k--", lw=1, label=r"Boyer $\mu_c$")
    ax.plot(x, boyer.mu_hydro(x), "k:", lw=1, label=r"Boyer $\mu_h$")
    ax.set_xlabel("$I_v$")
    ax.set_ylabel(r"$\sigma_{xy}$ part $/ T_y$")
    ax.legend(fontsize=8)
    save_figure(fig, out)


def main(argv):
    import argparse
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("table")
    t.add_argument("csv", nargs="+")
    q = sub.add_parser("plot")
    q.add_argument("csv", nargs="+")
    q.add_argument("--out", required=True)
    q.add_argument("--labels", default="")
    q.add_argument("--x", default="Iv_run")
    a = p.parse_args(argv)
    if a.cmd == "table":
        for path in a.csv:
            print(table(path))
    else:
        try:
            plot_mu_phi(a.csv, a.out, a.labels.split(",") if a.labels else [], a.x)
        except (OSError, ValueError) as e:
            sys.exit(f"rheology: {e}")
        print(f"rheology: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
