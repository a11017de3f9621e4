#!/usr/bin/python3
"""The viscous-limit runs against the law of Boyer, Guazzelli & Pouliquen (2011): one row per run.

  bench/viscous_limit/table.py RUNS_DIR [RUNS_DIR ...] [--json FILE]

RUNS_DIR holds one run directory per point (the viscous_limit grid's OUT/runs/viscous_limit,
tools/reproduce/grids.py): iv<Iv>_I<I> for the plain points, with a suffix per changed key for the others.

Columns: Iv, I, the Stokes number St = I^2 / Iv, Iv_run, mu +- its block error, the stress parts over T_y
(contact, normal and shear lubrication, inertial, the fluid's own eta gammadot), mu_B and the deviation,
phi_bulk (solid fraction of the central half of the gap, the spheres' true volume) +- error, phi_shell (the
same slab filled with spheres of radius a (1 + eps/2), the contact shell: two spheres touch at h = eps =
eps_hat (a_i + a_j)/2 exactly when their shells do), phi_B and both deviations, the strain run, the averaging
window, the stop reason and the CPU seconds.

phi_shell is phi_bulk times the ratio shell/true volume of the slab averaged over the particle frames of the
averaging window, each computed with exact sphere-slab intersections (the true-volume one is checked against
the observable phi_bulk of the same step). Then, per Iv, mu(I) - mu(I_min) with both errors in quadrature:
where the inertial contribution vanishes within errors.
"""
import glob
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
import densus_analysis as da  # noqa: E402


def slab_volume(y, r, y0, y1):
    """Volume of the spheres (centres y, radii r) inside y0 <= y <= y1: sum of pi (r^2 u - u^3/3) between the
    clipped bounds u = y0 - y, y1 - y."""
    lo = np.clip(y0 - y, -r, r)
    hi = np.clip(y1 - y, -r, r)
    f = lambda u: math.pi * (r * r * u - u ** 3 / 3)  # noqa: E731
    return float(np.sum(f(hi) - f(lo)))


def shell_ratio(run, summary):
    """Mean over the window's frames of (shell volume)/(true volume) in the central half of the gap, the
    largest |true-volume phi - observable phi_bulk| of those frames, and the number of frames."""
    eps = run.setting("contact.roughness")
    obs = run.observables(["strain", "phi_bulk", "H"])
    w0 = (summary.get("window_strain") or [summary["average_from_strain"], summary["strain"]])[0]
    ratios, worst = [], 0.0
    k = 0
    while True:
        try:
            fr = run.frame(k)
        except (IndexError, KeyError, ValueError):
            break
        k += 1
        row = np.searchsorted(obs.step, fr.step)
        if row >= len(obs.step) or obs.step[row] != fr.step or obs["strain"][row] < w0:
            continue
        lx, h, lz = fr.box
        y = fr["position"][:, 1]
        r = fr["radius"]
        y0, y1 = 0.25 * h, 0.75 * h  # the bottom plate plane is y = 0
        true = slab_volume(y, r, y0, y1)
        shell = slab_volume(y, r * (1 + eps / 2), y0, y1)
        worst = max(worst, abs(true / (0.5 * lx * h * lz) - obs["phi_bulk"][row]))
        ratios.append(shell / true)
    return (float(np.mean(ratios)) if ratios else float("nan")), worst, len(ratios)


def load(dirs):
    rows = []
    for d in dirs:
        for f in sorted(glob.glob(os.path.join(d, "*", "summary.json"))):
            s = json.load(open(f))
            if s.get("status") != "ok":
                continue
            run = da.Run(os.path.dirname(f))
            ratio, worst, frames = shell_ratio(run, s)
            s = s | {"dir": os.path.relpath(os.path.dirname(f)), "shell_ratio": ratio, "phi_check": worst,
                     "shell_frames": frames, "phi_shell": s["phi_bulk"] * ratio,
                     "roughness": run.setting("contact.roughness"), "N": s["particles"]}
            rows.append(s)
    return rows


