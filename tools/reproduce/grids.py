"""The bench's named grids: sweeps of the workflow (tools/reproduce/Snakefile), run by
`tools/sweep grid NAME --out DIR [--param KEY=VALUE ...] [--set KEY=VALUE ...]`.

A grid is its points (points.Point: runs/<series>/<name>/ under DIR), built from its parameters, and the
analysis that reads them once they have run (outputs under DIR: results/<grid>.md, figures/). The prepared
packings are points of their own (series `pack`), shared by every grid that starts from them: grids run
in the same DIR share the runs whose scene is the same (a pack, the ablation's reference runs the
Lees-Edwards comparison reads) and run them once. `--set` applies to every point that is not a restart (a
smaller N for a look, a smoke test), under a packing's own keys; a shared point with another scene is then
another run.

DERIVE holds the overrides that only earlier runs can give (a continued run's rate from the gap its
predecessor ended at; a time step relative to the packing's stable limit): the workflow computes them, and
writes the point's scene, once the runs the point needs have run.
"""
import json
import os
import shutil
from typing import Callable, NamedTuple

import points as P

ROOT = P.ROOT
PY = "/usr/bin/python3"
SWEEPS = os.path.join(ROOT, "bench", "sweeps")


def scene(name):
    return os.path.join(ROOT, "scenes", name)


class Grid(NamedTuple):
    doc: str
    params: dict  # the defaults; --param KEY=VALUE takes the default's type
    points: Callable  # params -> [Point]
    outputs: Callable  # params -> the analysis' outputs (relative to DIR); none: no analysis
    analysis: Callable  # (params, densus) -> the shell command, run in DIR once every point has run


def from_run(key):
    """The overrides of a run that starts from the last frame of run `key`, with no preparation."""
    return {"particles.file": P.run_file(key), "prepare.enabled": False}


# The prepared packings: the reference scenes' confinement and no shear step (or one).
def pack_lub(n=1000):
    over = {"run.steps": 1} if n == 1000 else {"run.steps": 1, "particles.count": n}
    return P.Point("pack", "lub" if n == 1000 else f"lub_n{n}", scene("shear_lub.toml"), over, "packing")


PACK_LE = P.Point("pack", "le", scene("shear_le.toml"), {"run.steps": 1}, "packing")
PACK_PFV = P.Point("pack", "pfv", scene("shear_pfv.toml"), {"run.steps": 0}, "packing")


# ---- ablation: one change at a time against the full pair model at Iv = 0.02 and 0.2
ABLATION_ROWS = {  # name: (overrides, packing's N), in priority order
    "ref": ({}, 1000),
    "stiff": ({"contact.stiffness_over_radius": 2.25e6, "output.pairs_interval": 4000}, 1000),
    "rough_half": ({"contact.roughness": 0.0175}, 1000),
    "rough_double": ({"contact.roughness": 0.07}, 1000),
    "cutoff1.5": ({"lubrication.pairs": "cutoff", "lubrication.cutoff": 1.5}, 1000),
    "rolling1.5": ({"lubrication.rolling_prefactor": 1.5}, 1000),
    "floor0.1": ({"lubrication.gap_floor": 0.1}, 1000),
    "shift": ({"lubrication.regularisation": "shift"}, 1000),
    "N4000": ({}, 4000),
    "dt_quarter": ({"time.step_factor": 0.05, "output.pairs_interval": 8000}, 1000),
    "maxwell_off": ({"lubrication.viscoelastic": False}, 1000),
}


def ablation_point(row, iv):
    """One ablation run: scenes/shear_lub.toml from its packing, strain 6, window 2-6, /pairs every 2000
    steps (the glued-layer split), with the row's change."""
    over, n = ABLATION_ROWS[row]
    pk = pack_lub(n)
    common = {**from_run(pk.key), "fluid.viscous_number": iv, "run.strain": 6, "run.average_from_strain": 2,
              "output.pairs_interval": 2000}
    return P.Point("ablation", f"{row}_iv{iv:g}", scene("shear_lub.toml"), {**common, **over}, row,
                   needs=(pk.key,), info=(("row", row), ("Iv", iv)))


