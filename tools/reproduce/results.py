"""The results table of the reproduction workflow (results/results.md), from the runs' summaries and
meta.json, the paper's numbers beside them (docs/model.md section 9)."""
import json
import os
import sys

import rheology
from rheology import num

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from densus_analysis import boyer  # noqa: E402


def _json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def _fmt(x, nd=3):
    return "n/a" if x != x else f"{x:.{nd}f}"


def runs_table(table):
    """One row per point: provenance and the headline numbers."""
    out = ["| point | label | Iv | mu | mu_B | phi | phi_B | contact | lub N | lub S | strain | wall s | CPU s | host |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for key, t in table.items():
        d = os.path.join("runs", key)
        s, m = _json(os.path.join(d, "summary.json")), _json(os.path.join(d, "meta.json"))
        iv = num(s, "Iv")
        mub = boyer.mu(iv) if iv == iv else float("nan")
        phib = boyer.phi(iv) if iv == iv else float("nan")
        out.append(f"| {key} | {t['label']} | {iv:.3g} | {_fmt(num(s, 'mu'))} +- {_fmt(num(s, 'mu_err'))} | "
                   f"{_fmt(mub)} | {_fmt(num(s, 'phi'))} +- {_fmt(num(s, 'phi_err'))} | {_fmt(phib)} | "
                   f"{_fmt(num(s, 'mu_contact'))} | {_fmt(num(s, 'mu_lub_normal'))} | "
                   f"{_fmt(num(s, 'mu_lub_shear'))} | {_fmt(num(s, 'strain'), 2)} | "
                   f"{m.get('wall_seconds', 'n/a')} | {m.get('cpu_seconds', 'n/a')} | "
                   f"{m.get('machine', {}).get('host', 'n/a')} |")
    return "\n".join(out)


def roughness_table(points):
    """mu at half, reference and double roughness: the paper finds changes of about 10 % or less."""
    rows = [(eps, _json(os.path.join("runs", key, "summary.json"))) for eps, key in points]
    ref = next((num(s, "mu") for eps, s in rows if abs(eps - 0.035) < 1e-12), float("nan"))
    out = ["| eps/a | mu | change | phi | contact | lub N | lub S |", "|---|---|---|---|---|---|---|"]
    for eps, s in rows:
        mu = num(s, "mu")
        change = "" if abs(eps - 0.035) < 1e-12 else f"{100 * (mu - ref) / ref:+.1f} %"
        out.append(f"| {eps:g} | {_fmt(mu)} +- {_fmt(num(s, 'mu_err'))} | {change} | {_fmt(num(s, 'phi'))} | "
                   f"{_fmt(num(s, 'mu_contact'))} | {_fmt(num(s, 'mu_lub_normal'))} | {_fmt(num(s, 'mu_lub_shear'))} |")
    return "\n".join(out)


def _nearest(rows, iv):
    return min(rows, key=lambda r: abs(num(r, "Iv") - iv)) if rows else {}


def _deg(theta, values, pick):
    """The sector centre (degrees) where values is smallest/largest; None without data."""
    import numpy as np
    v = np.array([np.nan if x is None else x for x in values], float)
    if not np.isfinite(v).any() or not np.nanmax(np.abs(v)) > 0:
        return "n/a"  # e.g. no lubrication in the dry case
    return f"{np.degrees(theta[int(pick(np.where(np.isfinite(v), v, np.inf if pick is np.argmin else -np.inf)))]):.0f}"


def paper_comparison(series_csvs, rough_points, dist_json="results/distributions.json"):
    """The paper's headline numbers (docs/model.md section 9, the paper's text) beside this run's."""
    import numpy as np
    by = {label: rheology.ok_rows(path) for path, label in series_csvs if os.path.exists(path)}
    full = next((rows for label, rows in by.items() if label.startswith("all terms")), [])
    out = ["| paper | quantity | this run |", "|---|---|---|"]
    dry = next((r for rows in by.values() for r in rows if num(r, "Iv") == 0), None)
    if dry is not None:
        out.append(f"| dry: mu1 = {boyer.MU1:g}, phi_m = {boyer.PHI_M:g} (Boyer's constants, matched by the paper's dry "
                   f"case) | mu, phi dry | {_fmt(num(dry, 'mu'))}, {_fmt(num(dry, 'phi'))} |")
    r = _nearest([x for x in full if num(x, "Iv") > 0], 0.21)
    if r:
        mu = num(r, "mu")
        parts = " / ".join(f"{100 * num(r, k) / mu:.0f} %" for k in ("mu_contact", "mu_lub_normal", "mu_lub_shear"))
        out.append(f"| at Iv = 0.21 contacts ~50 %, normal lubrication ~30 %, shear lubrication ~20 % of T_x; "
                   f"inertia < 2.5 % | parts of mu at Iv = {num(r, 'Iv'):.3g} (contact / lub N / lub S; inertial) | "
                   f"{parts}; {100 * num(r, 'mu_inertial') / mu:.1f} % |")
    cross = None
    prev = None
    for x in full:
        if num(x, "Iv") <= 0:
            continue
        d = num(x, "mu_lub_normal") + num(x, "mu_lub_shear") - num(x, "mu_contact")
        if prev is not None and prev[1] < 0 <= d and cross is None:
            cross = prev[0] + (num(x, "Iv") - prev[0]) * (-prev[1]) / (d - prev[1])
        prev = (num(x, "Iv"), d)
    out.append("| lubrication (N + S) exceeds contacts for Iv >= 0.15 | crossing Iv (linear interpolation) | "
               + (f"{cross:.3f}" if cross else "no crossing in the range") + " |")
    if full:
        dev = [abs(num(x, "mu") - boyer.mu(num(x, "Iv"))) / boyer.mu(num(x, "Iv")) for x in full if num(x, "Iv") > 0]
        dphi = [num(x, "phi") - boyer.phi(num(x, "Iv")) for x in full if num(x, "Iv") > 0]
        out.append(f"| the full model follows Boyer's law for 0 <= Iv < 0.45 | all terms: largest |mu/mu_B - 1|, "
                   f"phi - phi_B range | {100 * max(dev):.0f} %, {min(dphi):+.3f} .. {max(dphi):+.3f} |")
    for label, rows in by.items():
        if label.startswith("normal only"):
            ph = [num(x, "phi") for x in rows if num(x, "Iv") > 0.02]
            if len(ph) > 1:
                ref = [num(x, "phi") for x in full if num(x, "Iv") > 0.02]
                out.append(f"| normal lubrication alone keeps phi nearly constant for Iv > 0.02 | phi range for "
                           f"Iv > 0.02: normal only; all terms | {min(ph):.3f} .. {max(ph):.3f}; "
                           + (f"{min(ref):.3f} .. {max(ref):.3f}" if ref else "n/a") + " |")
    rows = [(eps, _json(os.path.join("runs", key, "summary.json"))) for eps, key in rough_points]
    ref = next((num(s, "mu") for eps, s in rows if abs(eps - 0.035) < 1e-12), float("nan"))
    ch = [100 * (num(s, "mu") - ref) / ref for eps, s in rows if abs(eps - 0.035) > 1e-12]
    if ch and ref == ref:
        out.append("| halving or doubling eps/a changes the stress by ~10 % or less | mu change at eps/a 0.0175, "
                   "0.07 | " + ", ".join(f"{c:+.1f} %" for c in ch) + " |")
    d = _json(dist_json).get("results", {})
    for label, res in d.items():
        theta = np.array(res.get("theta", []), float)
        if not len(theta):
            continue
        out.append(f"| {label}: few contacts on [pi/4, pi/2] (fewest near pi/4), contact stress from near 3pi/4, "
                   f"shear-lubrication stress peaks slightly before pi/2 | theta of min P, of max sigma^C_xy density, "
                   f"of max sigma^LS_xy density (deg) | {_deg(theta, res['P'], np.argmin)}, "
                   f"{_deg(theta, res['sxy_contact'], np.argmax)}, {_deg(theta, res['sxy_lub_shear'], np.argmax)} |")
    return "\n".join(out)


def provenance(table):
    metas = [_json(os.path.join("runs", key, "meta.json")) for key in table]
    bins = sorted({(m.get("binary", {}).get("sha256", "?")[:16], str(m.get("binary", {}).get("git_commit")),
                    str(m.get("binary", {}).get("git_dirty"))) for m in metas})
    hosts = sorted({m.get("machine", {}).get("host", "?") for m in metas})
    wall = sum(m.get("wall_seconds", 0) for m in metas)
    cpu = sum(m.get("cpu_seconds", 0) for m in metas)
    lines = [f"- binaries (sha256[:16], git commit, local changes): {bins}", f"- hosts: {hosts}",
             f"- summed run wall time: {wall:.0f} s, CPU time {cpu:.0f} s, over {len(metas)} runs"]
    return "\n".join(lines)


def write(path, table, series_csvs, rough_points, transients, preset):
    note = {"quick": " (quick: small N, short strain)", "reduced": " (reduced: N = 1000, strain 4, fewer points)",
            "viscous": " (viscous: the full model in rate mode at a small inertial number, N = 1000)"}
    parts = [f"# densus: the paper's figures from fresh runs{note.get(preset, '')}",
             "", f"Paper targets (docs/model.md section 9): the dry case matches mu1 = {boyer.MU1:g} and phi_m = "
             f"{boyer.PHI_M:g}; the full model follows Boyer's law for 0 <= Iv < 0.45; at Iv = 0.21 contacts carry "
             "about 50 % of T_x, normal lubrication 30 %, shear lubrication 20 %, inertia < 2.5 %; lubrication "
             "exceeds contacts for "
             "Iv >= 0.15; normal lubrication alone keeps phi nearly constant for Iv > 0.02; halving or doubling "
             "the roughness changes the stress by about 10 % or less.", "",
             "Figures: figures/mu_phi.png (model variants against Boyer's law), figures/stress_split.png, "
             "figures/distributions_cartesian.png and _polar.png (dry, Iv = 0.025, Iv = 0.2; table in "
             "results/distributions.csv).", "", "## Runs", "", runs_table(table), "", "## Series against Boyer's law"]
    parts += [rheology.table(c, label) for c, label in series_csvs]
    parts += ["## Against the paper's numbers", "", paper_comparison(series_csvs, rough_points), ""]
    if rough_points:  # a preset without the roughness points (viscous) has no such section
        parts += ["## Roughness sensitivity", "", roughness_table(rough_points), ""]
    parts += ["## Coupled versus uncoupled transients", "", transients, "", "## Provenance", "", provenance(table), ""]
    with open(path, "w") as f:
        f.write("\n".join(parts))
