#!/usr/bin/python3
"""Steady-state rheology of a set of runs against the law of Boyer, Guazzelli & Pouliquen (2011).

  tools/reproduce/rheology.py table CSV [CSV ...]
      Markdown tables: Iv, mu +- err, mu_B, deviation, phi +- err, phi_B, deviation, phi_bulk, the stress
      parts over T_y, and the Iv where lubrication (normal + shear) overtakes contacts.
  tools/reproduce/rheology.py plot CSV [CSV ...] --out FIG.png [--labels A,B,...] [--x Iv]
      mu and phi against Iv for each CSV, with the law.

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
         ("mu_inertial", "inertial")]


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
    """One CSV row per run directory: its summary.json (empty if the run failed) plus label and extras."""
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
    keys = ["run", "label", "exit_code"]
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
           " inertial | sigma_xy/T_x | max/mean dt D |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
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
                   f"{num(r, 'mu_inertial'):.4f} | {num(r, 'sigma_xy_over_Tx'):.3f} | "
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


def plot_mu_phi(csvs, out, labels=(), x="Iv"):
    """mu and phi against Iv for each CSV, with Boyer's law."""
    import numpy as np
    plt = _pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    xmax = 0.0
    for k, path in enumerate(csvs):
        rows = sorted(ok_rows(path), key=lambda r: num(r, x))
        xs = np.array([num(r, x) for r in rows])
        label = labels[k] if k < len(labels) else (rows[0]["label"] if rows and rows[0]["label"] else path)
        err = lambda key: np.nan_to_num(np.array([num(r, key) for r in rows]), nan=0.0)  # noqa: E731
        a1.errorbar(xs, [num(r, "mu") for r in rows], yerr=err("mu_err"), fmt="o-", ms=4, capsize=2, label=label)
        a2.errorbar(xs, [num(r, "phi") for r in rows], yerr=err("phi_err"), fmt="o-", ms=4, capsize=2, label=label)
        xmax = max(xmax, float(np.nanmax(xs)) if len(xs) else 0)
    iv = np.linspace(1e-4, max(xmax, 0.1) * 1.05, 300)
    a1.plot(iv, boyer_mu(iv), "k--", label="Boyer et al. 2011")
    a2.plot(iv, boyer_phi(iv), "k--", label="Boyer et al. 2011")
    a1.set_xlabel("$I_v$")
    a1.set_ylabel(r"$\mu = T_x/T_y$")
    a2.set_xlabel("$I_v$")
    a2.set_ylabel(r"$\phi$")
    a1.legend(fontsize=8)
    a2.legend(fontsize=8)
    save_figure(fig, out)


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
    q.add_argument("--x", default="Iv")
    a = p.parse_args(argv)
    if a.cmd == "table":
        for path in a.csv:
            print(table(path))
    else:
        plot_mu_phi(a.csv, a.out, a.labels.split(",") if a.labels else [], a.x)
        print(f"rheology: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