def ablation(p):
    rows = [r for r in ABLATION_ROWS if not p["rows"] or r in p["rows"].split(",")]
    unknown = set(p["rows"].split(",")) - set(ABLATION_ROWS) if p["rows"] else set()
    if unknown:
        raise ValueError(f"ablation: no row {sorted(unknown)} (rows: {', '.join(ABLATION_ROWS)})")
    runs = [ablation_point(r, float(iv)) for r in rows for iv in p["ivs"].split(",")]
    packs = {ABLATION_ROWS[r][1] for r in rows}
    return [pack_lub(n) for n in sorted(packs)] + runs


# ---- lub_dt: time-step convergence of the implicit and explicit lubrication schemes
def lub_dt(p):
    pk = pack_lub()
    rows = []
    for iv in (0.02, 0.2):
        rows += [(f"new_iv{iv:g}_f{f:g}", iv, {"time.step_factor": f}) for f in (0.2, 0.1, 0.05)]
        rows.append((f"old_iv{iv:g}_default", iv, {"lubrication.integration": "explicit"}))
        rows.append((f"old_iv{iv:g}_f0.1", iv, {"lubrication.integration": "explicit", "time.step_factor": 0.1,
                                                  "lubrication.step_factor": 10}))
    rows += [("new_iv0.2_f0.025", 0.2, {"time.step_factor": 0.025}),
             ("old_iv0.02_f0.05", 0.02, {"lubrication.integration": "explicit", "time.step_factor": 0.05,
                                         "lubrication.step_factor": 10}),
             ("old_iv0.2_lub0.05", 0.2, {"lubrication.integration": "explicit", "lubrication.step_factor": 0.05})]
    common = {**from_run(pk.key), "run.strain": 8, "run.average_from_strain": 2}
    return [pk] + [P.Point("lub_dt", name, scene("shear_lub.toml"), {**common, "fluid.viscous_number": iv, **over},
                           name, needs=(pk.key,), info=(("Iv", iv),)) for name, iv, over in rows]


# ---- lees_edwards: the wall-free Lees-Edwards cell against the plate cell
def lees_edwards(p):
    pk = pack_lub()
    common = {"prepare.enabled": False, "run.strain": 6, "run.average_from_strain": 2}
    le = {**common, "particles.file": P.run_file(PACK_LE.key)}
    pts = [pk, PACK_LE, ablation_point("ref", 0.2), ablation_point("ref", 0.02)]
    for name, over in (("le_iv0.2", {"fluid.viscous_number": 0.2}), ("le_iv0.02", {"fluid.viscous_number": 0.02}),
                       ("le_dry", {"fluid.viscosity": 0})):
        pts.append(P.Point("le", name, scene("shear_le.toml"), {**le, **over}, name, needs=(PACK_LE.key,)))
    pts.append(P.Point("le", "plate_dry", scene("shear_lub.toml"),
                       {**common, "particles.file": P.run_file(pk.key), "fluid.viscosity": 0}, "plate_dry",
                       needs=(pk.key,)))
    return pts


LE_ROWS = [("plate", "ablation/ref_iv0.2"), ("LE", "le/le_iv0.2"), ("plate", "ablation/ref_iv0.02"),
           ("LE", "le/le_iv0.02"), ("plate dry", "le/plate_dry"), ("LE dry", "le/le_dry")]


# ---- fast: the 8-point mu(Iv) sweep as chains of continuation
def fast(p):
    """Each chain's first point starts from the packing (affine profile), every later one from the last
    frame of its predecessor with the rate derived from it (derive_continued_rate), so that its transient
    is that of a change of Iv, not the dilation from rest; every run stops itself with the stopping rule
    (run.target_mu_rel_err) or at the strain cap. observe_interval 50: the rule's 20 batches of >= 5 rows
    then need 2.1 strain, not 4.1 (the interval is observation only); without a detected transient the
    window is from strain 2 (first run) or 1 (continued run)."""
    pk = pack_lub()
    pts = [pk]
    for chain in p["chains"].split(";"):
        ivs = [float(x) for x in chain.split(",")]
        first = f"fast/iv{ivs[0]:g}"
        prev = None
        for iv in ivs:
            common = {"shear.initial_profile": prev is None, "run.strain": p["cap"],
                      "run.target_mu_rel_err": p["target"], "run.observe_interval": 50,
                      "run.average_from_strain": 2 if prev is None else 1}
            if prev is None:
                pts.append(P.Point("fast", f"iv{iv:g}", scene("shear_lub.toml"),
                                   {**from_run(pk.key), "fluid.viscous_number": iv, **common}, f"Iv {iv:g}",
                                   needs=(pk.key,), info=(("Iv", iv),)))
            else:
                pts.append(P.Point("fast", f"iv{iv:g}", scene("shear_lub.toml"), {**from_run(prev), **common},
                                   f"Iv {iv:g}", needs=(pk.key, first, prev), info=(("Iv", iv),),
                                   derive=("continued_rate", {"iv": iv, "pack": pk.key, "first": first, "prev": prev})))
            prev = f"fast/iv{iv:g}"
    return pts