def fmt(rows):
    out = ["| run | Iv | I | St | Iv_run | mu | contact | lub N | lub S | inertial | fluid eta gammadot | mu_B | dev "
           "| phi_bulk (true) | phi_shell | phi_B | true - phi_B | shell - phi_B | strain | window | stop | CPU s |",
           "|---" * 22 + "|"]
    # the plain points (iv<Iv>_I<I>) first, then those with changed keys
    for s in sorted(rows, key=lambda s: (os.path.basename(s["dir"]).count("_") > 1, s["Iv"], -s["I"], s["dir"])):
        iv, i = s["Iv"], s["I"]
        mub, phib = da.boyer.mu(s["Iv_run"]), da.boyer.phi(s["Iv_run"])
        w = s.get("window_strain") or [s["average_from_strain"], s["strain"]]
        visc = s.get("mu_fluid_viscous") or 0.0
        steady = "" if s.get("steady") is not False else " NOT STEADY"
        out.append(
            f"| {os.path.basename(s['dir'])} | {iv:g} | {i:g} | {i * i / iv:.2g} | {s['Iv_run']:.4f} "
            f"| {s['mu']:.3f} +- {s['mu_err']:.3f} | {s['mu_contact']:.3f} | {s['mu_lub_normal']:.3f} "
            f"| {s['mu_lub_shear']:.3f} | {s['mu_inertial']:.4f} | {visc:.3f} | {mub:.3f} "
            f"| {100 * (s['mu'] - mub) / mub:+.1f} % | {s['phi_bulk']:.4f} +- {s['phi_bulk_err']:.4f} "
            f"| {s['phi_shell']:.4f} | {phib:.4f} | {s['phi_bulk'] - phib:+.4f} | {s['phi_shell'] - phib:+.4f} "
            f"| {s['strain']:.2f} | {w[0]:.2f}-{w[1]:.2f} | {s.get('stop_reason')}{steady} | {s['cpu_seconds']:.0f} |")
    return "\n".join(out)


def inertial_contribution(rows):
    """Per Iv (plain runs only: directory iv*_I*): mu(I) - mu(I_min) and phi_bulk(I) - phi_bulk(I_min)."""
    plain = [s for s in rows if os.path.basename(s["dir"]).count("_") == 1]
    out = ["| Iv | I | St | mu - mu(I_min) | in errors | phi_bulk - phi_bulk(I_min) | in errors | mu_inertial |",
           "|---|---|---|---|---|---|---|---|"]
    for iv in sorted({round(s["Iv"], 9) for s in plain}):  # the Iv asked, derived per run (last bits differ)
        g = sorted((s for s in plain if round(s["Iv"], 9) == iv), key=lambda s: s["I"])
        ref = g[0]
        for s in g[1:]:
            dm = s["mu"] - ref["mu"]
            em = math.hypot(s["mu_err"], ref["mu_err"])
            dp = s["phi_bulk"] - ref["phi_bulk"]
            ep = math.hypot(s["phi_bulk_err"], ref["phi_bulk_err"])
            out.append(f"| {iv:g} | {s['I']:g} | {s['I'] ** 2 / iv:.2g} | {dm:+.3f} +- {em:.3f} | {dm / em:+.1f} "
                       f"| {dp:+.4f} +- {ep:.4f} | {dp / ep:+.1f} | {s['mu_inertial']:.4f} |")
        out.append(f"| {iv:g} | {ref['I']:g} (I_min) | {ref['I'] ** 2 / iv:.2g} | 0 | | 0 | | {ref['mu_inertial']:.4f} |")
    return "\n".join(out)


def main(argv):
    js = None
    if "--json" in argv:
        k = argv.index("--json")
        js = argv[k + 1]
        argv = argv[:k] + argv[k + 2:]
    rows = load(argv)
    print(fmt(rows))
    print()
    print(inertial_contribution(rows))
    print()
    worst = max((s["phi_check"] for s in rows), default=float("nan"))
    frames = sum(s["shell_frames"] for s in rows)
    print(f"true-volume phi of the frames against the observable phi_bulk: largest difference {worst:.2e} "
          f"over {frames} frames; shell / true ratio {min(s['shell_ratio'] for s in rows):.4f}-"
          f"{max(s['shell_ratio'] for s in rows):.4f} (uniform spheres: (1 + eps/2)^3 = "
          f"{(1 + rows[0]['roughness'] / 2) ** 3:.4f})" if rows else "no runs")
    print(f"CPU: {sum(s['cpu_seconds'] for s in rows):.0f} s over {len(rows)} runs "
          f"(wall {sum(s['wall_seconds'] for s in rows):.0f} s)")
    if js:
        keep = ("dir", "Iv", "I", "Iv_run", "I_run", "mu", "mu_err", "mu_contact", "mu_lub_normal", "mu_lub_shear",
                "mu_inertial", "mu_fluid_viscous", "phi_bulk", "phi_bulk_err", "phi_shell", "shell_ratio", "strain",
                "window_strain", "stop_reason", "steady", "cpu_seconds", "wall_seconds", "roughness", "N")
        with open(js, "w") as f:
            json.dump([{k: s.get(k) for k in keep} for s in rows], f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
