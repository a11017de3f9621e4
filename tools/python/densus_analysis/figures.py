"""Tables (CSV, JSON) and figures (PNG, polar and cartesian like the paper's) of sector distributions."""
import csv
import json

import numpy as np

from .sectors import LABELS, QUANTITIES

PANELS = ("P", "h_2a", "vn", "vs", "sxy_lub", "sxy_contact")


def _with_lub_sum(res):
    """The paper's panel (e) is the lubrication stress, normal plus shear: add it (errors in quadrature)."""
    out = dict(res)
    out["sxy_lub"] = res["sxy_lub_normal"] + res["sxy_lub_shear"]
    out["sxy_lub_err"] = np.hypot(res["sxy_lub_normal_err"], res["sxy_lub_shear_err"])
    return out


def write_csv(path, results):
    """One row per (label, sector): theta in degrees, each quantity and its standard error."""
    cols = [c for q in QUANTITIES for c in (q, q + "_err")]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["label", "theta_deg", "pairs_per_frame"] + cols)
        for label, res in results.items():
            for s, th in enumerate(res["theta"]):
                w.writerow([label, f"{np.degrees(th):.6g}", f"{res['count'][s]:.6g}"] +
                           [f"{res[c][s]:.6g}" for c in cols])


def write_json(path, results, meta):
    def clean(v):
        if isinstance(v, np.ndarray):
            return [None if not np.isfinite(x) else float(x) for x in v]
        if isinstance(v, (np.floating, float)):
            return None if not np.isfinite(v) else float(v)
        if isinstance(v, np.integer):
            return int(v)
        return v
    doc = {"meta": meta, "results": {k: {q: clean(v) for q, v in r.items()} for k, r in results.items()}}
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)


def plot(path, results, kind="cartesian"):
    """Six panels: P, h/2a, v_n, v_s, lubrication (normal + shear) and contact sigma_xy densities.

    kind = "cartesian": theta in [0, 180) degrees with error bars; "polar": the pi-periodic curves over
    the full circle (radial axis from the smallest value, so signed densities keep their shape).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    labels = dict(LABELS, sxy_lub=r"$\sigma^L_{xy}(\theta)/T_y$ (normal + shear)")
    polar = kind == "polar"
    fig, axes = plt.subplots(2, 3, figsize=(13, 8), subplot_kw={"projection": "polar"} if polar else {})
    for ax, q in zip(axes.flat, PANELS):
        lo, hi = 0.0, 0.0
        for label, res in results.items():
            r = _with_lub_sum(res)
            th, y, e = r["theta"], r[q], r[q + "_err"]
            if polar:
                full = np.concatenate([th, th + np.pi, th[:1] + 2 * np.pi])
                yy = np.concatenate([y, y, y[:1]])
                ax.plot(full, yy, "-", label=label)
                if np.isfinite(y).any():
                    lo, hi = min(lo, np.nanmin(y)), max(hi, np.nanmax(y))
            else:
                ax.errorbar(np.degrees(th), y, yerr=e, fmt="o-", ms=3, capsize=2, label=label)
        ax.set_title(labels[q], fontsize=10)
        if polar and hi > lo:
            ax.set_ylim(lo, hi + 0.05 * (hi - lo))
        if not polar:
            ax.set_xlabel(r"$\theta$ (deg)")
            ax.set_xticks([0, 45, 90, 135, 180])
            ax.axhline(0, color="0.7", lw=0.5)
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