def derive_continued_rate(a, run_dir):
    """The plates move at V = gammadot H_0 from the start of the shear (H_0 the gap then): a point continued
    from a dilated state (gap H) gets shear.shear_rate = gammadot H_0 / H and the viscosity of its Iv at
    gammadot (the chain's first run's rate, I = 0.14), so that its plates, viscosity and stress are those of
    a run from the packing."""
    from densus_analysis import Run
    with open(os.path.join(run_dir(a["first"]), "summary.json")) as f:
        first = json.load(f)
    gd, stress = float(first["shear_rate"]), float(first["normal_stress"])
    gap = lambda key: float(Run(os.path.join(run_dir(key), "run.h5")).frame(-1).box[1])  # noqa: E731
    return {"fluid.viscosity": a["iv"] * stress / gd, "shear.shear_rate": gd * gap(a["pack"]) / gap(a["prev"])}


# ---- pfv_transient: coupled against uncoupled shear from the same packing, optionally continued
def pfv_transient(p):
    common = {**from_run(PACK_PFV.key), "run.strain": p["strain"], "run.average_from_strain": p["strain"] / 2,
              "run.observe_interval": 100}
    pts = [PACK_PFV,
           P.Point("pfv_transient", "coupled", scene("shear_pfv.toml"), common, "coupled", needs=(PACK_PFV.key,)),
           P.Point("pfv_transient", "uncoupled", scene("shear_pfv.toml"), {**common, "fluid.coupling": False},
                   "uncoupled", needs=(PACK_PFV.key,))]
    if p["more"]:  # both continued exactly (restart; the coupled one rebuilds its saved pore network)
        for k in ("coupled", "uncoupled"):
            pts.append(P.Point("pfv_transient", f"{k}_more", scene("shear_pfv.toml"), {"run.strain": p["more"]},
                               f"{k}, continued", restart=f"pfv_transient/{k}"))
    return pts


def pfv_transient_outputs(p):
    return ["results/pfv_transient.md", "figures/pfv_transient.png"] + \
        (["results/pfv_steady.md", "figures/pfv_steady.png"] if p["more"] else [])


def pfv_transient_analysis(p, densus):
    cmd = f"{PY} {SWEEPS}/pfv_transient.py . figures/pfv_transient.png > results/pfv_transient.md"
    if p["more"]:
        cmd += (f" && {PY} {SWEEPS}/pfv_steady.py . {p['steady_from']:g} figures/pfv_steady.png"
                " > results/pfv_steady.md")
    return cmd


# ---- terzaghi: 1D consolidation of the saturated packing under a step load
def terzaghi(p):
    """The packing of pfv_transient at rest (its frame carries the shear's affine start-up profile:
    derive_rest_copy zeroes the velocities), equilibrated dry at its confining stress (750 Pa, no shear, no
    glue) for 1500 steps (eq); then the top plate's load stepped to 1500 Pa from eq's last frame, dry (the
    settlement gives M) and saturated with the DEM-PFV coupling at viscosity eta, drained at the top (wet).
    Both legs start afresh from that frame: a restart cannot switch the coupling on."""
    base = os.path.join(SWEEPS, "terzaghi.toml")
    eq = P.Point("terzaghi", "eq", base, {"particles.file": "pack0.h5", "prepare.enabled": False,
                                          "fluid.coupling": False, "shear.normal_stress": 750, "run.steps": 1500,
                                          "run.snapshot_interval": 1500},
                 "equilibrated", needs=(PACK_PFV.key,), derive=("rest_copy", {"pack": PACK_PFV.key, "to": "terzaghi/eq"}))
    step = {**from_run(eq.key), "shear.normal_stress": 1500}
    dry = P.Point("terzaghi", "dry", base, {**step, "fluid.coupling": False, "run.steps": 3000}, "dry",
                  needs=(eq.key,))
    wet = P.Point("terzaghi", "wet", base, {**step, "fluid.coupling": True, "fluid.viscosity": p["eta"],
                                           "run.steps": p["steps"]}, "saturated", needs=(eq.key,))
    return [PACK_PFV, eq, dry, wet]


def terzaghi_analysis(p, densus):
    # the network permeability k of the equilibrated and of the consolidated packing (imposed pressure drop);
    # an absolute particles.file: a relative one is read from the scene file's directory
    perm = os.path.join(os.path.dirname(densus), "densus_permeability")
    k = " && ".join(f"{perm} {SWEEPS}/terzaghi.toml particles.file=$PWD/runs/terzaghi/{s}/run.h5 prepare.enabled=false "
                    f"fluid.viscosity={p['eta']:g} > runs/terzaghi/k_{s}.txt" for s in ("eq", "wet"))
    return f"{k} && {PY} {SWEEPS}/terzaghi.py . figures/terzaghi.png > results/terzaghi.md"


def derive_rest_copy(a, run_dir):
    """A copy of the packing's run.h5 in the point's directory (pack0.h5) with its velocities zeroed."""
    import h5py
    dst = os.path.join(run_dir(a["to"]), "pack0.h5")
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    shutil.copyfile(os.path.join(run_dir(a["pack"]), "run.h5"), dst)
    with h5py.File(dst, "r+") as f:
        for k in ("velocity", "angular_velocity"):
            f["particles/grains/" + k + "/value"][...] = 0
    return {}


# ---- stability: short runs of the three reference scenes across time step, viscosity, roughness, stress
STABILITY_SCENES = {"dry": "shear_dry.toml", "lub": "shear_lub.toml", "pfv": "shear_pfv.toml"}


def stability_cases():
    """(family, parameter, value, overrides) of every case; the coupled scene gets fewer points. `dt_over_limit`
    is an explicit dt at and just above the stable limit sqrt(m/k) of the stiffest element (derived from the
    packing's run, derive_dt_limit)."""
    reprep = {"prepare.enabled": True}  # re-confined from the packing (prepare.max_steps: the default)
    g = []
    for fam, factors, visc, rough, stress in (
            ("dry", (0.2, 0.5, 0.8, 1.0, 1.5), (), (0.001, 0.01, 0.1), (1, 10, 100, 1e3, 3e3, 1e4, 1e5)),
            ("lub", (0.2, 0.5, 1.0), (1e-3, 0.1, 10, 100, 300, 1e3, 1e4), (0.001, 0.01, 0.1),
             (1, 100, 3e3, 1e4, 1e5)),
            ("pfv", (0.2, 0.35, 0.5, 0.7, 0.85, 1.0), (1e-3, 1, 100, 300, 1e3, 1e4), (0.001, 0.01, 0.1),
             (10, 100, 3e3, 1e4, 1e5))):
        for v in factors:
            g.append((fam, "step_factor", v, {"time.step_factor": v}))
        for v in (1.0, 1.05):
            g.append((fam, "dt_over_limit", v, {}))
        for v in visc:
            g.append((fam, "viscosity", v, {"fluid.viscosity": v}))
        if fam == "pfv":  # is the coupled step-factor limit set by the viscosity? the same ladder at 1 Pa s
            for v in (0.5, 1.0):
                g.append((fam, "step_factor_eta1", v, {"time.step_factor": v, "fluid.viscosity": 1}))
            # and at 1e4 Pa s, where the drag check (dt D_fluid > 2) refuses the default step: how far below
            # its refusal does the explicit drag stay stable?
            for v in (0.01, 0.02, 0.04, 0.05):
                g.append((fam, "step_factor_eta1e4", v, {"time.step_factor": v, "fluid.viscosity": 1e4}))
        if fam == "lub":  # the explicit lubrication scheme: dt <= lubrication.step_factor / D_lub
            for v in (0.1, 1, 10):
                g.append((fam, "explicit_lub_step_factor", v,
                          {"lubrication.integration": "explicit", "lubrication.step_factor": v}))
        for v in rough:  # re-confined at this roughness (the glue criterion is relative to eps)
            g.append((fam, "roughness", v, dict(reprep, **{"contact.roughness": v})))
        for v in stress:  # re-confined at each stress
            g.append((fam, "normal_stress", v, dict(reprep, **{"shear.normal_stress": v})))
    return g


def stability(p):
    """Every case from one packing of the dry scene (N = count); shear steps: dry `steps` (strain 0.5 at the
    default), lubricated steps 2/15, coupled steps/30; mu and phi over the second half (dry, coupled: from
    strain 0.25; lubricated 0.5). A case that fails is a result (may_fail)."""
    pk = P.Point("pack", f"dry_n{p['count']}", scene("shear_dry.toml"),
                 {"particles.count": p["count"], "run.steps": 0}, "packing")
    steps = {"dry": p["steps"], "lub": p["steps"] * 2 // 15, "pfv": p["steps"] // 30}
    avg_from = {"dry": 0.25, "lub": 0.5, "pfv": 0.25}
    only = set(p["only"].split(",")) if p["only"] else None
    pick = {tuple(x.split(":")) for x in p["cases"].split(",") if x}
    pts = [pk]
    for fam, par, v, over in stability_cases():
        if (only and fam not in only) or (pick and (fam, par, f"{v:g}") not in pick):
            continue
        common = {**from_run(pk.key), "output.progress": False, "run.steps": steps[fam],
                  "run.snapshot_interval": steps[fam], "run.observe_interval": max(steps[fam] // 200, 1),
                  "run.average_from_strain": avg_from[fam]}
        derive = ("dt_limit", {"factor": v, "pack": pk.key}) if par == "dt_over_limit" else ()
        pts.append(P.Point("stability", f"{fam}_{par}_{v}", scene(STABILITY_SCENES[fam]), {**common, **over},
                           f"{fam} {par}", needs=(pk.key,), derive=derive, may_fail=True,
                           info=(("family", fam), ("parameter", par), ("value", v))))
    return pts


def derive_dt_limit(a, run_dir):
    """time.dt = factor x the stable limit sqrt(m/k) (the packing's dt over its time.step_factor, the
    default 0.2), just below it at factor 1."""
    with open(os.path.join(run_dir(a["pack"]), "summary.json")) as f:
        dt_crit = float(json.load(f)["dt"]) / 0.2
    return {"time.dt": float(f"{a['factor'] * dt_crit * (1 - 1e-9):.9e}")}


# ---- rate_control: the two rate controls (shear.rate_control) at the same rate run
# Per Iv of the rate mode (nominal I = 0.14): the velocity-mode points (nominal Iv, I) that land on the same
# Iv_run and I_run, both divided by the rate ratio r = rate run / nominal (so that the viscosity is the same:
# Iv / I = eta / (d sqrt(rho T_y)) does not depend on the rate). The first pass took r measured before (0.82,
# 0.72, 0.66), the matched point r from that run (0.805, 0.692, 0.618).
RATE_I = 0.14
RATE_VELOCITY = {  # Iv: (matched (Iv, I), first pass (Iv, I))
    0.05: ((0.0621, 0.1741), (0.061, 0.1707)),
    0.2: ((0.2891, 0.2024), (0.278, 0.1944)),
    0.45: ((0.7285, 0.2267), (0.682, 0.2121)),
}


def rate_point(series, mode, iv, i, seed, over, named_seed=False):
    """One run of scenes/shear_lub.toml (its own packing for its seed) in `mode` at nominal Iv and I; named
    <mode>_iv<Iv>, with _s<seed> beyond seed 1 (always with named_seed): bench/rate_control/table.py reads
    the seed from the name."""
    name = f"{mode}_iv{iv:g}" + (f"_s{seed}" if seed > 1 or named_seed else "")
    return P.Point(series, name, scene("shear_lub.toml"),
                   {"shear.rate_control": mode, "fluid.viscous_number": iv, "shear.inertial_number": i,
                    "particles.seed": seed, **over}, f"{mode}, seed {seed}",
                   info=(("mode", mode), ("Iv", iv), ("I", i), ("seed", seed)))


def rate_control(p):
    """Seed 1 runs every point; seeds 2..`seeds` repeat the rate points and the matched velocity points, so
    that the seed-to-seed scatter checks the block-average errors. Each run stops at a relative standard
    error of mu `target` or at the strain `cap`. long: the matched pair at Iv = 0.05 (seeds 1 and 2) sheared
    to this fixed strain without the stopping rule, averaged from `long_from` (series rate_long): is the
    modes' gap at that Iv a start-up memory?"""
    ivs = [float(x) for x in p["ivs"].split(",")]
    unknown = set(ivs) - set(RATE_VELOCITY)
    if unknown:
        raise ValueError(f"rate_control: no Iv {sorted(unknown)} (Iv: {', '.join(f'{x:g}' for x in RATE_VELOCITY)})")
    stop = {"run.target_mu_rel_err": p["target"], "run.strain": p["cap"]}
    pts = []
    for seed in range(1, p["seeds"] + 1):
        for iv in ivs:
            (mv, mi), (fv, fi) = RATE_VELOCITY[iv]
            pts += [rate_point("rate_control", "rate", iv, RATE_I, seed, stop),
                    rate_point("rate_control", "velocity", mv, mi, seed, stop)]
            if seed == 1:
                pts.append(rate_point("rate_control", "velocity", fv, fi, seed, stop))
    if p["long"]:
        fixed = {"run.strain": p["long"], "run.average_from_strain": p["long_from"]}
        (mv, mi), _ = RATE_VELOCITY[0.05]
        for seed in (1, 2):
            pts += [rate_point("rate_long", "rate", 0.05, RATE_I, seed, fixed, True),
                    rate_point("rate_long", "velocity", mv, mi, seed, fixed, True)]
    return pts


def rate_control_outputs(p):
    return ["results/rate_control.md", "figures/rate_modes.png"] + (["results/rate_long.md"] if p["long"] else [])


def rate_control_analysis(p, densus):
    bench = os.path.join(ROOT, "bench", "rate_control")
    cmd = f"{PY} {bench}/table.py runs/rate_control > results/rate_control.md"
    dirs = "runs/rate_control"
    if p["long"]:
        cmd += f" && {PY} {bench}/table.py runs/rate_long > results/rate_long.md"
        dirs += (f" runs/rate_long --labels 'stopping rule at {100 * p['target']:g} %,"
                 f"to strain {p['long']:g} from {p['long_from']:g}'")
    return cmd + f" && {PY} {bench}/figure.py {dirs} --out figures/rate_modes.png"


# ---- viscous_limit: mu and phi_bulk against I at fixed Iv in rate mode (the Iv and I asked are those run)
# The experiments on the pair model's stresses at Iv = 0.45 and 0.2 (bench/results/accuracy.md, "Viscous
# limit"): rolling and twisting off, shear lubrication off, the roughness doubled.
VISCOUS_EXPERIMENTS = ("0.45 0.05 lubrication.rolling=false lubrication.twisting=false;"
                       "0.45 0.05 lubrication.shear=false;0.45 0.05 contact.roughness=0.07;0.2 0.05 contact.roughness=0.07")


def viscous_name(iv, i, changes):
    """iv<Iv>_I<I>, then _<last part of the key><value> per change (contact.roughness=0.07: _roughness0.07):
    bench/viscous_limit/table.py and plot.py tell the plain points by their one underscore."""
    return f"iv{iv:g}_I{i:g}" + "".join(f"_{k.rpartition('.')[2]}{v}" for k, v in changes)


def viscous_limit(p):
    """scenes/shear_lub.toml in rate mode, each point preparing its own packing (seed 1: the same packing for
    every point), stopping at a 2 % relative error of mu or at the strain `cap`; particle frames every 5000
    steps for the contact-shell solid fraction. The smallest I first: its points have the most steps per unit
    strain (about 14 800 at I = 0.02, 2 100 at 0.14). extra: more points 'IV I KEY=VALUE ...' separated by ';'
    (experiments: the page's four)."""
    rows = [(float(iv), float(i), ()) for i in p["inertial"].split(",") for iv in p["ivs"].split(",")]
    extra = ";".join(x for x in (VISCOUS_EXPERIMENTS if p["experiments"] else "", p["extra"]) if x)
    for spec in filter(None, (x.strip() for x in extra.split(";"))):
        iv, i, *kvs = spec.split()
        changes = tuple(kv.partition("=")[::2] for kv in kvs)
        if any(not v for _, v in changes):
            raise ValueError(f"viscous_limit: extra point '{spec}': expected IV I KEY=VALUE ...")
        rows.append((float(iv), float(i), changes))
    pts = []
    for iv, i, changes in rows:
        over = {"shear.rate_control": "rate", "fluid.viscous_number": iv, "shear.inertial_number": i,
                "run.target_mu_rel_err": 0.02, "run.strain": p["cap"], "run.snapshot_interval": 5000, **dict(changes)}
        pts.append(P.Point("viscous_limit", viscous_name(iv, i, changes), scene("shear_lub.toml"), over,
                           f"Iv {iv:g}, I {i:g}" + "".join(f", {k} = {v}" for k, v in changes),
                           info=(("Iv", iv), ("I", i), ("change", " ".join(f"{k}={v}" for k, v in changes)))))
    return pts


def viscous_limit_analysis(p, densus):
    bench = os.path.join(ROOT, "bench", "viscous_limit")
    return (f"{PY} {bench}/table.py runs/viscous_limit --json results/viscous_limit.json > results/viscous_limit.md"
            f" && {PY} {bench}/plot.py results/viscous_limit.json figures/viscous_limit.png")


DERIVE = {"continued_rate": derive_continued_rate, "rest_copy": derive_rest_copy, "dt_limit": derive_dt_limit}


def _md(name, script, args=""):
    return lambda p, densus: f"{PY} {script} {args} > results/{name}.md".replace("  ", " ")


GRIDS = {
    "ablation": Grid(
        "Ablation of the full pair model at Iv = 0.02 and 0.2 (scenes/shear_lub.toml, I = 0.14, N = 1000 from one "
        "packing; N = 4000 from its own): one change at a time against the reference, strain 6, window 2-6. "
        "rows: only these rows (comma-separated), ivs: the Iv values.",
        {"rows": "", "ivs": "0.02,0.2"}, ablation,
        lambda p: ["results/ablation.md", "figures/ablation.png"],
        _md("ablation", f"{SWEEPS}/ablation.py", ". figures/ablation.png")),
    "lub_dt": Grid(
        "Time-step convergence of the lubricated shear: mu and phi_bulk against dt for the implicit and the "
        "explicit lubrication schemes at Iv = 0.02 and 0.2, one packing, strain 8, window 2-8.",
        {}, lub_dt, lambda p: ["results/lub_dt.md"],
        _md("lub_dt", f"{SWEEPS}/lub_dt_convergence.py", ".")),
    "lees_edwards": Grid(
        "The Lees-Edwards cell (scenes/shear_le.toml) against the plate cell, N = 1000, I = 0.14, the full pair "
        "model at Iv = 0.2 and 0.02, and dry; strain 6, window 2-6. The lubricated plate runs are the ablation's "
        "reference runs (the same points: run once when both grids share DIR).",
        {}, lees_edwards, lambda p: ["results/lees_edwards.md"],
        _md("lees_edwards", f"{SWEEPS}/lees_edwards.py", " ".join(f"'{n}=runs/{k}'" for n, k in LE_ROWS))),
    "fast": Grid(
        "The 8-point mu(Iv) sweep as two chains of continuation (run side by side with --jobs 2), each run "
        "stopping at a relative standard error of mu `target` (1.96 x 0.0102: every point's 95 % interval "
        "within 2 % of its mean) or at the strain `cap`. chains: Iv values, chains separated by ';'.",
        {"target": 0.0102, "cap": 20.0, "chains": "0.005,0.01,0.02,0.05;0.1,0.2,0.3,0.45"}, fast,
        lambda p: ["results/fast.md"], _md("fast", f"{SWEEPS}/fast_sweep.py", ".")),
    "pfv_transient": Grid(
        "Coupled (scenes/shear_pfv.toml) against uncoupled (fluid.coupling = false) shear transient from the same "
        "packing (N = 1000) to `strain`: T_x/T_y, phi and pore pressure against strain. more: continue both runs "
        "(restart) to this strain, then the steady state from strain `steady_from` (pfv_steady.py).",
        {"strain": 1.0, "more": 0.0, "steady_from": 12.0}, pfv_transient, pfv_transient_outputs,
        pfv_transient_analysis),
    "terzaghi": Grid(
        "Terzaghi 1D consolidation of the saturated packing (docs/pore_flow.md section 7, bench/sweeps/terzaghi.toml) "
        "under a step load 750 -> 1500 Pa: settlement and base pore pressure against Terzaghi's series, k from "
        "densus_permeability (beside the densus binary). eta: viscosity (Pa s), steps: the saturated run's steps.",
        {"eta": 2.5, "steps": 16000}, terzaghi, lambda p: ["results/terzaghi.md", "figures/terzaghi.png"],
        terzaghi_analysis),
    "stability": Grid(
        "Stability map: short runs of the dry, lubricated and coupled reference scenes from one packing of "
        "`count` spheres across the time-step factor, an explicit dt at the stable limit, viscosity, roughness "
        "and normal stress; bench/stability/run.py checks each run from its run.h5 (silent garbage). "
        "steps: the dry runs' steps; only: families (dry,lub,pfv); cases: family:parameter:value,...",
        {"count": 200, "steps": 30000, "only": "", "cases": ""}, stability,
        lambda p: ["results/stability.md", "results/stability.csv", "figures/stability_map.png"],
        lambda p, densus: f"{PY} {ROOT}/bench/stability/run.py . --csv results/stability.csv "
                          f"--figure figures/stability_map.png > results/stability.md"),
    "rate_control": Grid(
        "The two rate controls at the same rate run (scenes/shear_lub.toml, N = 1000, full pair model): rate mode "
        "at nominal I = 0.14 and Iv (ivs: 0.05, 0.2, 0.45), velocity mode at the nominal I and Iv that land on the "
        "same I_run and Iv_run (a first pass and the matched point); seeds 2..`seeds` repeat the rate and matched "
        "points. Each run stops at a relative error of mu `target` or at strain `cap`. long: the matched pair at "
        "Iv = 0.05, seeds 1-2, to this fixed strain averaged from `long_from` (0: none). "
        "bench/rate_control/table.py and figure.py.",
        {"ivs": "0.05,0.2,0.45", "seeds": 3, "target": 0.02, "cap": 20.0, "long": 0.0, "long_from": 10.0},
        rate_control, rate_control_outputs, rate_control_analysis),
    "viscous_limit": Grid(
        "The viscous limit: scenes/shear_lub.toml (N = 1000, full pair model) in rate mode at Iv (ivs) and I "
        "(inertial), the Stokes number I^2/Iv from 1 to 1e-3, each run stopping at a 2 % relative error of mu or "
        "at strain `cap`; mu against Boyer's law and phi_bulk on the true and the contact-shell volume "
        "(bench/viscous_limit/table.py: results/viscous_limit.md and .json; plot.py: figures/viscous_limit.png). "
        "experiments: the pair-model experiments at Iv = 0.45 and 0.2, I = 0.05 (rolling and twisting off, shear "
        "film off, roughness 0.07); extra: more points 'IV I KEY=VALUE ...' separated by ';'.",
        {"ivs": "0.45,0.2,0.02", "inertial": "0.02,0.05,0.14", "cap": 12.0, "experiments": False, "extra": ""},
        viscous_limit,
        lambda p: ["results/viscous_limit.md", "results/viscous_limit.json", "figures/viscous_limit.png"],
        viscous_limit_analysis),
}


def params(name, given):
    """The grid's parameters: its defaults, with `given` {key: text} converted to the default's type."""
    if name not in GRIDS:
        raise KeyError(f"no grid '{name}' (grids: {', '.join(GRIDS)})")
    out = dict(GRIDS[name].params)
    for k, v in given.items():
        if k not in out:
            raise KeyError(f"grid {name}: no parameter '{k}' (parameters: {', '.join(out) or 'none'})")
        d = out[k]
        out[k] = v if not isinstance(v, str) else type(d)(v) if not isinstance(d, bool) else v.lower() in ("1", "true", "yes")
    return out


def points(name, given=None, sets=None):
    """The points of grid `name` with parameters `given` and the overrides `sets` on every point that is not
    a restart (a restart takes its source's scene); a packing's own keys win over `sets` (its run.steps
    stays when `sets` has a run.strain for the runs)."""
    pts = GRIDS[name].points(params(name, given or {}))
    if sets:
        pts = [pt if pt.restart else pt._replace(overrides={**sets, **pt.overrides} if pt.series == "pack"
                                                 else {**pt.overrides, **sets}) for pt in pts]
    return pts


def derive(point, out="."):
    """The derived overrides of a point (its runs' directories under OUT/runs)."""
    fn, args = point.derive
    return DERIVE[fn](args, lambda key: os.path.join(out, "runs", key))
